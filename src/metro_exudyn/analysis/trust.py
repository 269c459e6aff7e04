"""How far to trust a result: record-length checks for spectra and fatigue, and the life band.

- Spectra: a Welch PSD of a record shorter than one segment has one average, and the estimate
  of a PSD bin is chi-square with nu = 2 K_eq degrees of freedom (Bendat & Piersol, *Random Data*,
  4th ed., §8.5.4): with fewer than :data:`MIN_SPECTRAL_AVERAGES` equivalent averages its 95 %
  interval is wider than about -2/+3 dB and a peak frequency is one of several near-equal bins.
- Fatigue: with slope m = 8 the damage comes from the rare largest cycles, so the rainflow damage of
  one short record scatters widely about its expectation (the fatigue command measures it with
  Gaussian records of the ride's own PSD, ``--scatter-records``); below :data:`STABLE_FATIGUE_S`
  analysed seconds (the ride's default record) the life is flagged.
- Life band: about the median life (the curve's life converted from its file's P_s); with the material's
  stress scatter range T_S = tau(10 %) / tau(90 %), the 10-90 % life range is T_N = T_S^m (Basquin), and the record's own
  sampling scatter (10-90 % of single-record rainflow damage against the long-record expectation)
  multiplies onto it. Both are taken as log-normal and independent; the band is their combination.
"""
from __future__ import annotations

import math

from scipy import stats

from metro_exudyn.model.bands import WELCH_SEGMENT_S

MIN_SPECTRAL_AVERAGES = 10.0   # equivalent Welch averages below which the spectra are flagged
STABLE_FATIGUE_S = 60.0        # analysed seconds of the default ride (1.5 km at 90 km/h)
Z90 = stats.norm.ppf(0.9)      # 10-90 % of a normal variable: mean +- Z90 sigma

MINER_SUM = {"single_slope": "a single-slope Miner sum",
             "haibach": "a modified Miner sum (Haibach: slope 2m - 1 below the knee)",
             "cutoff": "a Miner sum without damage below the knee"}


def fatigue_caveat(below_knee: str = "single_slope", survival_probability: float = 0.975) -> str:
    """The caveat every fatigue output ends with, naming the P_s the lives stand for (the curve's,
    ``SNCurve.survival_probability``) and the treatment below the knee (``SNCurve.below_knee``), so
    that it neither calls a 97.5 % curve the median nor a Haibach sum single-slope."""
    return (f"absolute lives are order-of-magnitude: S-N curve at P_s = {100 * survival_probability:g} % "
            "estimated with no spring test data, reconstructed spring and vehicle values, "
            f"{MINER_SUM[below_knee]}; ratios between cases (track, speed, spring, position) are what "
            "this tool is for")


FATIGUE_CAVEAT = fatigue_caveat()   # the default curve's (models/materials/spring_steel.toml: P_s 97.5 %)


def psd_bin_interval_dB(n_avg_equivalent: float, confidence: float = 0.95) -> tuple[float, float]:
    """(lower, upper) offsets [dB] of the chi-square interval of one Welch PSD bin."""
    nu = 2.0 * max(n_avg_equivalent, 1e-9)
    a = 1.0 - confidence
    lo = nu / stats.chi2.ppf(1.0 - a / 2.0, nu)
    hi = nu / stats.chi2.ppf(a / 2.0, nu)
    return 10.0 * math.log10(lo), 10.0 * math.log10(hi)


def spectra_record_warnings(analysed_s: float, n_avg_equivalent: float,
                            segment_s: float = WELCH_SEGMENT_S) -> list[str]:
    """Warnings (empty if none) about the spectra of a record ``analysed_s`` long.

    Parameters
    ----------
    analysed_s : float
        Analysed record length after the run-in [s].
    n_avg_equivalent : float
        Welch equivalent number of averages of the record's PSDs.
    segment_s : float
        Welch segment length [s].
    """
    lo, hi = psd_bin_interval_dB(n_avg_equivalent)
    need = segment_s * (MIN_SPECTRAL_AVERAGES + 1) / 2.0     # 50 % overlap: K segments need (K+1) T/2
    if analysed_s < segment_s:
        return [f"analysed record {analysed_s:.2f} s is shorter than one Welch segment ({segment_s:g} s): "
                f"the spectra have one segment of {analysed_s:.2f} s ({1 / analysed_s:.2f} Hz resolution, "
                f"{n_avg_equivalent:.1f} averages, 95 % interval of a PSD bin {lo:+.0f}/{hi:+.0f} dB); peak "
                f"frequencies and rms are not reliable (need >= {need:.0f} s analysed)"]
    if n_avg_equivalent < MIN_SPECTRAL_AVERAGES:
        return [f"analysed record {analysed_s:.2f} s gives the spectra only {n_avg_equivalent:.1f} equivalent "
                f"Welch averages (95 % interval of a PSD bin {lo:+.1f}/{hi:+.1f} dB; "
                f"{MIN_SPECTRAL_AVERAGES:g} averages need >= {need:.0f} s analysed)"]
    return []


def fatigue_record_warnings(analysed_s: float, distance_km: float, shortest_life_km: float) -> list[str]:
    """Warnings about a fatigue life extrapolated from a short record.

    Parameters
    ----------
    analysed_s, distance_km : float
        Analysed record length [s] and the distance it covers [km].
    shortest_life_km : float
        The shortest life reported [km] (inf if no damage).
    """
    if analysed_s >= STABLE_FATIGUE_S:
        return []
    factor = shortest_life_km / distance_km if math.isfinite(shortest_life_km) else math.inf
    return [f"fatigue from {analysed_s:.2f} s analysed ({distance_km:.3g} km), extrapolated {factor:.2g} times "
            f"to a life of {shortest_life_km:.3g} km: one short record's rainflow damage scatters widely about "
            f"its expectation (slope 8: the rare largest cycles decide); analyse >= {STABLE_FATIGUE_S:g} s "
            "(the ride's default); 'metro-exudyn fatigue' measures this scatter (record-length check)"]


def material_life_factor(strength_scatter_range: float, exponent: float) -> float:
    """Half-width factor of the 10-90 % life range from the S-N scatter: sqrt(T_S^m)."""
    return math.sqrt(strength_scatter_range ** exponent)


def life_band(life_km: float, strength_scatter_range: float, exponent: float,
              record_damage_p10: float | None = None, record_damage_p90: float | None = None) -> dict:
    """10-90 % band of a median life from the S-N scatter and the record's sampling scatter.

    Parameters
    ----------
    life_km : float
        Median-curve life from this record [km].
    strength_scatter_range, exponent : float
        T_S of the material and the S-N slope m.
    record_damage_p10, record_damage_p90 : float, optional
        10 % and 90 % of single-record rainflow damage relative to the long-record expectation
        (from the record-length check); left out when not measured.

    Returns
    -------
    dict
        ``low_km``, ``high_km``, ``material_factor`` (10-90 % half-width factor) and
        ``record_factor`` (same, of the record scatter; 1 when not measured).
    """
    s_mat = math.log(material_life_factor(strength_scatter_range, exponent)) / Z90
    s_rec = 0.0
    if record_damage_p10 and record_damage_p90 and record_damage_p90 > record_damage_p10 > 0:
        s_rec = 0.5 * math.log(record_damage_p90 / record_damage_p10) / Z90
    half = math.exp(Z90 * math.hypot(s_mat, s_rec))
    return {"low_km": life_km / half, "high_km": life_km * half, "factor": half,
            "material_factor": math.exp(Z90 * s_mat), "record_factor": math.exp(Z90 * s_rec)}


def ride_warnings(summary: dict) -> list[str]:
    """Record-length warnings of a ride summary (with the damage records of
    :func:`metro_exudyn.analysis.ride_fatigue.add_damage_to_summary` if present)."""
    out = spectra_record_warnings(summary["analysed_s"], summary["welch"]["averages_equivalent"],
                                  summary["welch"]["segment_s"])
    lives = [r["life_km"] for r in summary["stress_locations"] if r.get("life_km") is not None]
    if lives:
        out += fatigue_record_warnings(summary["analysed_s"], summary["analysed_km"], min(lives))
    return out


def band_verdict(bands: list[dict], check_band_Hz: tuple[float, float]) -> dict:
    """Whether the frequency model's level lies inside the time domain's confidence interval, band
    by band within ``check_band_Hz``.

    Parameters
    ----------
    bands : list of dict
        Band rows with ``center_Hz``, ``difference_dB`` (time - frequency) and ``time_ci_dB``
        ((lower, upper) offsets of the time-domain level).
    check_band_Hz : (float, float)
        Nominal band centres checked (inclusive).

    Returns
    -------
    dict
        ``n_bands``, ``n_inside``, ``outside`` [(centre Hz, difference dB), ...] and ``text``.
    """
    lo, hi = check_band_Hz
    checked = [b for b in bands if lo / 10 ** 0.05 <= b["center_Hz"] <= hi * 10 ** 0.05]
    # frequency level inside [time + ci_lo, time + ci_hi]  <=>  -ci_hi <= time - freq <= -ci_lo
    outside = [(b["center_Hz"], b["difference_dB"]) for b in checked
               if not -b["time_ci_dB"][1] <= b["difference_dB"] <= -b["time_ci_dB"][0]]
    n = len(checked)
    if not outside:
        text = f"all {n} bands {lo:g}-{hi:g} Hz within the time domain's 95 % interval"
    else:
        worst = ", ".join(f"{c:.0f} Hz {d:+.2f} dB" for c, d in outside[:4]) + (" ..." if len(outside) > 4 else "")
        text = (f"{n - len(outside)} of {n} bands {lo:g}-{hi:g} Hz within the time domain's 95 % interval "
                f"(outside: {worst})")
    return {"n_bands": n, "n_inside": n - len(outside), "outside": outside, "text": text}
