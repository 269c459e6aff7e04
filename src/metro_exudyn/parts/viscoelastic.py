"""A causal time-domain element for a loss factor: the generalized Maxwell (Prony) series.

The paper's hysteretic model gives every resilient element the complex stiffness k (1 + i eta),
independent of frequency (Zhou et al. 2019, §2.2 and §3.2).  That form is not causal: no element
integrated in time has it.  The generalized Maxwell series is causal and passive,

    K(w) / k = r_0 + sum_j r_j i w tau_j / (1 + i w tau_j),      r_j >= 0,  tau_j = 1 / (2 pi f_j),

an equilibrium spring r_0 k in parallel with branches of a spring r_j k in series with a dashpot
r_j tau_j k (Tschoegl, The Phenomenological Theory of Linear Viscoelastic Behavior, 1989, ch. 3;
Park, Int. J. Solids Struct. 38, 2001: Prony series).  Each branch needs one internal coordinate
per deformation (the node between its spring and dashpot), which the time integration carries.

Fit: the relaxation frequencies f_j are spread log-evenly over the fit band [f_1, f_2]; the weights
r_j minimise the largest relative error of storage stiffness and loss factor over the band,

    min t  subject to  |Re K / k - 1| <= t,  |Im K / Re K - eta| <= t eta   on the band,

a linear programme for fixed t (the loss-factor condition is linear in r once multiplied by Re K),
solved by bisection on t (scipy.optimize.linprog).

What a causal element cannot do (Kramers-Kronig): a loss factor constant over a band forces the
storage stiffness to rise across it, d ln k' / d ln w ~ (2 / pi) eta (Tschoegl ch. 3; the
constant-Q model k (i w / w_0)^alpha, eta = tan(pi alpha / 2), is the exact case).  Over 5-300 Hz
(ln 60 = 4.1) eta = 0.25 needs a storage rise of a factor ~1.9, so storage and loss factor cannot
both stay within a few per cent of the hysteretic model; the minimax fit shares the error between
them (:func:`constant_loss_storage_rise` gives the bound, :func:`fit_errors` what a fit reaches).
Small loss factors (rail 0.01, steel 0.001) fit within a few per cent.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from metro_exudyn.model.config import read_toml, resolve_model_file

_FIT_POINTS = 160        # log-spaced frequencies the fit constrains (more change t by < 1e-3)
_BISECTION_TOL = 1e-4    # on the relative error t
# The time integration carries each branch as w with w' = s (the branch spring's strain), a
# regular second-order row tau w'' + w' + tau w_a^2 w = tau d' (d the element's deformation);
# the anchor w_a only keeps w defined in a static solve (0.01 Hz: K(w) moves by < 1e-4 above 1 Hz)
ANCHOR_OMEGA = 2.0 * math.pi * 0.01   # [rad/s]


def branch_response(frequency_Hz, branch_frequencies_Hz) -> np.ndarray:
    """s / d of each branch as integrated (anchor included): tau p^2 / (tau p^2 + p + tau w_a^2),
    p = i w, shape (..., n_branches); -> i w tau / (1 + i w tau) for w >> w_a."""
    f = np.asarray(frequency_Hz, dtype=float)[..., None]
    tau = 1.0 / (2.0 * np.pi * np.asarray(branch_frequencies_Hz, dtype=float))
    p = 2j * np.pi * f
    return tau * p * p / (tau * p * p + p + tau * ANCHOR_OMEGA**2)


@dataclass(frozen=True)
class MaxwellSeries:
    """K(w) / k of a generalized Maxwell series normalised to the element's nominal stiffness k."""

    loss_factor: float                  # the hysteretic loss factor it stands for [-]
    equilibrium_ratio: float            # r_0: static stiffness / k [-]
    branch_ratios: tuple                # r_j: branch spring stiffness / k [-]
    branch_frequencies_Hz: tuple        # f_j = 1 / (2 pi tau_j) [Hz]
    fit_band_Hz: tuple = (5.0, 300.0)

    @property
    def n_branches(self) -> int:
        return len(self.branch_ratios)

    @property
    def relaxation_times(self) -> np.ndarray:
        """tau_j [s]."""
        return 1.0 / (2.0 * np.pi * np.asarray(self.branch_frequencies_Hz, dtype=float))

    def factor(self, frequency_Hz) -> np.ndarray:
        """Complex stiffness per nominal stiffness, K(w) / k (same shape as ``frequency_Hz``)."""
        f = np.asarray(frequency_Hz, dtype=float)
        if self.n_branches == 0:
            return np.full(f.shape, self.equilibrium_ratio, dtype=complex)
        return self.equilibrium_ratio + branch_response(f, self.branch_frequencies_Hz) @ np.asarray(
            self.branch_ratios, dtype=float)

    def storage_ratio(self, frequency_Hz) -> np.ndarray:
        """Storage stiffness per nominal stiffness, Re K / k."""
        return self.factor(frequency_Hz).real

    def loss_factor_at(self, frequency_Hz) -> np.ndarray:
        """The series' own loss factor Im K / Re K."""
        k = self.factor(frequency_Hz)
        return k.imag / k.real

    def spring_and_dashpot(self, stiffness: float) -> tuple[float, np.ndarray, np.ndarray]:
        """(equilibrium spring [N/m], branch springs [N/m], branch dashpots [N s/m]) for nominal
        stiffness k: r_0 k, r_j k and r_j k tau_j."""
        r = np.asarray(self.branch_ratios, dtype=float)
        return self.equilibrium_ratio * stiffness, r * stiffness, r * stiffness * self.relaxation_times


def constant_loss_storage_rise(loss_factor: float, band_Hz) -> float:
    """Storage-stiffness ratio f_2 / f_1 across a band of the causal element with exactly constant
    loss factor (constant-Q model k (i w / w_0)^alpha, alpha = (2 / pi) atan eta): (f_2 / f_1)^alpha."""
    alpha = 2.0 / math.pi * math.atan(loss_factor)
    return (band_Hz[1] / band_Hz[0]) ** alpha


def _feasible(eta: float, t: float, basis: np.ndarray, storage_weight: float = 1.0) -> np.ndarray | None:
    """Weights r >= 0 with |Re - 1| <= w t and (1 - t) eta Re <= Im <= (1 + t) eta Re, or None."""
    re, im = basis.real, basis.imag
    a_ub = np.vstack([re, -re, im - (1 + t) * eta * re, (1 - t) * eta * re - im])
    n = re.shape[0]
    ts = storage_weight * t
    b_ub = np.concatenate([np.full(n, 1 + ts), np.full(n, -(1 - ts)), np.zeros(n), np.zeros(n)])
    res = linprog(np.zeros(basis.shape[1]), A_ub=a_ub, b_ub=b_ub, bounds=[(0, None)] * basis.shape[1],
                  method="highs")
    return res.x if res.status == 0 else None


def fit_maxwell(loss_factor: float, band_Hz=(5.0, 300.0), n_branches: int = 3,
                storage_weight: float = 1.0) -> MaxwellSeries:
    """Minimax fit of a generalized Maxwell series to k (1 + i eta) over ``band_Hz``.

    Parameters
    ----------
    loss_factor : float
        The hysteretic loss factor eta (>= 0).  eta = 0 gives a plain spring (no branches).
    band_Hz : (float, float)
        Fit band [f_1, f_2] [Hz]; the relaxation frequencies are log-spaced over it.
    n_branches : int
        Number of Maxwell branches (internal coordinates per deformation).
    storage_weight : float
        Storage error allowed per unit loss-factor error (1: both equal at the minimax).

    Returns
    -------
    MaxwellSeries
        The fitted series; :func:`fit_errors` reports its storage and loss-factor errors.
    """
    f1, f2 = float(band_Hz[0]), float(band_Hz[1])
    if not (0 < f1 < f2):
        raise ValueError(f"fit band must satisfy 0 < f_1 < f_2, got {band_Hz}")
    if loss_factor <= 0.0 or n_branches < 1:
        return MaxwellSeries(float(loss_factor), 1.0, (), (), (f1, f2))
    fj = np.geomspace(f1, f2, n_branches) if n_branches > 1 else np.array([math.sqrt(f1 * f2)])
    f = np.geomspace(f1, f2, _FIT_POINTS)
    basis = np.column_stack([np.ones(len(f)), branch_response(f, fj)])
    lo, hi = 0.0, 1.0
    best = _feasible(loss_factor, hi, basis, storage_weight)
    if best is None:
        raise ValueError(f"no Maxwell fit within 100 % for eta = {loss_factor:g} over {band_Hz} Hz")
    while hi - lo > _BISECTION_TOL:
        mid = 0.5 * (lo + hi)
        r = _feasible(loss_factor, mid, basis, storage_weight)
        if r is None:
            lo = mid
        else:
            hi, best = mid, r
    used = best[1:] > 1e-9 * best.sum()   # a branch of zero weight would be a singular coordinate
    return MaxwellSeries(float(loss_factor), float(best[0]), tuple(float(v) for v in best[1:][used]),
                         tuple(float(v) for v in fj[used]), (f1, f2))


def fit_errors(series: MaxwellSeries, band_Hz=None, n: int = 400) -> dict:
    """Largest relative errors of storage stiffness and loss factor against k (1 + i eta) over a
    band (default: the fit band), and where they occur."""
    band = band_Hz or series.fit_band_Hz
    f = np.geomspace(band[0], band[1], n)
    storage = series.storage_ratio(f) - 1.0
    eta = series.loss_factor
    loss = series.loss_factor_at(f) / eta - 1.0 if eta > 0 else np.zeros_like(f)
    i, j = int(np.argmax(np.abs(storage))), int(np.argmax(np.abs(loss)))
    return {"band_Hz": [float(band[0]), float(band[1])],
            "storage_error_max": float(abs(storage[i])), "storage_error_at_Hz": float(f[i]),
            "storage_ratio_range": [float(storage.min() + 1), float(storage.max() + 1)],
            "loss_factor_error_max": float(abs(loss[j])), "loss_factor_error_at_Hz": float(f[j]),
            "loss_factor_range": [float(series.loss_factor_at(f).min()), float(series.loss_factor_at(f).max())]}


# --- model parameters ---------------------------------------------------------------------------

@dataclass(frozen=True)
class MaxwellSettings:
    """Number of branches and fit band of the time-domain loss-factor element (models/damping/)."""

    n_branches: int
    fit_band_Hz: tuple
    track_mode_cutoff_Hz: float = math.inf   # track coordinates above it keep a dashpot
    storage_weight: float = 1.0              # storage error allowed per unit loss-factor error
    source: str = ""
    provenance: tuple = ()

    def series(self, loss_factor: float) -> MaxwellSeries:
        """The fitted series for one loss factor (cached per value)."""
        return _cached_fit(float(loss_factor), self.fit_band_Hz, self.n_branches, self.storage_weight)


@lru_cache(maxsize=64)
def _cached_fit(loss_factor: float, band: tuple, n_branches: int, storage_weight: float) -> MaxwellSeries:
    return fit_maxwell(loss_factor, band, n_branches, storage_weight)


def load_maxwell_settings(name_or_path: str | Path = "maxwell") -> MaxwellSettings:
    """Read the element's parameters (name under models/damping/ or a TOML path)."""
    file = resolve_model_file(name_or_path, "damping")
    t = read_toml(file, "damping")
    t.text("description")
    n = t.quantity("n_branches")
    band = t.numbers("fit_band")
    cutoff = t.quantity("track_mode_cutoff")
    weight = t.quantity("storage_weight")
    t.done()
    return MaxwellSettings(int(n), (band[0], band[1]), cutoff, weight, str(file), tuple(sorted(t.provenance.items())))


@lru_cache(maxsize=1)
def default_maxwell_settings() -> MaxwellSettings:
    """The embedded models/damping/maxwell.toml."""
    return load_maxwell_settings("maxwell")
