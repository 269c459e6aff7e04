"""Fatigue of the coil springs: rainflow, Goodman, Miner, spectral damage, damage along a spring.

Implements
- rainflow cycle counting per ASTM E1049-85 (2011) §5.4.4 (three-point method) with the
  ``rainflow`` package; the residue (the half cycles left by the algorithm) is handled by
  ``residue``: 'half' (ASTM: count as half cycles, the default), 'repeat' (the history is one
  period of a repeating load: rotated to start and end at its largest peak, ASTM §5.4.4 note on
  repeating histories, so that every residue half pairs into a full cycle), 'discard' (drop them);
- the mean-stress correction of the S-N curve (``mean_correction="goodman"``): for an S-N curve
  file the Goodman line for shear, tau_a_eq = tau_a / (1 - |tau_m| / tau_u) (|tau_m|: the
  torsional principal stresses are +-tau, the sign of the shear has no meaning); for an EN 13906-1
  curve the diagram's own line, tau_a_eq = tau_a A_0 / tau_a,perm(|tau_m|)
  (:meth:`metro_exudyn.parts.materials.SNCurve.equivalent_amplitude`);
- the Palmgren-Miner sum D = sum n_i / N_i over the S-N curve of :mod:`metro_exudyn.parts.materials`;
- spectral damage (narrow band: Miles 1954 / Bendat 1964; Dirlik 1985; Tovo-Benasciutti 2005)
  through FLife 2.3's public API (``SpectralData`` moments and bandwidths, ``get_PDF``,
  ``get_life``; the Tovo-Benasciutti weight b is :func:`tovo_benasciutti_weight`), which uses
  the amplitude convention N S_a^k = C and one-sided PSDs in (unit)^2/Hz.  By default the
  cycle-amplitude PDF of each method (FLife ``get_PDF``) is integrated over the same S-N curve as
  rainflow (knee and below-knee treatment included); ``closed_form`` uses FLife's single-slope
  ``get_life(C, k)`` instead (Basquin continued below the knee);
- the time-domain PSD route: Welch PSD (:func:`metro_exudyn.analysis.spectra.psd`) of a history, then
  the spectral methods about an explicit mean stress (the static solution's, or the history mean);
- damage per position along a spring and the critical (largest-damage) position.

Stress histories are total stress (static preload + dynamic) in Pa.  Bad arrays raise
ModelError (one line), which the CLI turns into exit code 2.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import rainflow

from metro_exudyn.analysis.spectra import psd, rms_from_psd
from metro_exudyn.model.bands import RMS_BAND_HZ
from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.materials import SNCurve

RESIDUE = ("half", "repeat", "discard")
MEAN_CORRECTION = ("goodman", "none")
SPECTRAL_METHODS = ("narrow_band", "dirlik", "tovo_benasciutti")
TB_METHODS = ("method 1", "method 2", "method 3")   # weight b of Tovo-Benasciutti: 2002, 2005, 2006
MEAN_STRESS = ("static", "history_mean")            # Goodman mean of the spectral methods (goodman_mean)
ANNUAL_KM_DEFAULT = 120_000.0  # metro car, assumption (models/materials/README.md)


# --- input checks ---------------------------------------------------------------------------

def check_history(stress_Pa, name: str = "stress history", ndim: int = 1) -> np.ndarray:
    """A float array of the given rank with only finite values, else ModelError (one line)."""
    a = np.asarray(stress_Pa, dtype=float)
    if a.ndim != ndim:
        raise ModelError(f"{name}: expected a {ndim}-D array, got shape {a.shape}")
    if np.isnan(a).any():
        i = np.unravel_index(int(np.argmax(np.isnan(a))), a.shape)
        raise ModelError(f"{name} contains NaN (first at index {tuple(int(j) for j in i)})")
    if not np.isfinite(a).all():
        raise ModelError(f"{name} contains inf")
    return a


def _check_choice(value: str, allowed: tuple[str, ...], what: str) -> None:
    if value not in allowed:
        raise ModelError(f"{what} '{value}' not allowed (allowed: {', '.join(allowed)})")


# --- rainflow -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Cycles:
    """Rainflow cycles: range, mean and count (1.0 full, 0.5 half) of each, stresses in Pa."""

    ranges_Pa: np.ndarray
    means_Pa: np.ndarray
    counts: np.ndarray
    residue: str

    @property
    def amplitudes_Pa(self) -> np.ndarray:
        return 0.5 * self.ranges_Pa

    @property
    def total_count(self) -> float:
        return float(self.counts.sum())


def turning_points(x: np.ndarray) -> np.ndarray:
    """Reversals of a history (first and last sample kept, plateaus collapsed), vectorised.

    Same points as ``rainflow.reversals`` (which is then run on far fewer samples)."""
    x = np.asarray(x, dtype=float)
    if x.size < 2:
        return x.copy()
    keep = np.empty(x.size, dtype=bool)
    keep[0] = True
    keep[1:] = x[1:] != x[:-1]
    y = x[keep]
    if y.size < 3:
        return y
    d = np.diff(y)
    rev = np.empty(y.size, dtype=bool)
    rev[0] = rev[-1] = True
    rev[1:-1] = d[:-1] * d[1:] < 0
    return y[rev]


def rainflow_cycles(stress_Pa, residue: str = "half", name: str = "stress history") -> Cycles:
    """ASTM E1049-85 §5.4.4 rainflow cycles of one history, residue handled per ``residue``."""
    _check_choice(residue, RESIDUE, "residue")
    x = turning_points(check_history(stress_Pa, name))
    if residue == "repeat" and x.size > 2:
        i = int(np.argmax(x))
        x = np.concatenate([x[i:], x[:i], x[i:i + 1]])  # one period from the highest peak to itself
    rows = [(r, m, c) for r, m, c, _, _ in rainflow.extract_cycles(x)] if x.size > 1 else []
    a = np.array(rows, dtype=float).reshape(-1, 3)
    if residue == "discard":
        a = a[a[:, 2] == 1.0]
    return Cycles(ranges_Pa=a[:, 0], means_Pa=a[:, 1], counts=a[:, 2], residue=residue)


# --- mean stress and Miner ------------------------------------------------------------------

def goodman_amplitude(amplitude_Pa, mean_Pa, ultimate_shear_Pa: float) -> np.ndarray:
    """Fully reversed equivalent amplitude tau_a / (1 - |tau_m| / tau_u); inf where |tau_m| >= tau_u."""
    a = np.asarray(amplitude_Pa, dtype=float)
    r = 1.0 - np.abs(np.asarray(mean_Pa, dtype=float)) / ultimate_shear_Pa
    with np.errstate(divide="ignore"):
        return np.where(r > 0, a / np.where(r > 0, r, 1.0), np.inf)


def equivalent_amplitudes(cycles: Cycles, sn: SNCurve, mean_correction: str = "goodman") -> np.ndarray:
    _check_choice(mean_correction, MEAN_CORRECTION, "mean_correction")
    if mean_correction == "none":
        return cycles.amplitudes_Pa
    return sn.equivalent_amplitude(cycles.amplitudes_Pa, cycles.means_Pa)   # Goodman, or the curve's diagram line


def miner_damage(cycles: Cycles, sn: SNCurve, mean_correction: str = "goodman") -> float:
    """Palmgren-Miner D = sum n_i / N(tau_a_eq,i)."""
    if cycles.counts.size == 0:
        return 0.0
    n = sn.cycles_to_failure(equivalent_amplitudes(cycles, sn, mean_correction))
    with np.errstate(divide="ignore"):
        d = cycles.counts / n  # N = inf (zero amplitude, below a cut-off) -> 0; N = 0 (|tau_m| >= tau_u) -> inf
    return float(d.sum())


def history_damage(stress_Pa, sn: SNCurve, residue: str = "half", mean_correction: str = "goodman",
                   name: str = "stress history") -> float:
    """Rainflow + Goodman + Miner damage of one total-stress history."""
    return miner_damage(rainflow_cycles(stress_Pa, residue, name), sn, mean_correction)


# --- spectral methods -----------------------------------------------------------------------

def check_psd(freq_Hz, psd_Pa2_per_Hz, name: str = "stress PSD") -> tuple[np.ndarray, np.ndarray]:
    f = check_history(freq_Hz, f"{name} frequency")
    p = check_history(psd_Pa2_per_Hz, name)
    if f.shape != p.shape or f.size < 3:
        raise ModelError(f"{name}: frequency and PSD must have the same length >= 3, got {f.size} and {p.size}")
    if f[0] < 0 or np.any(np.diff(f) <= 0):
        raise ModelError(f"{name}: frequencies must be >= 0 and strictly increasing")
    if np.any(p < 0):
        raise ModelError(f"{name}: PSD values must be >= 0")
    return f, p


def _flife_estimator(freq_Hz: np.ndarray, psd: np.ndarray, method: str):
    import FLife  # imported here: FLife pulls in optional modules at import time
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sd = FLife.SpectralData(input={"PSD": psd, "f": freq_Hz})
    est = {"narrow_band": FLife.Narrowband, "dirlik": FLife.Dirlik,
           "tovo_benasciutti": FLife.TovoBenasciutti}[method](sd)
    return sd, est


def spectral_damage(freq_Hz, psd_Pa2_per_Hz, duration_s: float, mean_stress_Pa: float, sn: SNCurve,
                    method: str = "dirlik", *, mean_correction: str = "goodman",
                    closed_form: bool = False, tb_method: str = "method 2",
                    name: str = "stress PSD") -> float:
    """Damage over ``duration_s`` of a stationary Gaussian stress with a one-sided PSD [Pa^2/Hz].

    The dynamic amplitudes are Goodman-corrected (or by the EN 13906-1 curve's own line) with the
    (static) mean stress.  Default: the
    method's cycle-amplitude PDF p(s) is integrated over the full S-N curve (same knee treatment
    as rainflow), D = T sum_j rate_j int p_j(s) / N(s_eq) ds (see _cycle_components).
    ``closed_form``: FLife's single-slope ``get_life`` with C scaled by the Goodman factor,
    C' = C (1 - |tau_m|/tau_u)^k (Basquin continued below the knee).  Goodman with the static
    mean is exact for rainflow cycles of a Gaussian process whose cycle means scatter around it,
    since the correction is applied per cycle there and its mean effect is nearly linear.
    """
    _check_choice(method, SPECTRAL_METHODS, "spectral method")
    _check_choice(mean_correction, MEAN_CORRECTION, "mean_correction")
    _check_choice(tb_method, TB_METHODS, "Tovo-Benasciutti method")
    if not (math.isfinite(duration_s) and duration_s >= 0):
        raise ModelError(f"duration {duration_s!r} s out of range (allowed: >= 0)")
    f, p = check_psd(freq_Hz, psd_Pa2_per_Hz, name)
    if not np.any(p > 0) or duration_s == 0:
        return 0.0
    factor = 1.0
    if mean_correction == "goodman" and sn.mean_stress_line is None:
        r = 1.0 - abs(mean_stress_Pa) / sn.ultimate_shear_strength_Pa
        if r <= 0:
            return math.inf
        factor = 1.0 / r
    elif mean_correction == "goodman":     # the EN 13906-1 curve's own mean-stress line
        factor = float(sn.mean_stress_factor(mean_stress_Pa))
        if not math.isfinite(factor):
            return math.inf
    sd, est = _flife_estimator(f, p, method)
    if method != "narrow_band" and sd.alpha2 > 1.0 - 1e-9:
        sd, est = _flife_estimator(f, p, "narrow_band")  # ideal narrow band: the formulas' limit
        method = "narrow_band"
    kw = {"method": tb_method} if method == "tovo_benasciutti" else {}
    if closed_form:
        C, k = sn.flife_constants()
        return float(duration_s / est.get_life(C / factor ** k, k, **kw))
    sigma = math.sqrt(sd.moments[0])
    return float(duration_s) * sum(float(rate) * _expected_inverse_life(pdf, sigma, factor, sn)
                            for rate, pdf in _cycle_components(sd, est, method, sigma, tb_method))


def _rayleigh(scale: float):
    return lambda s: s / scale**2 * np.exp(-0.5 * (s / scale) ** 2)


def _cycle_components(sd, est, method: str, sigma: float, tb_method: str):
    """(cycle rate [1/s], amplitude PDF [1/Pa]) pairs whose rate-weighted sum is the method.

    Tovo-Benasciutti D = b D_NB + (1 - b) D_RC: Rayleigh(sigma) at the mean up-crossing rate nu_0
    and Rayleigh(alpha_2 sigma) at the peak rate nu_p (range counting), which reproduces
    D_TB = [b + (1 - b) alpha_2^(k-1)] D_NB.  (FLife's own TB ``get_PDF`` weights both parts with
    nu_0, i.e. alpha_2^k; not used.)"""
    if method == "narrow_band":
        return [(sd.nu, _rayleigh(sigma))]
    if method == "dirlik":
        return [(sd.m_p, est.get_PDF)]
    b = tovo_benasciutti_weight(sd.alpha1, sd.alpha2, sd.alpha075, tb_method)
    return [(b * sd.nu, _rayleigh(sigma)), ((1.0 - b) * sd.m_p, _rayleigh(sd.alpha2 * sigma))]


def tovo_benasciutti_weight(alpha1: float, alpha2: float, alpha075: float | None = None,
                            method: str = "method 2") -> float:
    """Weight b of the Tovo-Benasciutti damage D_TB = [b + (1 - b) alpha_2^(k-1)] D_NB.

    Parameters
    ----------
    alpha1, alpha2 : float
        Bandwidth parameters alpha_i = m_i / sqrt(m_0 m_2i) of the one-sided PSD's spectral
        moments m_j (FLife ``SpectralData.alpha1``, ``.alpha2``).
    alpha075 : float, optional
        alpha_0.75, needed by ``"method 3"`` only (FLife ``SpectralData.alpha075``).
    method : {"method 1", "method 2", "method 3"}
        - ``"method 1"``: Tovo 2002 (Int. J. Fatigue 24(11)), b = min((a1 - a2) / (1 - a1), 1);
        - ``"method 2"``: Benasciutti & Tovo 2005 (Int. J. Fatigue 27(8)), their fitted
          b = (a1 - a2) [1.112 (1 + a1 a2 - (a1 + a2)) e^(2.11 a2) + (a1 - a2)] / (a2 - 1)^2;
        - ``"method 3"``: Benasciutti & Tovo 2006 (Prob. Eng. Mech. 21(4)),
          b = (a0.75^2 - a2^2) / (1 - a2^2).

    Returns
    -------
    float
        b, the share of the narrow-band (level-crossing) damage.  The same weights as FLife 2.3's
        ``TovoBenasciutti`` (tests compare with its public ``get_life``).
    """
    _check_choice(method, TB_METHODS, "Tovo-Benasciutti method")
    if method == "method 1":
        return float(min((alpha1 - alpha2) / (1.0 - alpha1), 1.0))
    if method == "method 2":
        a12 = alpha1 - alpha2
        return float(a12 * (1.112 * (1.0 + alpha1 * alpha2 - (alpha1 + alpha2)) * math.exp(2.11 * alpha2) + a12)
                     / (alpha2 - 1.0) ** 2)
    if alpha075 is None:
        raise ModelError("Tovo-Benasciutti method 3 needs alpha_0.75")
    return float((alpha075**2 - alpha2**2) / (1.0 - alpha2**2))


_GL_Z, _GL_W = np.polynomial.legendre.leggauss(16)


def _expected_inverse_life(pdf, sigma: float, factor: float, sn: SNCurve) -> float:
    """E[1 / N(factor s)] = int p(s) / N(factor s) ds by composite 16-point Gauss-Legendre in
    z = s / sigma on panels of 0.25 up to 40, 5 % wide beyond (a panel edge at the knee, where the
    slope changes); the upper end is doubled until the last stretch adds < 1e-12 of the total
    (Dirlik's exponential tail reaches far)."""

    def integrate_between(z0: float, z1: float) -> float:
        lin = np.arange(z0, min(z1, 40.0), 0.25)
        geo = (np.geomspace(max(z0, 40.0), z1, int(np.ceil(np.log(z1 / max(z0, 40.0)) / np.log(1.05))) + 1)
               if z1 > 40.0 else np.empty(0))  # past 40 sigma only tails remain: 5 % panels
        edges = np.unique(np.concatenate([lin, geo, [z0, z1], [z_knee] if z0 < z_knee < z1 else []]))
        a, b = edges[:-1, None], edges[1:, None]
        z = 0.5 * (b - a) * _GL_Z + 0.5 * (a + b)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            n = sn.cycles_to_failure(factor * sigma * z)
            f = np.where(np.isfinite(n), np.asarray(pdf(z * sigma)) * sigma / n, 0.0)
        return float((0.5 * (b - a) * f * _GL_W).sum())

    z_knee = sn.knee_amplitude_Pa / (factor * sigma)
    z_hi = max(40.0, 2.0 * z_knee)
    total = integrate_between(0.0, z_hi)
    while z_hi < 1e4:
        more = integrate_between(z_hi, 2 * z_hi)
        total += more
        z_hi *= 2
        if not more > 1e-12 * total:
            break
    return total


def stress_psd(stress_Pa, fs_Hz: float, segment_s: float = 2.0,
               name: str = "stress history") -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD [Pa^2/Hz] of the dynamic part of a stress history (the mean removed per
    segment): :func:`metro_exudyn.analysis.spectra.psd` (Hann, 50 % overlap) with segments of
    ``segment_s`` (resolution 1 / segment_s; at least 8 samples, at most the record), after the
    input checks that give a ModelError.

    Returns (freq_Hz, psd_Pa2_per_Hz)."""
    x = check_history(stress_Pa, name)
    if not (math.isfinite(fs_Hz) and fs_Hz > 0 and math.isfinite(segment_s) and segment_s > 0):
        raise ModelError(f"{name}: fs_Hz {fs_Hz!r} and segment_s {segment_s!r} must be > 0")
    if x.size < 2:
        raise ModelError(f"{name}: {x.size} sample(s), a PSD needs at least 2")
    p = psd(x, fs_Hz, segment_s=max(segment_s, 8.0 / fs_Hz))   # at least 8 samples a segment
    return p.f, p.S


def goodman_mean(stress_Pa, mean_stress: str = "static", static_Pa: float | None = None,
                 name: str = "stress history") -> float:
    """The mean stress [Pa] the spectral methods Goodman-correct with.

    Parameters
    ----------
    stress_Pa : array_like
        Total-stress history [Pa].
    mean_stress : {"static", "history_mean"}
        ``"static"`` (default): ``static_Pa``, the static (preload) stress of the model's static
        solution; ``"history_mean"``: the mean of the history (static plus the mean the dynamics
        add, e.g. by contact loss).
    static_Pa : float, optional
        Required with ``"static"``.
    """
    _check_choice(mean_stress, MEAN_STRESS, "mean_stress")
    if mean_stress == "history_mean":
        return float(check_history(stress_Pa, name).mean())
    if static_Pa is None or not math.isfinite(static_Pa):
        raise ModelError(f"{name}: mean_stress 'static' needs the static stress of the model's static solution, "
                         f"none given (allowed: a static stress, or mean_stress 'history_mean')")
    return float(static_Pa)


def history_spectral_damage(stress_Pa, fs_Hz: float, sn: SNCurve, method: str = "dirlik",
                            segment_s: float = 2.0, *, mean_stress: str = "history_mean",
                            static_Pa: float | None = None, **kwargs) -> float:
    """Time-domain PSD route: Welch PSD of the history (:func:`stress_psd`), then
    :func:`spectral_damage` about the mean stress chosen by ``mean_stress`` (:func:`goodman_mean`;
    default the history's mean, as a history alone has no static solution)."""
    name = kwargs.get("name", "stress history")
    x = check_history(stress_Pa, name)
    f, p = stress_psd(x, fs_Hz, segment_s, name)
    mean = goodman_mean(x, mean_stress, static_Pa, name)
    return spectral_damage(f, p, x.size / fs_Hz, mean, sn, method, **kwargs)


# --- per km and life ------------------------------------------------------------------------

@dataclass(frozen=True)
class Life:
    """Miner damage of one run scaled to distance and calendar time."""

    damage_per_run: float
    duration_s: float
    distance_km: float
    damage_per_km: float
    life_km: float           # 1 / damage_per_km (Miner D = 1)
    life_years: float        # at annual_km
    annual_km: float


def life_from_damage(damage_per_run: float, duration_s: float, speed_m_per_s: float,
                     annual_km: float = ANNUAL_KM_DEFAULT) -> Life:
    """Damage per km = D / (v T); life in km and in years at the stated annual mileage."""
    if not (duration_s > 0 and speed_m_per_s > 0 and annual_km > 0):
        raise ModelError(f"duration {duration_s!r} s, speed {speed_m_per_s!r} m/s and annual mileage "
                         f"{annual_km!r} km must be > 0")
    distance_km = speed_m_per_s * duration_s / 1000.0
    d_km = damage_per_run / distance_km
    life_km = math.inf if d_km == 0 else 1.0 / d_km
    return Life(damage_per_run, duration_s, distance_km, d_km, life_km, life_km / annual_km, annual_km)


@dataclass(frozen=True)
class LocationDamage:
    """Damage per km at one position by rainflow and the spectral methods (Welch PSD route)."""

    mean_stress_Pa: float   # the Goodman mean of the spectral methods (see mean_stress)
    rms_dynamic_Pa: float
    damage_per_km_rainflow: float
    damage_per_km_narrow_band: float
    damage_per_km_dirlik: float
    damage_per_km_tovo_benasciutti: float
    life_km: float          # rainflow
    life_years: float       # rainflow, at annual_km
    mean_stress: str = "static"   # where mean_stress_Pa comes from: 'static' or 'history_mean'


def location_damage(stress_Pa, fs_Hz: float, speed_m_per_s: float, sn: SNCurve, *,
                    static_Pa: float | None = None, mean_stress: str = "static",
                    residue: str = "half", mean_correction: str = "goodman", segment_s: float = 2.0,
                    annual_km: float = ANNUAL_KM_DEFAULT, name: str = "stress history") -> LocationDamage:
    """Everything the fatigue report needs for one stress history (a thin CLI calls this).

    Rainflow counts the total history (each cycle Goodman-corrected with its own mean); the
    spectral methods take the Welch PSD of the dynamic part about the mean chosen by
    ``mean_stress`` (:func:`goodman_mean`: by default ``static_Pa``, the static solution's stress,
    which must then be given)."""
    x = check_history(stress_Pa, name)
    duration = x.size / fs_Hz
    mean = goodman_mean(x, mean_stress, static_Pa, name)
    rf = life_from_damage(history_damage(x, sn, residue, mean_correction, name), duration,
                          speed_m_per_s, annual_km)
    f, p = stress_psd(x, fs_Hz, segment_s, name)
    km = rf.distance_km
    spec = {m: spectral_damage(f, p, duration, mean, sn, m, mean_correction=mean_correction) / km
            for m in SPECTRAL_METHODS}
    rms = float(rms_from_psd(f, p, *RMS_BAND_HZ))   # the one rms definition (model.bands.RMS_DEFINITION)
    return LocationDamage(mean, rms, rf.damage_per_km, spec["narrow_band"], spec["dirlik"],
                          spec["tovo_benasciutti"], rf.life_km, rf.life_years, mean_stress)


# --- along a spring -------------------------------------------------------------------------

def damage_along_spring(stress_Pa, sn: SNCurve, residue: str = "half",
                        mean_correction: str = "goodman") -> np.ndarray:
    """Rainflow damage of each row of a [n_positions, n_samples] total-stress array."""
    a = check_history(stress_Pa, "stress history", ndim=2)
    return np.array([history_damage(row, sn, residue, mean_correction, f"stress history (position {i})")
                     for i, row in enumerate(a)])


def spectral_damage_along_spring(freq_Hz, psd_Pa2_per_Hz, duration_s: float, mean_stress_Pa,
                                 sn: SNCurve, method: str = "dirlik", **kwargs) -> np.ndarray:
    """Spectral damage of each row of a [n_positions, n_freq] PSD array; means scalar or per row."""
    p = check_history(psd_Pa2_per_Hz, "stress PSD", ndim=2)
    means = np.broadcast_to(np.asarray(mean_stress_Pa, dtype=float), (p.shape[0],))
    return np.array([spectral_damage(freq_Hz, row, duration_s, float(m), sn, method,
                                     name=f"stress PSD (position {i})", **kwargs)
                     for i, (row, m) in enumerate(zip(p, means))])


@dataclass(frozen=True)
class CriticalPosition:
    index: int
    coils_from_bottom: float
    end: str                # 'bottom' or 'top', whichever is nearer
    coils_from_end: float
    damage: float


def nearest_end(coils_from_bottom, total_coils: float) -> tuple[np.ndarray, np.ndarray]:
    """('bottom'|'top', coils from that end) for wire positions given in coils from the bottom."""
    c = np.asarray(coils_from_bottom, dtype=float)
    top = total_coils - c
    return np.where(c <= top, "bottom", "top"), np.minimum(c, top)


def critical_position(damage, coils_from_bottom, total_coils: float) -> CriticalPosition:
    """The position of largest damage (first one on ties)."""
    d = check_history(damage, "damage")
    c = check_history(coils_from_bottom, "positions")
    if d.shape != c.shape or d.size == 0:
        raise ModelError(f"damage and positions must have the same non-zero length, got {d.size} and {c.size}")
    i = int(np.argmax(d))
    end, from_end = nearest_end(c[i], total_coils)
    return CriticalPosition(i, float(c[i]), str(end), float(from_end), float(d[i]))
