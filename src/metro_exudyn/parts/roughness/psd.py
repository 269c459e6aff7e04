"""Rail roughness spectra: AAR (FRA) track classes, 1/3-octave bands, wavelength bands.

Implements
- the AAR / FRA track-class vertical profile PSD (paper §4.1, ref. [21]; docs/reconstruction.md §4), one-sided
  in the angular wavenumber Omega [rad/m]:  S(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)),
  with its closed-form integral
  int S dOmega = k A_v [G(Omega_1) - G(Omega_2)],  G(Omega) = (1 - atan(u)/u) / Omega,  u = Omega_c / Omega;
- 1/3-octave band spectra by wavelength (corrugation, paper §4.3 / Fig. 11, and measured spectra):
  band level L = 10 log10(ms / (1 um)^2), PSD constant in the band, S = ms / (Omega_hi - Omega_lo);
  a band spectrum may sit on an AAR background (incoherent sum of PSDs).

Conventions (SI inside): S(Omega) in m^2/(rad/m), one-sided (variance = int_0^inf S dOmega);
in spatial frequency n = Omega / 2 pi [cycles/m] S_n = 2 pi S; in temporal frequency at speed v,
f = v Omega / (2 pi) and S_f = 2 pi S / v [m^2/Hz], one-sided.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from metro_exudyn.model import schema
from metro_exudyn.model.bands import BAND_HALF_WIDTH, ROUGHNESS_REF_M, from_dB
from metro_exudyn.model.config import ModelError

DEFAULT_F_MIN_HZ = 2.0      # below the bogie modes that matter for the springs; the car body's ~1 Hz is left out
DEFAULT_F_MAX_HZ = 250.0    # bands up to the 200 Hz centre in full (upper edge 224 Hz); spring modes < 200 Hz
POINTS_PER_WAVELENGTH = 10  # grid spacing dx <= lambda_min / 10 (linear interpolation: <= 0.3 dB loss)
LEVEL_UNIT = schema.lookup("roughness", "bands.level").unit
REALISATIONS = schema.lookup("roughness", "realisation.kind").choices


def _g(omega: np.ndarray, omega_c: float) -> np.ndarray:
    """G(Omega) = (1 - atan(u)/u) / Omega, u = Omega_c / Omega: antiderivative of -S/(k A_v) + const."""
    om = np.asarray(omega, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = omega_c / om
        small = u < 0.05
        us = np.where(small, u, 0.0)
        series = us**2 / 3 - us**4 / 5 + us**6 / 7 - us**8 / 9 + us**10 / 11
        direct = 1.0 - np.arctan(u) / np.where(small, 1.0, u)
        g = np.where(small, series, direct) / om
    return np.where(om > 0, g, np.inf)


@dataclass(frozen=True)
class AarPsd:
    """AAR / FRA track-class vertical profile PSD (SI: A_v in m^2 rad/m, Omega_c in rad/m)."""

    track_class: int
    k: float
    a_v: float
    omega_c: float

    def psd(self, omega) -> np.ndarray:
        om = np.asarray(omega, dtype=float)
        with np.errstate(divide="ignore"):
            return self.k * self.a_v * self.omega_c**2 / (om**2 * (om**2 + self.omega_c**2))

    def mean_square(self, omega_lo, omega_hi) -> np.ndarray:
        return self.k * self.a_v * (_g(omega_lo, self.omega_c) - _g(omega_hi, self.omega_c))


@dataclass(frozen=True)
class BandPsd:
    """1/3-octave band levels by wavelength, as a PSD constant within each band.

    Band edges are the geometric means of adjacent centres (1/3 octave apart) and
    centre * 10^(+-1/20) at the two ends, so the bands tile the wavenumber axis without gaps."""

    wavelength_m: tuple[float, ...]      # band centres, decreasing (increasing wavenumber)
    level_dB: tuple[float, ...]          # dB re 1 um
    omega_edges: tuple[float, ...]       # len + 1, increasing [rad/m]
    psd_values: tuple[float, ...]        # m^2/(rad/m) in each band

    @classmethod
    def from_levels(cls, wavelength_m, level_dB) -> "BandPsd":
        lam = np.asarray(wavelength_m, dtype=float)
        lev = np.asarray(level_dB, dtype=float)
        order = np.argsort(-lam)
        lam, lev = lam[order], lev[order]
        om = 2.0 * np.pi / lam
        inner = np.sqrt(om[1:] * om[:-1])
        edges = np.concatenate(([om[0] / BAND_HALF_WIDTH], inner, [om[-1] * BAND_HALF_WIDTH]))
        ms = from_dB(lev, ROUGHNESS_REF_M)
        return cls(tuple(lam), tuple(lev), tuple(edges), tuple(ms / np.diff(edges)))

    def psd(self, omega) -> np.ndarray:
        om = np.asarray(omega, dtype=float)
        e = np.asarray(self.omega_edges)
        i = np.searchsorted(e, om, side="right") - 1
        inside = (i >= 0) & (i < len(self.psd_values))
        return np.where(inside, np.asarray(self.psd_values)[np.clip(i, 0, len(self.psd_values) - 1)], 0.0)

    def mean_square(self, omega_lo, omega_hi) -> np.ndarray:
        e = np.asarray(self.omega_edges)
        cum = np.concatenate(([0.0], np.cumsum(np.asarray(self.psd_values) * np.diff(e))))
        lo = np.clip(np.asarray(omega_lo, dtype=float), e[0], e[-1])
        hi = np.clip(np.asarray(omega_hi, dtype=float), e[0], e[-1])
        return np.interp(hi, e, cum) - np.interp(lo, e, cum)


@dataclass(frozen=True)
class WavelengthBand:
    """Wavelength band of a realisation [m]; wavenumbers 2 pi / max .. 2 pi / min."""

    min_m: float
    max_m: float

    def __post_init__(self):
        if not (0.0 < self.min_m < self.max_m and math.isfinite(self.max_m)):
            raise ModelError(f"wavelength band must have 0 < min < max, got {self.min_m:g}..{self.max_m:g} m")

    @property
    def omega_range(self) -> tuple[float, float]:
        return 2.0 * math.pi / self.max_m, 2.0 * math.pi / self.min_m

    def frequency_range(self, speed_m_s: float) -> tuple[float, float]:
        return speed_m_s / self.max_m, speed_m_s / self.min_m


def default_band(speed_m_s: float, f_min_Hz: float = DEFAULT_F_MIN_HZ,
                 f_max_Hz: float = DEFAULT_F_MAX_HZ) -> WavelengthBand:
    """Wavelengths v / f_max .. v / f_min: excitation from f_min to f_max at this speed.

    Default 2-250 Hz: at 90 km/h, 0.1 m to 12.5 m."""
    if not speed_m_s > 0 or not math.isfinite(speed_m_s):
        raise ModelError(f"speed {speed_m_s:g} m/s out of range (allowed: > 0)")
    if not 0.0 < f_min_Hz < f_max_Hz:
        raise ModelError(f"frequency range {f_min_Hz:g}..{f_max_Hz:g} Hz invalid (allowed: 0 < f_min < f_max)")
    return WavelengthBand(speed_m_s / f_max_Hz, speed_m_s / f_min_Hz)


def grid_spacing(band: WavelengthBand) -> float:
    """Largest grid spacing that resolves the band's shortest wavelength [m]."""
    return band.min_m / POINTS_PER_WAVELENGTH


@dataclass(frozen=True)
class RoughnessSpec:
    """A roughness spectrum: AAR background, 1/3-octave bands, or their incoherent sum."""

    name: str
    description: str
    source: str
    aar: AarPsd | None = None
    bands: BandPsd | None = None
    provenance: dict = field(default_factory=dict, compare=False)
    reconstruction: dict | None = field(default=None, compare=False)
    realisation: str = "random_phase"        # or "near_periodic" (band component only)
    coherence_length_m: float | None = None  # near_periodic: phase coherence length [m]

    def psd_wavenumber(self, omega_rad_per_m) -> np.ndarray:
        """One-sided PSD S(Omega) [m^2/(rad/m)]."""
        om = np.asarray(omega_rad_per_m, dtype=float)
        out = np.zeros(om.shape)
        if self.aar is not None:
            out = out + self.aar.psd(om)
        if self.bands is not None:
            out = out + self.bands.psd(om)
        return out

    def psd_spatial(self, n_cycles_per_m) -> np.ndarray:
        """One-sided PSD in spatial frequency n = 1/lambda [m^2/(cycle/m)] = 2 pi S(2 pi n)."""
        n = np.asarray(n_cycles_per_m, dtype=float)
        return 2.0 * np.pi * self.psd_wavenumber(2.0 * np.pi * n)

    def psd_frequency(self, f_Hz, speed_m_s: float, band: WavelengthBand | None = None) -> np.ndarray:
        """One-sided temporal PSD [m^2/Hz] at speed v: S_f(f) = (2 pi / v) S(2 pi f / v);
        zero outside ``band`` if given (like-for-like with a band-limited realisation)."""
        om = 2.0 * np.pi * np.asarray(f_Hz, dtype=float) / speed_m_s
        out = 2.0 * np.pi / speed_m_s * self.psd_wavenumber(om)
        if band is not None:
            lo, hi = band.omega_range
            out = np.where((om >= lo) & (om <= hi), out, 0.0)
        return out

    def mean_square(self, omega_lo, omega_hi) -> np.ndarray:
        """Exact integral of S between two wavenumbers [m^2]."""
        lo = np.asarray(omega_lo, dtype=float)
        hi = np.asarray(omega_hi, dtype=float)
        out = np.zeros(np.broadcast(lo, hi).shape)
        if self.aar is not None:
            out = out + self.aar.mean_square(lo, hi)
        if self.bands is not None:
            out = out + self.bands.mean_square(lo, hi)
        return out

    def rms(self, band: WavelengthBand) -> float:
        return float(np.sqrt(self.mean_square(*band.omega_range)))



def corrugation_levels(background: AarPsd, wavelength_m, total_over_background_dB) -> np.ndarray:
    """Corrugation band levels (dB re 1 um) whose sum with the background exceeds the background
    band level by the given offsets: L_corr = L_bg + 10 log10(10^(offset/10) - 1).

    Background band levels use the same band edges as :class:`BandPsd` (how corrugation.toml was
    computed; see models/roughness/README.md)."""
    shell = BandPsd.from_levels(wavelength_m, np.zeros(len(wavelength_m)))
    e = np.asarray(shell.omega_edges)
    ms_bg = background.mean_square(e[:-1], e[1:])
    order = np.argsort(-np.asarray(wavelength_m, dtype=float))
    off = np.asarray(total_over_background_dB, dtype=float)[order]
    lev_sorted = 10 * np.log10(ms_bg / ROUGHNESS_REF_M**2) + 10 * np.log10(10 ** (off / 10) - 1)
    out = np.empty_like(lev_sorted)
    out[order] = lev_sorted
    return out
