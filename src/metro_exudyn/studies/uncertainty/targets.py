"""Values sampled through where they sit in their plausible window, not through the model value.

The primary damper acts on the bogie with the square of its offset from the arm pivot, and the
secondary damper and the bush damp the bogie too: sampled independently over their literature
ranges (3-15 kN s/m, 0.10-0.40 m, ...), more than half of the samples give bogie bounce damping
ratios outside what a vehicle engineer accepts (0.15-0.5), and a Sobol design, which drops a whole
block for one rejected row, would keep almost no block.  So the study samples the primary damping
*level* u in [0, 1] and sets, per sample, the coefficient c = c_lo + u (c_hi - c_lo) inside the
window [c_lo, c_hi] where the literature range 3-15 kN s/m and the bogie bounce damping ratio
0.15-0.5 overlap for that sample's vehicle.  The damping ratio is close to linear in c over the
window (measured: 0.407 / 0.464 / 0.580 at 3 / 4 / 6 kN s/m on the default vehicle), so the window
edges come from two mode solves and one secant step; the sample's own modes are then checked against every limit as
any other sample's (:func:`~metro_exudyn.studies.uncertainty.space.plausibility_violations`).
An empty window rejects the sample, with its reason.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.vehicle_plausibility import BOGIE_ZETA_RANGE

PRIMARY_DAMPING_LEVEL = "vehicle.primary_damping_level"
#: pseudo path -> SI unit (beside the sweep's model keys in the range file)
TARGET_UNITS = {PRIMARY_DAMPING_LEVEL: "1"}
EDGE_MARGIN = 0.002            # the window ends this far inside the damping-ratio limit


def bogie_bounce_damping_ratio(vehicle) -> float:
    """Largest damping ratio of the bogie bounce modes on rigid supports (the two bogies differ by
    about 0.01; the upper limit is the one the primary damper meets) (NaN when none is found)."""
    from metro_exudyn.solvers.vehicle_response import vehicle_modes
    z = [m["damping_ratio"] for m in vehicle_modes(vehicle, f_max=20.0) if m["name"] == "bogie bounce"]
    return float(np.max(z)) if z else float("nan")


def primary_damping_window(vehicle) -> tuple[float, float]:
    """[c_lo, c_hi] [N s/m]: the literature coefficient range (the vehicle calibration's) cut to
    where the bogie bounce damping ratio stays within the plausibility limits; ModelError if empty."""
    from metro_exudyn.studies.vehicle_calibration import RANGES
    lo, hi = RANGES["primary_damping"]
    z_lo_limit, z_hi_limit = BOGIE_ZETA_RANGE
    z0 = bogie_bounce_damping_ratio(replace(vehicle, primary_damping=lo))
    z1 = bogie_bounce_damping_ratio(replace(vehicle, primary_damping=2.0 * lo))
    if not (np.isfinite(z0) and np.isfinite(z1) and z1 > z0):
        raise ModelError(f"primary damper: no bogie bounce mode, or one it does not damp, at "
                         f"{lo / 1e3:g}-{2 * lo / 1e3:g} kN s/m")
    if z0 > z_hi_limit:
        raise ModelError(f"bogie bounce damping ratio {z0:.3f} with the least primary damper "
                         f"{lo / 1e3:g} kN s/m (allowed {z_lo_limit:g}-{z_hi_limit:g})")
    slope = (z1 - z0) / lo
    c_lo = max(lo, lo + (z_lo_limit - z0) / slope)
    c_hi = lo + (z_hi_limit - EDGE_MARGIN - z0) / slope
    if c_hi < hi:       # the ratio curves up a little: one secant step from the line's estimate
        z2 = bogie_bounce_damping_ratio(replace(vehicle, primary_damping=c_hi))
        c_hi = c_hi + (z_hi_limit - EDGE_MARGIN - z2) * (c_hi - 2.0 * lo) / (z2 - z1)
    return float(c_lo), float(min(hi, c_hi))


def primary_damping_for(vehicle, level: float) -> float:
    """The primary damper coefficient [N s/m] at ``level`` (0..1) of the vehicle's window."""
    c_lo, c_hi = primary_damping_window(vehicle)
    return c_lo + float(level) * (c_hi - c_lo)


def target_values(vehicle) -> dict:
    """The level of the vehicle's own coefficient (the default model must lie inside [0, 1])."""
    c_lo, c_hi = primary_damping_window(vehicle)
    return {PRIMARY_DAMPING_LEVEL: (vehicle.primary_damping - c_lo) / (c_hi - c_lo)}
