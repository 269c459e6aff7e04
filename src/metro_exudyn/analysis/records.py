"""Summary records shared by the time-domain ride and the frequency-domain model.

Both domains describe their results with the same records (``stress_locations``, ``contact``,
``stress_along_spring``) so that they can be compared field by field.  A record is built from a
one-sided PSD (f, S); the time domain adds what only a history has (static value, maximum).
"""
from __future__ import annotations

import numpy as np

from metro_exudyn.analysis.spectra import band_rms, peak_frequency, psd, rms_from_psd, third_octave_centers
from metro_exudyn.model.bands import RMS_BAND_HZ, WELCH_SEGMENT_S

SENSOR_COILS = 1.2            # paper §4.1: strain-gauge / evaluation position, coils from each end
ANALYSIS_BAND_HZ = RMS_BAND_HZ    # rms band (model.bands.RMS_DEFINITION): the paper's spectra run to 200 Hz
PEAK_SEARCH_HZ = (20.0, 200.0)    # peaks are looked for above the bogie modes (< 12 Hz), where the
                                  # paper's spring resonances and P2 sit (Figs. 7, 9, 10)
THIRD_OCTAVE_HZ = (5.0, 200.0)
ENDS = ("bottom", "top")


def coils_from_bottom(total_coils: float, end: str, coils_from_end: float = SENSOR_COILS) -> float:
    return coils_from_end if end == "bottom" else total_coils - coils_from_end


def spectrum_summary(f: np.ndarray, S: np.ndarray, scale: float = 1.0) -> dict:
    """rms over the analysis band, peak frequency and 1/3-octave band rms of a PSD (x scale)."""
    lo, hi = ANALYSIS_BAND_HZ
    centers = third_octave_centers(*THIRD_OCTAVE_HZ)
    return {"rms": float(rms_from_psd(f, S, lo, hi)) * scale,
            "peak_frequency_Hz": peak_frequency(f, S, *PEAK_SEARCH_HZ),
            "third_octave": {"center_Hz": centers, "rms": band_rms(f, S, centers) * scale}}


def stress_location_record(axle: int, spring: str, end: str, f, S_Pa2_per_Hz, *, static_Pa=None,
                           dynamic_history_Pa=None) -> dict:
    s = spectrum_summary(f, S_Pa2_per_Hz, 1e-6)
    rec = {"axle_box": axle + 1, "spring": spring, "end": end, "coils_from_end": SENSOR_COILS,
           "static_MPa": None if static_Pa is None else float(static_Pa) * 1e-6,
           "rms_dynamic_MPa": s["rms"],
           "max_abs_dynamic_MPa": (None if dynamic_history_Pa is None
                                   else float(np.max(np.abs(dynamic_history_Pa))) * 1e-6),
           "peak_frequency_Hz": s["peak_frequency_Hz"],
           "third_octave": {"center_Hz": s["third_octave"]["center_Hz"],
                            "rms_dynamic_MPa": s["third_octave"]["rms"]}}
    return rec


def contact_record(wheel: int, f, S_N2_per_Hz, *, static_N=None, history_N=None) -> dict:
    s = spectrum_summary(f, S_N2_per_Hz)
    return {"wheel": wheel + 1, "static_N": None if static_N is None else float(static_N),
            "rms_dynamic_N": s["rms"], "peak_frequency_Hz": s["peak_frequency_Hz"],
            "contact_loss_fraction": None if history_N is None else float(np.mean(np.asarray(history_N) <= 0.0)),
            "third_octave": {"center_Hz": s["third_octave"]["center_Hz"], "rms_dynamic_N": s["third_octave"]["rms"]}}


def dynamic_rms(history, fs_Hz: float, segment_s: float = WELCH_SEGMENT_S, axis: int = 0) -> np.ndarray:
    """rms of a history's dynamic part by the one definition every output uses
    (:data:`metro_exudyn.model.bands.RMS_DEFINITION`): Welch PSD integrated over ANALYSIS_BAND_HZ.

    Parameters
    ----------
    history : array_like
        Samples along ``axis`` (other axes: channels, e.g. chain elements).
    fs_Hz : float
        Sampling rate [Hz].
    segment_s : float
        Welch segment length [s] (clipped to the record).

    Returns
    -------
    numpy.ndarray
        rms per channel, in the unit of ``history``.
    """
    x = np.moveaxis(np.asarray(history, dtype=float), axis, -1)
    p = psd(x, fs_Hz, segment_s=segment_s)
    return rms_from_psd(p.f, p.S, *ANALYSIS_BAND_HZ)


def along_spring_record(coils_from_bottom_per_segment, rms_Pa) -> dict:
    """Segments listed from the bottom up."""
    order = np.argsort(coils_from_bottom_per_segment)
    return {"coils_from_bottom": np.asarray(coils_from_bottom_per_segment)[order],
            "rms_dynamic_MPa": np.asarray(rms_Pa)[order] * 1e-6}
