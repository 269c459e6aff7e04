"""What a vehicle engineer accepts of a reconstructed vehicle: one set of limits for the
calibration (which must meet them) and the uncertainty study (which rejects samples that break them).

Not paper numbers: typical of passenger rail-vehicle suspension design (Iwnicki (ed.), Handbook of
Railway Vehicle Dynamics, CRC 2006; Wickens, Fundamentals of Rail Vehicle Dynamics, 2003) and of a
B-type metro car.  The damped modes are those of the vehicle on rigid supports
(:func:`metro_exudyn.solvers.vehicle_response.vehicle_modes`).
"""
from __future__ import annotations

CAR_BODY_BOUNCE_RANGE_HZ = (0.8, 1.2)      # car-body bounce near 1 Hz (ride comfort)
CAR_BODY_ZETA_RANGE = (0.1, 0.3)           # its damping ratio
BOGIE_ZETA_RANGE = (0.15, 0.5)             # bogie bounce and pitch damping ratios
FULL_CAR_MASS_RANGE_T = (35.0, 45.0)       # B-type metro car with bogies


def mode_violations(modes: list[dict]) -> list[str]:
    """One line per damped-mode limit the vehicle breaks (empty: accepted).

    Parameters
    ----------
    modes
        ``vehicle_modes`` rows: name, frequency_Hz, damping_ratio.
    """
    out = []
    body = next((m for m in modes if m["name"] == "car-body bounce"), None)
    if body is None:
        return ["no car-body bounce mode found"]
    lo, hi = CAR_BODY_BOUNCE_RANGE_HZ
    if not lo <= body["frequency_Hz"] <= hi:
        out.append(f"car-body bounce {body['frequency_Hz']:.3f} Hz (allowed {lo:g}-{hi:g} Hz)")
    lo, hi = CAR_BODY_ZETA_RANGE
    if not lo <= body["damping_ratio"] <= hi:
        out.append(f"car-body bounce damping ratio {body['damping_ratio']:.3f} (allowed {lo:g}-{hi:g})")
    bogie = [m for m in modes if m["name"].startswith("bogie")]
    if len(bogie) < 2:
        out.append(f"{len(bogie)} bogie bounce/pitch modes found (allowed: at least 2)")
    lo, hi = BOGIE_ZETA_RANGE
    for m in bogie:
        if not lo <= m["damping_ratio"] <= hi:
            out.append(f"{m['name']} damping ratio {m['damping_ratio']:.3f} (allowed {lo:g}-{hi:g})")
    return out


def full_car_violation(full_car_t: float) -> list[str]:
    """The full-car mass limit as a violation line (empty: accepted)."""
    lo, hi = FULL_CAR_MASS_RANGE_T
    return [] if lo <= full_car_t <= hi else [f"full car {full_car_t:.1f} t (allowed {lo:g}-{hi:g} t)"]
