"""Roughness profiles: seeded realisations of a spectrum and profiles evaluated anywhere along the rail.

Seeded Gaussian realisations as random-phase cosine sums with exact amplitudes (Shinozuka &
Jan 1972, J. Sound Vib. 25(1)): line k carries mean square a_k^2 / 2 = int over its cell of S,
so that the variance of a realisation equals the integral of S over the band; built by one IFFT.
A near-periodic corrugation model puts its bands on drifting-phase sinusoids instead
(:mod:`metro_exudyn.parts.roughness.near_periodic`).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import fft as _fft
from scipy.interpolate import CubicSpline

from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.roughness.psd import POINTS_PER_WAVELENGTH, RoughnessSpec, WavelengthBand, grid_spacing

LINES_PER_BLOCK = 1 << 17     # spectral lines computed at a time (a 65 s ride's realisation in one block)


class PeriodicUniformCubic:
    """The periodic cubic interpolating spline of samples on a uniform grid, as cubic B-splines.

    The same interpolant as ``CubicSpline(..., bc_type="periodic")`` (the periodic C2 cubic through
    the points is unique), with its coefficients from one FFT: (c[i-1] + 4 c[i] + c[i+1]) / 6 = z[i]
    is circulant. It holds one array of n coefficients, where CubicSpline holds 4 n and needs some
    ten times that while it solves: a 450 s ride's profile (1.2 million points) built in 230 MB of
    transient memory; this one in a few arrays of n."""

    def __init__(self, x0: float, dx: float, z):
        z = np.asarray(z, dtype=float)
        n = z.size
        symbol = (4.0 + 2.0 * np.cos(2.0 * math.pi * np.arange(n // 2 + 1) / n)) / 6.0
        zf = _fft.rfft(z)
        zf /= symbol                       # in place: one spectrum held, not two
        del symbol
        self.c = _fft.irfft(zf, n)
        self.x0, self.dx, self.n = float(x0), float(dx), n

    def __call__(self, q):
        u = (np.asarray(q, dtype=float) - self.x0) / self.dx
        i = np.floor(u)
        t = u - i
        i = i.astype(np.int64)
        c, n = self.c, self.n
        t2, t3 = t * t, t * t * t
        return (c[(i - 1) % n] * (1.0 - t) ** 3 + c[i % n] * (3.0 * t3 - 6.0 * t2 + 4.0)
                + c[(i + 1) % n] * (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) + c[(i + 2) % n] * t3) / 6.0


class RoughnessProfile:
    """z(x) on a grid, evaluated anywhere by interpolation (vectorised ``__call__``).

    A realisation is periodic (a Fourier series): x wraps modulo ``period_m``.  A measured
    profile is not: x outside [x_min, x_max] raises ValueError (check ``covers`` first).

    A realisation on the grid x_k = k dx (:meth:`on_grid`, what :func:`realise_profile` builds)
    holds its samples z and, cubic, the spline's coefficients: the grid and the closed arrays
    ``x``, ``z`` (the period's end point appended) are made when asked for, so that a long
    ride's profile (1.2 million points at 450 s) holds two arrays of n, not four."""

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
        self._set(x, z, None, periodic, period_m, kind, source, seed, band)
        if kind == "cubic":
            step = np.diff(x)
            uniform = periodic and np.all(np.abs(step - step[0]) <= 1e-9 * step[0])
            self._spline = (PeriodicUniformCubic(x[0], step[0], z[:-1]) if uniform
                            else CubicSpline(x, z, bc_type="periodic" if periodic else "not-a-knot"))

    @classmethod
    def on_grid(cls, dx: float, z, *, kind: str = "linear", source: str = "", seed: int | None = None,
                band: WavelengthBand | None = None) -> "RoughnessProfile":
        """The periodic profile of the samples z on x_k = k dx, k = 0..n-1 (period n dx)."""
        z = np.asarray(z, dtype=float)
        self = cls.__new__(cls)
        self._set(None, z, float(dx), True, float(dx) * z.size, kind, source, seed, band)
        if kind == "cubic":
            self._spline = PeriodicUniformCubic(0.0, self._dx, z)
        return self

    def _set(self, x, z, dx, periodic, period_m, kind, source, seed, band):
        # x, z: the closed arrays (None / open samples on the grid k dx when dx is given)
        if kind not in ("linear", "cubic"):
            raise ValueError(f"kind '{kind}' not allowed (allowed: linear, cubic)")
        self._x, self._z, self._dx = x, z, dx
        self.periodic, self.period_m, self.kind = periodic, period_m, kind
        self.source, self.seed, self.band = source, seed, band
        self._spline = None
        self._closed = None

    @property
    def x(self) -> np.ndarray:
        if self._dx is None:
            return self._x
        return np.arange(self._z.size + 1) * self._dx

    @property
    def z(self) -> np.ndarray:
        if self._dx is None:
            return self._z
        return np.append(self._z, self._z[0])

    @property
    def x_min(self) -> float:
        return 0.0 if self._dx is not None else float(self._x[0])

    @property
    def x_max(self) -> float:
        return self.period_m if self._dx is not None else float(self._x[-1])

    @property
    def max_spacing_m(self) -> float:
        return self._dx if self._dx is not None else float(np.max(np.diff(self._x)))

    def covers(self, x_lo: float, x_hi: float) -> bool:
        return self.periodic or (x_lo >= self.x_min and x_hi <= self.x_max)

    def __call__(self, x):
        q = np.asarray(x, dtype=float)
        if self.periodic:
            x0 = self.x_min
            q = x0 + np.mod(q - x0, self.period_m)
        elif q.size and (np.min(q) < self.x_min or np.max(q) > self.x_max):
            raise ValueError(f"x {np.min(q):g}..{np.max(q):g} m outside the profile "
                             f"{self.x_min:g}..{self.x_max:g} m ({self.source})")
        if self._spline is not None:
            return self._spline(q)
        if self._closed is None:
            self._closed = (self.x, self.z)
        return np.interp(q, *self._closed)

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid (one period for a realisation, without the closing point)."""
        if self._dx is not None:
            return np.arange(self._z.size) * self._dx, self._z
        if self.periodic:
            return self._x[:-1], self._z[:-1]
        return self._x, self._z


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
    om_lo, om_hi = band.omega_range
    rng = np.random.default_rng(seed)
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    # the lines a block at a time: the same values (elementwise, one phase stream) in a few MB,
    # where all at once a 450 s ride's 576 000 lines took ~40 MB of temporaries
    for a in range(1, n // 2, LINES_PER_BLOCK):
        k = np.arange(a, min(a + LINES_PER_BLOCK, n // 2))
        cell_lo = np.clip((k - 0.5) * d_om, om_lo, om_hi)
        cell_hi = np.clip((k + 0.5) * d_om, om_lo, om_hi)
        power = np.where(cell_hi > cell_lo, spec.mean_square(cell_lo, cell_hi), 0.0)  # a_k^2 / 2
        amp = np.sqrt(2.0 * power)
        phase = rng.uniform(0.0, 2.0 * math.pi, k.size)
        spectrum[k[0]:k[-1] + 1] = 0.5 * n * amp * np.exp(1j * phase)
    z = _fft.irfft(spectrum, n)
    del spectrum
    return np.arange(n) * dx, z


def _realise_near_periodic(spec: RoughnessSpec, length_m: float, seed: int, band: WavelengthBand,
                           dx: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Background as random phases (:func:`realise`), the bands as drifting-phase sinusoids
    (:func:`metro_exudyn.parts.roughness.near_periodic.drifting_lines`), each carrying its band's mean square."""
    from dataclasses import replace

    from metro_exudyn.parts.roughness.near_periodic import drifting_lines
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
    step = float(x[1])
    del x                                  # the grid is k dx: not held while the spline is built
    return RoughnessProfile.on_grid(step, z, kind=kind, source=f"{spec.name} realisation", seed=seed, band=band)
