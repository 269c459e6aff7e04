"""One-third-octave bands and levels: the definitions every layer shares.

- IEC 61260-1:2014 base-ten system: exact centres 10^(n/10) Hz, nominal labels 1, 1.25, 1.6, 2, 2.5,
  3.15, 4, 5, 6.3, 8 x 10^m (display only), edges f_c 10^(+-1/20) so that adjacent bands touch;
- levels L = 10 log10(mean square / ref^2), ``ref`` an rms reference (1e-6 m for roughness, EN 15610).
"""
from __future__ import annotations

import math

import numpy as np

BAND_HALF_WIDTH = 10.0 ** (1.0 / 20.0)   # IEC 61260-1 base-ten: f_edge = f_c * 10^(+-1/20)
ROUGHNESS_REF_M = 1e-6                   # dB re 1 um (EN 15610 roughness levels)
RMS_BAND_HZ = (2.0, 200.0)                # every reported "rms dynamic": the dynamic part's one-sided
                                         # PSD integrated over this band (the paper's spectra run to
                                         # 200 Hz; below 2 Hz the car-body modes, not the track)
WELCH_SEGMENT_S = 2.0                    # Welch segment of the time-domain PSDs (0.5 Hz resolution)
_NOMINAL = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def rms_label() -> str:
    """How every reported rms of a dynamic quantity is defined, for headers and column notes."""
    lo, hi = RMS_BAND_HZ
    return f"rms {lo:g}-{hi:g} Hz"


RMS_DEFINITION = (f"rms dynamic = square root of the one-sided PSD of the dynamic part (static value removed) "
                  f"integrated over {RMS_BAND_HZ[0]:g}-{RMS_BAND_HZ[1]:g} Hz; time domain: Welch, "
                  f"{WELCH_SEGMENT_S:g} s Hann segments, 50 % overlap")


# --- 1/3-octave bands --------------------------------------------------------------------------

def third_octave_centers(f_lo: float, f_hi: float) -> np.ndarray:
    """Exact base-ten centres 10^(n/10) whose nominal label lies in [f_lo, f_hi]
    (so ``(20, 200)`` gives the 19.95 ... 199.5 Hz bands labelled 20 ... 200)."""
    if not 0.0 < f_lo <= f_hi:
        raise ValueError(f"need 0 < f_lo <= f_hi, got {f_lo}, {f_hi}")
    n = np.arange(math.floor(10.0 * math.log10(f_lo)) - 1, math.ceil(10.0 * math.log10(f_hi)) + 2)
    nominal = np.array([nominal_center(10.0 ** (k / 10.0)) for k in n])
    keep = (nominal >= f_lo * (1 - 1e-9)) & (nominal <= f_hi * (1 + 1e-9))
    return 10.0 ** (n[keep] / 10.0)


def third_octave_edges(centers) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper band edges f_c 10^(-+1/20) (IEC 61260-1 base ten)."""
    c = np.asarray(centers, dtype=float)
    return c / BAND_HALF_WIDTH, c * BAND_HALF_WIDTH


def nominal_center(fc: float) -> float:
    """The IEC 61260-1 nominal label of an exact base-ten centre (display only)."""
    n = round(10.0 * math.log10(fc))
    return _NOMINAL[n % 10] * 10.0 ** (n // 10)


def to_dB(mean_square, ref: float) -> np.ndarray:
    """10 log10(mean square / ref^2); ``ref`` is an rms reference (e.g. 1e-6 m)."""
    ms = np.asarray(mean_square, dtype=float)
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(ms / ref**2)


def from_dB(level_dB, ref: float) -> np.ndarray:
    """Mean square from a level 10 log10(ms / ref^2)."""
    return ref**2 * 10.0 ** (np.asarray(level_dB, dtype=float) / 10.0)
