"""Torsional S-N curve of spring steel (Basquin with a knee) and its TOML loader.

Curve (fully reversed, R = -1, amplitude convention; tau_a_eq is the Goodman-equivalent amplitude,
see :func:`metro_exudyn.analysis.fatigue.goodman_amplitude`)::

    N = N_k (tau_a_eq / tau_k)^-m                  tau_a_eq >= tau_k   (Basquin, tau_a = tau_f' (2N)^b)
    N = N_k (tau_a_eq / tau_k)^-(2m - 1)           tau_a_eq <  tau_k   'haibach' (Haibach 2006, modified Miner)
    N = infinity                                   tau_a_eq <  tau_k   'cutoff'  (original Miner)
    N = N_k (tau_a_eq / tau_k)^-m                  tau_a_eq <  tau_k   'single_slope' (elementary Miner)

with b = -1/m and tau_f' = tau_k (2 N_k)^(1/m).  FLife's single-slope curve N S^k = C (S an
amplitude) is C = N_k tau_k^m, k = m.  Data and sources: models/materials/*.toml and README.md.

Scatter: the life at a given equivalent amplitude is log-normal, log10 N ~ Normal(log10 N_50, s_N).
The file states the scatter range of fatigue strength T_S = S_10 / S_90 (Haibach 2006); a shift of
the curve in stress maps into life through the slope, s_N = m log10(T_S) / (2 u_0.9) with
u_0.9 = 1.2816 the standard normal 90 % quantile.  The curve at survival probability P_s is the
median curve with N multiplied by 10^(-u_Ps s_N) (:meth:`SNCurve.at_survival`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from statistics import NormalDist

import numpy as np

from metro_exudyn.model import schema
from metro_exudyn.model.config import ModelError, read_toml, resolve_model_file

BELOW_KNEE = schema.lookup("materials", "sn_curve.below_knee").choices


@dataclass(frozen=True)
class SNCurve:
    """Torsional S-N curve with a knee; strengths in Pa, cycles as counts."""

    knee_cycles: float              # N_k
    knee_amplitude_Pa: float        # tau_k, fully reversed shear amplitude at N_k
    exponent: float                 # m (N ~ tau_a^-m above the knee)
    tensile_strength_Pa: float      # R_m
    ultimate_shear_ratio: float     # tau_u / R_m
    below_knee: str = schema.lookup("materials", "sn_curve.below_knee").default
    strength_scatter_range: float = 1.0     # T_S = S_10 / S_90 (1: no scatter, a median curve)
    survival_probability: float = 0.5       # P_s of this curve (0.5: the median curve)
    design_survival_probability: float = 0.5  # P_s the file asks designs to be assessed at
    description: str = ""
    source: str = ""
    provenance: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        # guard for curves built in code; files are checked key by key in load_sn_curve
        for name in ("knee_cycles", "knee_amplitude_Pa", "exponent", "tensile_strength_Pa",
                     "ultimate_shear_ratio"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ModelError(f"SNCurve: {name} = {v!r} out of range (allowed: > 0)")
        if self.ultimate_shear_ratio > 1:
            raise ModelError(f"SNCurve: ultimate_shear_ratio = {self.ultimate_shear_ratio:g} "
                             "out of range (allowed: > 0 and <= 1)")
        if not (math.isfinite(self.strength_scatter_range) and self.strength_scatter_range >= 1):
            raise ModelError(f"SNCurve: strength_scatter_range = {self.strength_scatter_range!r} out of range "
                             "(allowed: >= 1)")
        for name in ("survival_probability", "design_survival_probability"):
            v = getattr(self, name)
            if not 0 < v < 1:
                raise ModelError(f"SNCurve: {name} = {v!r} out of range (allowed: > 0 and < 1)")
        if self.below_knee not in BELOW_KNEE:
            raise ModelError(f"SNCurve: below_knee '{self.below_knee}' not allowed "
                             f"(allowed: {', '.join(BELOW_KNEE)})")

    @property
    def ultimate_shear_strength_Pa(self) -> float:
        """tau_u, the torsional ultimate strength used by the Goodman line."""
        return self.ultimate_shear_ratio * self.tensile_strength_Pa

    @property
    def below_knee_exponent(self) -> float:
        return {"haibach": 2 * self.exponent - 1, "cutoff": math.inf,
                "single_slope": self.exponent}[self.below_knee]

    @property
    def basquin_exponent(self) -> float:
        """b of tau_a = tau_f' (2N)^b."""
        return -1.0 / self.exponent

    @property
    def basquin_coefficient_Pa(self) -> float:
        """tau_f' of tau_a = tau_f' (2N)^b (the same line as N_k, tau_k, m)."""
        return self.knee_amplitude_Pa * (2 * self.knee_cycles) ** (1.0 / self.exponent)

    @property
    def log10_life_std(self) -> float:
        """s_N, standard deviation of log10 N at a given amplitude: m log10(T_S) / (2 u_0.9)."""
        return self.exponent * math.log10(self.strength_scatter_range) / (2.0 * NormalDist().inv_cdf(0.9))

    def life_factor(self, survival_probability: float) -> float:
        """N(P_s) / N(P_s of this curve) at any amplitude: 10^(-(u_Ps - u_this) s_N)."""
        if not 0 < survival_probability < 1:
            raise ModelError(f"survival probability {survival_probability!r} out of range (allowed: > 0 and < 1)")
        u = NormalDist().inv_cdf
        return 10.0 ** (-(u(survival_probability) - u(self.survival_probability)) * self.log10_life_std)

    def at_survival(self, survival_probability: float) -> "SNCurve":
        """The same curve at another survival probability (every N times :meth:`life_factor`)."""
        return replace(self, knee_cycles=self.knee_cycles * self.life_factor(survival_probability),
                       survival_probability=survival_probability)

    def flife_constants(self) -> tuple[float, float]:
        """(C, k) of FLife's N S_a^k = C in Pa (amplitude convention, the slope above the knee)."""
        return self.knee_cycles * self.knee_amplitude_Pa ** self.exponent, self.exponent

    def cycles_to_failure(self, amplitude_eq_Pa) -> np.ndarray:
        """N for fully reversed equivalent amplitudes; inf for zero amplitude (or below a cut-off)."""
        s = np.abs(np.asarray(amplitude_eq_Pa, dtype=float))
        ratio = s / self.knee_amplitude_Pa
        k_low = self.below_knee_exponent
        with np.errstate(divide="ignore", over="ignore"):
            above = self.knee_cycles * ratio ** (-self.exponent)
            below = (np.full_like(ratio, np.inf) if math.isinf(k_low)
                     else self.knee_cycles * ratio ** (-k_low))
        return np.where(ratio >= 1.0, above, below)

    def amplitude_at(self, cycles) -> np.ndarray:
        """Inverse of :meth:`cycles_to_failure` (nan below the knee with a cut-off)."""
        n = np.asarray(cycles, dtype=float)
        k_low = self.below_knee_exponent
        above = self.knee_amplitude_Pa * (n / self.knee_cycles) ** (-1.0 / self.exponent)
        below = (np.full_like(n, np.nan) if math.isinf(k_low)
                 else self.knee_amplitude_Pa * (n / self.knee_cycles) ** (-1.0 / k_low))
        return np.where(n <= self.knee_cycles, above, below)

    def with_below_knee(self, treatment: str) -> "SNCurve":
        return replace(self, below_knee=treatment)

    def summary(self) -> dict:
        """Plain numbers for reports (--json "sn_curve")."""
        return {"description": self.description, "source": self.source,
                "knee_cycles": self.knee_cycles, "knee_amplitude_Pa": self.knee_amplitude_Pa,
                "exponent": self.exponent, "below_knee": self.below_knee,
                "below_knee_exponent": self.below_knee_exponent,
                "basquin_coefficient_Pa": self.basquin_coefficient_Pa,
                "basquin_exponent": self.basquin_exponent,
                "tensile_strength_Pa": self.tensile_strength_Pa,
                "ultimate_shear_strength_Pa": self.ultimate_shear_strength_Pa,
                "strength_scatter_range": self.strength_scatter_range,
                "log10_life_std": self.log10_life_std, "survival_probability": self.survival_probability,
                "design_survival_probability": self.design_survival_probability,
                "provenance": dict(self.provenance)}


def load_sn_curve(path: str | Path = "spring_steel", below_knee: str | None = None) -> SNCurve:
    """Read an S-N curve (name under models/materials/ or a .toml path); ``below_knee`` overrides."""
    file = resolve_model_file(path, "materials")
    t = read_toml(file, "materials")
    description = t.text("description")
    st = t.table("strength")
    r_m = st.quantity("tensile_strength")
    ratio = st.quantity("ultimate_shear_ratio")
    st.done()
    sn = t.table("sn_curve")
    n_k = sn.quantity("knee_cycles")
    tau_k = sn.quantity("knee_amplitude")
    if not tau_k < ratio * r_m:
        raise sn.fail("knee_amplitude", f"value {tau_k:g} Pa must be below the torsional ultimate "
                                        f"strength {ratio * r_m:g} Pa (allowed: > 0 and < tau_u)")
    m = sn.quantity("exponent")
    treatment = sn.text("below_knee")
    sn.done()
    scatter_range, design_ps = 1.0, 0.5
    sc = t.table("scatter")
    if sc is not None:   # optional: a file without it is a median curve without scatter
        scatter_range = sc.quantity("strength_scatter_range")
        design_ps = sc.quantity("survival_probability")
        sc.done()
    t.done()
    if below_knee is not None:
        if below_knee not in BELOW_KNEE:
            raise ModelError(f"below_knee '{below_knee}' not allowed (allowed: {', '.join(BELOW_KNEE)})")
        treatment = below_knee
    return SNCurve(knee_cycles=n_k, knee_amplitude_Pa=tau_k, exponent=m, tensile_strength_Pa=r_m,
                   ultimate_shear_ratio=ratio, below_knee=treatment, strength_scatter_range=scatter_range,
                   design_survival_probability=design_ps, description=description,
                   source=str(file), provenance=dict(t.provenance))
