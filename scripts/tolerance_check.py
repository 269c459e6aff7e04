#!/usr/bin/env python3
"""How much the ride's reported numbers move with the Newton tolerance (a numerical setting).

Runs the same ride (slab60, 90 km/h, seed 1) with the default relative Newton tolerance and with a
reference one, and prints for every quantity the ride command reports per 1.2-coil location and per
wheel the largest relative change over locations and wheels.
Usage: python scripts/tolerance_check.py [--roughness aar5] [--duration 62] [--reference-tolerance 1e-4]
"""
from __future__ import annotations

import argparse
import dataclasses
import os

from metro_exudyn.solvers.ride import RideSettings
from metro_exudyn.studies import ride_study

STRESS_KEYS = ("rms_dynamic_MPa", "max_abs_dynamic_MPa", "peak_frequency_Hz", "damage_per_km_rainflow",
               "damage_per_km_dirlik")
CONTACT_KEYS = ("static_N", "rms_dynamic_N", "peak_frequency_Hz", "transfer_peak_frequency_Hz",
                "contact_loss_fraction")


def largest_change(reference: list[dict], other: list[dict], key: str) -> tuple[float, float, float]:
    """Largest |relative change| of ``key`` over the records, with the two values there."""
    best = (0.0, 0.0, 0.0)
    for a, b in zip(reference, other):
        change = abs(b[key] - a[key]) / abs(a[key]) if a[key] else abs(b[key] - a[key])
        if change >= best[0]:
            best = (change, a[key], b[key])
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--roughness", default="aar5")
    ap.add_argument("--duration", type=float, default=RideSettings.duration, help="simulated time incl. run-in [s]")
    ap.add_argument("--reference-tolerance", type=float, default=1e-4)
    a = ap.parse_args()
    default = RideSettings(duration=a.duration)
    runs = {}
    for label, settings in (("reference", dataclasses.replace(default, newton_relative_tolerance=a.reference_tolerance)),
                            ("default", default)):
        res, summary = ride_study.run("slab60", a.roughness, settings=settings)
        runs[label] = summary
        print(f"{label}: relative tolerance {settings.newton_relative_tolerance:g}, "
              f"{res.info['newton_iterations_per_step']:.2f} Newton iterations per step, "
              f"{res.info['jacobian_updates']} Jacobian updates, integration {res.info['integration_cpu_time_s']:.1f} s CPU "
              f"({settings.duration / res.info['integration_cpu_time_s']:.2f} simulated s per CPU s), "
              f"load average {os.getloadavg()[0]:.1f}")
    print(f"{a.roughness}, {a.duration:g} s: largest relative change, default against reference")
    for group, keys in (("stress_locations", STRESS_KEYS), ("contact", CONTACT_KEYS)):
        for key in keys:
            change, x, y = largest_change(runs["reference"][group], runs["default"][group], key)
            print(f"  {group}.{key}: {100 * change:.3f} % ({x:.6g} -> {y:.6g})")


if __name__ == "__main__":
    main()
