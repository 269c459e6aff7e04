"""Nonlinear Hertzian wheel-rail contact and its linearisation (paper §3; Hertz theory: Johnson, Contact Mechanics, 1985, ch. 4).

F = C_H delta^(3/2) for delta > 0, zero otherwise (loss of contact); linearised about the static
wheel load W: k_H = dF/d delta = 1.5 C_H^(2/3) W^(1/3).
"""
from __future__ import annotations

import numpy as np


def hertz_force(hertz_constant: float, compression: np.ndarray) -> np.ndarray:
    """Contact force [N] for compression delta [m] (negative: no contact)."""
    return hertz_constant * np.maximum(compression, 0.0) ** 1.5


def static_compression(hertz_constant: float, wheel_load: float) -> float:
    """delta_0 = (W / C_H)^(2/3) [m]."""
    return (wheel_load / hertz_constant) ** (2.0 / 3.0)


def linear_stiffness(hertz_constant: float, wheel_load: float) -> float:
    """Tangent stiffness at the static load, 1.5 C_H^(2/3) W^(1/3) [N/m]."""
    return 1.5 * hertz_constant ** (2.0 / 3.0) * wheel_load ** (1.0 / 3.0)
