"""Vertical rail roughness: AAR (FRA) track-class spectra, corrugation bands, realisations, CSV input.

Implements
- the AAR / FRA track-class vertical profile PSD (paper §4.1, ref. [21]; docs/reconstruction.md §4), one-sided
  in the angular wavenumber Omega [rad/m]:  S(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)),
  with its closed-form integral
  int S dOmega = k A_v [G(Omega_1) - G(Omega_2)],  G(Omega) = (1 - atan(u)/u) / Omega,  u = Omega_c / Omega;
- 1/3-octave band spectra by wavelength (corrugation, paper §4.3 / Fig. 11, and measured spectra):
  band level L = 10 log10(ms / (1 um)^2), PSD constant in the band, S = ms / (Omega_hi - Omega_lo);
  a band spectrum may sit on an AAR background (incoherent sum of PSDs);
- seeded Gaussian realisations as random-phase cosine sums with exact amplitudes (Shinozuka &
  Jan 1972, J. Sound Vib. 25(1)): line k carries mean square a_k^2 / 2 = int over its cell of S,
  so that the variance of a realisation equals the integral of S over the band; built by one IFFT;
- measured profiles (x_m, z_m) and 1/3-octave spectra (wavelength_m, level_dB_re_1um) from CSV.

Conventions (SI inside): S(Omega) in m^2/(rad/m), one-sided (variance = int_0^inf S dOmega);
in spatial frequency n = Omega / 2 pi [cycles/m] S_n = 2 pi S; in temporal frequency at speed v,
f = v Omega / (2 pi) and S_f = 2 pi S / v [m^2/Hz], one-sided.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import fft as _fft
from scipy.interpolate import CubicSpline

from metro_exudyn.model.bands import BAND_HALF_WIDTH, ROUGHNESS_REF_M, from_dB
from metro_exudyn.model.config import ModelError, read_toml, resolve_model_file

DEFAULT_F_MIN_HZ = 2.0      # below the bogie modes that matter for the springs; the car body's ~1 Hz is left out
DEFAULT_F_MAX_HZ = 250.0    # bands up to the 200 Hz centre in full (upper edge 224 Hz); spring modes < 200 Hz
POINTS_PER_WAVELENGTH = 10  # grid spacing dx <= lambda_min / 10 (linear interpolation: <= 0.3 dB loss)
LEVEL_UNIT = "dB re 1e-6 m"
REALISATIONS = ("random_phase", "near_periodic")


# --- spectra -------------------------------------------------------------------------------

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


# --- loading spectra ------------------------------------------------------------------------

def load_roughness(name_or_path: str | Path) -> RoughnessSpec:
    """A roughness spectrum by model name (aar1..aar6, corrugation), .toml file or spectrum .csv."""
    p = Path(name_or_path)
    if p.suffix.lower() == ".csv":
        return load_spectrum_csv(p)
    return _load_toml(resolve_model_file(name_or_path, "roughness",
                                         also="a .toml file, a spectrum .csv or a profile .csv"))


def _load_toml(path: Path, allow_background: bool = True) -> RoughnessSpec:
    t = read_toml(path)
    description = t.text("description")
    kind = t.text("kind", choices=("aar", "third_octave"))
    aar = bands = recon = None
    if kind == "aar":
        a = t.table("aar")
        aar = AarPsd(track_class=a.quantity("track_class", "1", ge=1, le=6, integer=True),
                     k=a.quantity("k", "1", gt=0),
                     a_v=a.quantity("A_v", "m^2*rad/m", gt=0),
                     omega_c=a.quantity("Omega_c", "rad/m", gt=0))
        a.done()
    else:
        bg = t.text("background") if t.has("background") else None
        if bg is not None:
            if not allow_background:
                raise t.fail("background", "a background model cannot itself have a background")
            back = _load_toml(resolve_model_file(bg, "roughness"), allow_background=False)
            if back.aar is None:
                raise t.fail("background", f"'{bg}' is not an AAR spectrum (allowed: aar1..aar6)")
            aar = back.aar
            t.provenance.update({f"background.{k}": v for k, v in back.provenance.items()})
        b = t.table("bands")
        lam = b.numbers("wavelength", "m", gt=0)
        lev = b.numbers("level", LEVEL_UNIT)
        if len(lam) != len(lev):
            raise b.fail("level", f"{len(lev)} levels for {len(lam)} wavelengths (allowed: equal counts)")
        bad = _third_octave_spacing_error(lam)
        if bad is not None:
            raise b.fail("wavelength", bad)
        b.done()
        bands = BandPsd.from_levels(lam, lev)
        if t.has("reconstruction"):
            r = t.table("reconstruction")
            recon = {"speed_m_s": r.quantity("speed", "m/s", gt=0),
                     "total_over_background_dB": r.numbers("total_over_background", "dB", gt=0),
                     "level_shift_dB": r.quantity("level_shift", "dB", default=0.0),
                     "method": r.text("method")}
            if len(recon["total_over_background_dB"]) != len(lam):
                raise r.fail("total_over_background", f"needs {len(lam)} values, one per band")
            r.done()
    realisation, coherence = "random_phase", None
    if t.has("realisation"):
        r = t.table("realisation")
        realisation = r.text("kind", choices=REALISATIONS)
        if realisation == "near_periodic":
            if bands is None:
                raise r.fail("kind", "near_periodic needs 1/3-octave bands (allowed for kind = \"third_octave\")")
            coherence = r.quantity("coherence_length", "m", gt=0)
        r.done()
    t.done()
    return RoughnessSpec(name=path.stem, description=description, source=str(path), aar=aar,
                         bands=bands, provenance=dict(t.provenance), reconstruction=recon,
                         realisation=realisation, coherence_length_m=coherence)


def _third_octave_spacing_error(lam) -> str | None:
    """Centres must be strictly monotonic and 1/3 octave apart (ratio 10^0.1 within 5 %)."""
    lam = np.asarray(lam, dtype=float)
    if lam.size < 2:
        return None
    r = lam[:-1] / lam[1:]
    if not (np.all(r > 1) or np.all(r < 1)):
        return "band centres must be strictly increasing or strictly decreasing"
    ratio = np.where(r > 1, r, 1 / r)
    bad = np.flatnonzero(np.abs(ratio / 10**0.1 - 1) > 0.05)
    if bad.size:
        i = int(bad[0])
        return (f"centres {lam[i]:g} and {lam[i + 1]:g} m are not 1/3 octave apart "
                f"(allowed ratio {10**0.1 / 1.05:.3f}..{10**0.1 * 1.05:.3f})")
    return None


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


# --- CSV input ------------------------------------------------------------------------------

def _read_csv(path: Path, columns: tuple[str, str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Two numeric columns by name; '#' lines and blank lines skipped. Returns values and line numbers."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ModelError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ModelError(f"{path}: cannot read ({e})") from None
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ModelError(f"{path}: empty file (expected header {','.join(columns)})")
    line, header = rows[0]
    header = [h.strip() for h in header]
    if header != list(columns):
        raise ModelError(f"{path}: line {line}: header {','.join(header)} "
                         f"(allowed: exactly {','.join(columns)})")
    vals, lines = [], []
    for line, r in rows[1:]:
        if len(r) != 2:
            raise ModelError(f"{path}: line {line}: {len(r)} fields (allowed: 2, {','.join(columns)})")
        pair = []
        for col, cell in zip(columns, r):
            try:
                v = float(cell)
            except ValueError:
                raise ModelError(f"{path}: line {line}, {col}: '{cell.strip()}' is not a number") from None
            if math.isnan(v):
                raise ModelError(f"{path}: line {line}, {col}: NaN not allowed (allowed: finite numbers)")
            if math.isinf(v):
                raise ModelError(f"{path}: line {line}, {col}: infinite value not allowed (allowed: finite numbers)")
            pair.append(v)
        vals.append(pair)
        lines.append(line)
    if not vals:
        raise ModelError(f"{path}: no data rows after the header")
    a = np.asarray(vals)
    return a[:, 0], a[:, 1], np.asarray(lines)


def load_spectrum_csv(path: str | Path, background: str | None = None) -> RoughnessSpec:
    """A measured 1/3-octave roughness spectrum (wavelength_m, level_dB_re_1um), optionally on an
    AAR background given by name (aar1..aar6)."""
    p = Path(path)
    lam, lev, lines = _read_csv(p, ("wavelength_m", "level_dB_re_1um"))
    for x, ln in zip(lam, lines):
        if not x > 0:
            raise ModelError(f"{p}: line {ln}, wavelength_m: {x:g} out of range (allowed: > 0)")
    direction = np.sign(lam[1] - lam[0]) if lam.size > 1 else 1.0
    for i in range(lam.size - 1):
        if direction == 0 or np.sign(lam[i + 1] - lam[i]) != direction:
            raise ModelError(f"{p}: line {lines[i + 1]}, wavelength_m: {lam[i + 1]:g} breaks the order "
                             f"(allowed: strictly increasing or strictly decreasing)")
        ratio = max(lam[i] / lam[i + 1], lam[i + 1] / lam[i])
        if abs(ratio / 10**0.1 - 1) > 0.05:
            raise ModelError(f"{p}: line {lines[i + 1]}, wavelength_m: {lam[i + 1]:g} is not 1/3 octave "
                             f"from {lam[i]:g} (allowed ratio {10**0.1 / 1.05:.3f}..{10**0.1 * 1.05:.3f})")
    aar = None
    if background is not None:
        aar = _load_toml(resolve_model_file(background, "roughness"), allow_background=False).aar
    return RoughnessSpec(name=p.stem, description=f"1/3-octave spectrum from {p.name}", source=str(p),
                         aar=aar, bands=BandPsd.from_levels(lam, lev),
                         provenance={"bands": f"measured: {p}"})


def load_profile_csv(path: str | Path, speed_m_s: float | None = None,
                     f_max_Hz: float = DEFAULT_F_MAX_HZ) -> "RoughnessProfile":
    """A measured profile (x_m, z_m): x strictly increasing, finite values, and (if a speed is
    given) spacing <= v / (10 f_max) so that the highest frequency of interest is resolved."""
    p = Path(path)
    x, z, lines = _read_csv(p, ("x_m", "z_m"))
    if x.size < 2:
        raise ModelError(f"{p}: {x.size} data row (allowed: at least 2)")
    dx = np.diff(x)
    bad = np.flatnonzero(dx <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise ModelError(f"{p}: line {lines[i]}, x_m: {x[i]:g} not greater than previous {x[i - 1]:g} "
                         f"(allowed: strictly increasing)")
    if speed_m_s is not None:
        limit = speed_m_s / (POINTS_PER_WAVELENGTH * f_max_Hz)
        coarse = np.flatnonzero(dx > limit * (1 + 1e-9))
        if coarse.size:
            i = int(coarse[0])
            allowed = f"(allowed: <= {limit:g} m = v / ({POINTS_PER_WAVELENGTH} f_max))"
            if coarse.size == dx.size:
                raise ModelError(f"{p}: x_m: every spacing too coarse ({dx.min():g}-{dx.max():g} m, lines "
                                 f"{lines[0]}-{lines[-1]}) for {f_max_Hz:g} Hz at {speed_m_s:g} m/s {allowed}")
            raise ModelError(f"{p}: line {lines[i + 1]}, x_m: spacing {dx[i]:g} m too coarse for "
                             f"{f_max_Hz:g} Hz at {speed_m_s:g} m/s {allowed}; first of {coarse.size} "
                             f"coarse spacings, largest {dx.max():g} m at line {lines[int(np.argmax(dx)) + 1]}")
    return RoughnessProfile(x, z, periodic=False, source=str(p))


PROFILE_COLUMNS = ("x_m", "z_m")
SPECTRUM_COLUMNS = ("wavelength_m", "level_dB_re_1um")
CSV_FORMATS = (f"{','.join(PROFILE_COLUMNS)} for a measured profile or {','.join(SPECTRUM_COLUMNS)} "
               "for a 1/3-octave spectrum (models/roughness/README.md)")


def open_roughness(name_or_path: str | Path) -> "RoughnessSpec | RoughnessProfile":
    """What ``--roughness`` accepts: a model name or .toml, a spectrum CSV, or a profile CSV
    (decided by its header). Profiles are returned unchecked for spacing: call
    :func:`load_profile_csv` with the speed for that."""
    p = Path(name_or_path)
    if p.suffix.lower() == ".csv":
        if not p.is_file():
            raise ModelError(f"{p}: file not found")
        lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
        n, head = next(((i + 1, ln) for i, ln in enumerate(lines)
                        if ln.strip() and not ln.lstrip().startswith("#")), (1, ""))
        columns = tuple(c.strip() for c in head.split(","))
        if columns == PROFILE_COLUMNS:
            return load_profile_csv(p)
        if columns == SPECTRUM_COLUMNS:
            return load_spectrum_csv(p)
        raise ModelError(f"{p}: line {n}: header '{head.strip()}' (allowed: {CSV_FORMATS})")
    return load_roughness(name_or_path)


def open_spectrum(name_or_path: str | Path, needed_by: str, otherwise: str = "") -> "RoughnessSpec":
    """:func:`open_roughness` for a model that works on the roughness PSD: a measured profile is
    refused in one line naming who needs the spectrum (``otherwise``: an alternative to offer)."""
    spec = open_roughness(name_or_path)
    if not isinstance(spec, RoughnessSpec):
        raise ModelError(f"{name_or_path}: {needed_by} needs a roughness spectrum, not a measured profile "
                         f"(allowed: AAR class, corrugation, 1/3-octave spectrum CSV{otherwise})")
    return spec


# --- realisations and profiles --------------------------------------------------------------

class RoughnessProfile:
    """z(x) on a grid, evaluated anywhere by interpolation (vectorised ``__call__``).

    A realisation is periodic (a Fourier series): x wraps modulo ``period_m``.  A measured
    profile is not: x outside [x_min, x_max] raises ValueError (check ``covers`` first)."""

    def __init__(self, x, z, *, periodic: bool, period_m: float | None = None,
                 kind: str = "linear", source: str = "", seed: int | None = None,
                 band: WavelengthBand | None = None):
        x = np.asarray(x, dtype=float)
        z = np.asarray(z, dtype=float)
        if periodic:
            if period_m is None:
                raise ValueError("a periodic profile needs period_m")
            x = np.append(x, x[0] + period_m)   # close the period so interpolation wraps
            z = np.append(z, z[0])
        if kind not in ("linear", "cubic"):
            raise ValueError(f"kind '{kind}' not allowed (allowed: linear, cubic)")
        self.x, self.z = x, z
        self.periodic, self.period_m, self.kind = periodic, period_m, kind
        self.source, self.seed, self.band = source, seed, band
        self._spline = (CubicSpline(x, z, bc_type="periodic" if periodic else "not-a-knot")
                        if kind == "cubic" else None)

    @property
    def x_min(self) -> float:
        return float(self.x[0])

    @property
    def x_max(self) -> float:
        return float(self.x[-1])

    @property
    def max_spacing_m(self) -> float:
        return float(np.max(np.diff(self.x)))

    def covers(self, x_lo: float, x_hi: float) -> bool:
        return self.periodic or (x_lo >= self.x_min and x_hi <= self.x_max)

    def __call__(self, x):
        q = np.asarray(x, dtype=float)
        if self.periodic:
            q = self.x[0] + np.mod(q - self.x[0], self.period_m)
        elif q.size and (np.min(q) < self.x_min or np.max(q) > self.x_max):
            raise ValueError(f"x {np.min(q):g}..{np.max(q):g} m outside the profile "
                             f"{self.x_min:g}..{self.x_max:g} m ({self.source})")
        if self._spline is not None:
            return self._spline(q)
        return np.interp(q, self.x, self.z)

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid (one period for a realisation, without the closing point)."""
        if self.periodic:
            return self.x[:-1], self.z[:-1]
        return self.x, self.z


def realise(spec: RoughnessSpec, length_m: float, seed: int, band: WavelengthBand,
            dx: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Gaussian realisation z(x) [m] on x = 0, dx, .., (N-1) dx with period N dx >= length_m.

    Random phases from numpy default_rng(seed); amplitudes exact, a_k^2 / 2 = int of S over line
    k's wavenumber cell clipped to ``band``, so var(z) over the period = spec.mean_square(band)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ModelError(f"seed {seed!r} not allowed (allowed: an integer >= 0)")
    dx_max = grid_spacing(band)
    dx = dx_max if dx is None else float(dx)
    if not 0 < dx <= dx_max * (1 + 1e-12):
        raise ModelError(f"grid spacing {dx:g} m out of range (allowed: 0 < dx <= {dx_max:g} m = "
                         f"shortest wavelength {band.min_m:g} m / {POINTS_PER_WAVELENGTH})")
    if not length_m >= band.max_m:
        raise ModelError(f"profile length {length_m:g} m out of range (allowed: >= longest "
                         f"wavelength {band.max_m:g} m)")
    n = _fft.next_fast_len(int(math.ceil(length_m / dx)), real=True)
    n += n % 2
    d_om = 2.0 * math.pi / (n * dx)
    k = np.arange(1, n // 2)
    om_lo, om_hi = band.omega_range
    cell_lo = np.clip((k - 0.5) * d_om, om_lo, om_hi)
    cell_hi = np.clip((k + 0.5) * d_om, om_lo, om_hi)
    power = np.where(cell_hi > cell_lo, spec.mean_square(cell_lo, cell_hi), 0.0)  # a_k^2 / 2
    amp = np.sqrt(2.0 * power)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, k.size)
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[1:n // 2] = 0.5 * n * amp * np.exp(1j * phase)
    z = _fft.irfft(spectrum, n)
    return np.arange(n) * dx, z


def _realise_near_periodic(spec: RoughnessSpec, length_m: float, seed: int, band: WavelengthBand,
                           dx: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Background as random phases (:func:`realise`), the bands as drifting-phase sinusoids
    (:func:`metro_exudyn.parts.near_periodic.drifting_lines`), each carrying its band's mean square."""
    from dataclasses import replace

    from metro_exudyn.parts.near_periodic import drifting_lines
    x, z = realise(replace(spec, bands=None, realisation="random_phase"), length_m, seed, band, dx)
    om_lo, om_hi = band.omega_range
    centres = 2.0 * np.pi / np.asarray(spec.bands.wavelength_m)
    band_ms = np.asarray(spec.bands.psd_values) * np.diff(np.asarray(spec.bands.omega_edges))
    keep = (centres >= om_lo) & (centres <= om_hi)
    return x, z + drifting_lines(x, centres[keep], band_ms[keep], spec.coherence_length_m,
                                 np.random.default_rng([seed, 1]))


def realise_profile(spec: RoughnessSpec, length_m: float, seed: int, band: WavelengthBand,
                    dx: float | None = None, kind: str = "linear") -> RoughnessProfile:
    """:func:`realise` (or, for a near-periodic corrugation model, :func:`_realise_near_periodic`)
    wrapped as a periodic :class:`RoughnessProfile`."""
    if spec.realisation == "near_periodic":
        x, z = _realise_near_periodic(spec, length_m, seed, band, dx)
    else:
        x, z = realise(spec, length_m, seed, band, dx)
    return RoughnessProfile(x, z, periodic=True, period_m=x[1] * x.size, kind=kind,
                            source=f"{spec.name} realisation", seed=seed, band=band)
