#!/usr/bin/env python3
"""A time-domain ride and its spectra and figures, through the public API only.

Runs the coupled vehicle-track ride (paper §4.1: slab track, AAR class 5, 90 km/h by default),
prints the stress at 1.2 coils from each end of both springs (static, rms and largest dynamic
stress, PSD peak) and the contact forces, and writes the ride's files (histories, spectra.csv,
Figs. 7, 8, 9 and 11, summary.json with the resolved model, seed and version), the directory
whole or not at all.

    python scripts/ride_simulation.py [--quick] [--out DIR] [--force] [--track T] [--roughness R]
                                      [--speed KMH] [--seed N] [--duration S]

``--quick``: 8 s simulated (6 s analysed) instead of the ride's default 62 s.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import metro_exudyn as mx

QUICK_DURATION_S = 8.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"{QUICK_DURATION_S:g} s simulated instead of the default ride")
    ap.add_argument("--out", default="out/ride_simulation", metavar="DIR", help="output directory")
    ap.add_argument("--force", action="store_true", help="replace an existing DIR")
    ap.add_argument("--track", default="slab60")
    ap.add_argument("--roughness", default="aar5")
    ap.add_argument("--speed", type=float, default=90.0, help="running speed [km/h]")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--duration", type=float, default=None, help="simulated time incl. run-in [s]")
    a = ap.parse_args(argv)
    duration = a.duration if a.duration is not None else (QUICK_DURATION_S if a.quick else None)
    if Path(a.out).exists() and not a.force:       # before any work, not after it
        print(f"ride_simulation: error: {a.out}: output directory exists (use --force to replace it)", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    try:
        kw = {} if duration is None else {"duration_s": duration}
        run = mx.ride(track=a.track, roughness=a.roughness, speed_kmh=a.speed, seed=a.seed, **kw)
        files = run.write(a.out, force=a.force)
    except mx.ModelError as e:
        print(f"ride_simulation: error: {e}", file=sys.stderr)
        return 2
    print(f"{run}: {time.perf_counter() - t0:.1f} s wall")
    print("Stress at 1.2 coils from each end, axle box 1:")
    print("  spring end     static [MPa]  rms dyn [MPa]  max|dyn| [MPa]  PSD peak [Hz]")
    for spring in ("inner", "outer"):
        for end in ("bottom", "top"):
            h = run.stress(spring, end, 1.2, axle_box=1)
            p = h.psd()
            print(f"  {spring:6s} {end:6s} {h.static / 1e6:12.1f} {p.rms() / 1e6:14.2f} {h.max_abs_dynamic / 1e6:15.2f} "
                  f"{p.peak_frequency():14.1f}")
    print("Contact force:  wheel  static [kN]  rms dyn [kN]  PSD peak [Hz]  min [kN]")
    for w in (1, 2, 3, 4):
        f = run.contact_force(w)
        p = f.psd()
        print(f"  {w:20d} {f.static / 1e3:12.2f} {p.rms() / 1e3:13.2f} {p.peak_frequency():14.1f} {f.values.min() / 1e3:9.2f}")
    along = run.stress_along_spring("inner", axle_box=1)
    i = int(along["rms_dynamic_Pa"].argmax())
    print(f"Largest rms dynamic stress along the inner spring: {along['rms_dynamic_Pa'][i] / 1e6:.2f} MPa at "
          f"{along['coils_from_bottom'][i]:.2f} coils from the bottom")
    print(f"Files in {a.out}: " + ", ".join([*files.values(), "summary.json"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
