"""Near-periodic profile lines: sinusoids whose phase drifts as a Wiener process.

Measured long-wavelength corrugation is a wavetrain that keeps its wavelength and, over some tens of
wavelengths, its phase (Grassie, Proc. IMechE F 223, 2009).  One line of mean square ms at
wavenumber Omega_c is z(x) = sqrt(2 ms) cos(Omega_c x + phi(x)) with phi a Wiener process of
diffusion 1 / L_c: its autocorrelation is ms cos(Omega_c r) exp(-|r| / L_c), its spectrum a
Lorentzian of half-width 1 / L_c [rad/m] about Omega_c, and its envelope constant (kurtosis 1.5, a
Gaussian's is 3).
"""
from __future__ import annotations

import math

import numpy as np


def drifting_lines(x: np.ndarray, wavenumbers_rad_per_m, mean_squares_m2, coherence_length_m: float,
                   rng: np.random.Generator) -> np.ndarray:
    """Sum of drifting-phase lines on the uniform periodic grid ``x`` (period = x[1] * len(x)).

    Each line is put on a whole number of cycles over the period and its phase walk is detrended to
    close over the period, so the profile stays periodic."""
    x = np.asarray(x, dtype=float)
    dx = x[1] - x[0]
    period = dx * x.size
    z = np.zeros(x.size)
    for om_c, ms in zip(np.atleast_1d(wavenumbers_rad_per_m), np.atleast_1d(mean_squares_m2)):
        cycles = max(1, round(om_c * period / (2.0 * np.pi)))
        steps = rng.normal(0.0, math.sqrt(2.0 * dx / coherence_length_m), x.size)
        walk = np.concatenate([[0.0], np.cumsum(steps[:-1])])
        walk -= (x / period) * (walk[-1] + steps[-1])          # closes over the period
        z += math.sqrt(2.0 * ms) * np.cos(2.0 * np.pi * cycles * x / period + rng.uniform(0.0, 2.0 * np.pi) + walk)
    return z
