#!/usr/bin/env python3
"""Calibrate the vehicle values the paper omits (its Table 3) against the paper's model data only.

Targets, constraints and what is held out: metro_exudyn.studies.vehicle_calibration.  A random
(Latin-hypercube) search within the literature ranges is followed by a local refinement around the
best candidates; prints the current model and the best candidates, the targets, and every value that
ends within 5 % of a range edge.

Usage: python scripts/calibrate_vehicle.py [--samples 300] [--refine 150] [--seed 1] [--workers 2]
                                           [--executor local|dask] [--scheduler ADDR] [--csv FILE]

The candidates run on the project's executor (metro_exudyn.studies.executor: a local fork pool or
Dask), each worker's BLAS held to one thread.
"""
from __future__ import annotations

import argparse
import csv
import sys
import time

from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.track import load_track
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.studies import vehicle_calibration as cal


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=300, help="Latin-hypercube candidates")
    ap.add_argument("--refine", type=int, default=150, help="local candidates around the best six")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2, help="parallel evaluations (local processes or Dask workers)")
    ap.add_argument("--executor", choices=("local", "dask"), default="local")
    ap.add_argument("--scheduler", help="with --executor dask: address of a running Dask scheduler")
    ap.add_argument("--csv", help="write every candidate to this CSV")
    a = ap.parse_args()
    t0 = time.perf_counter()
    base = load_vehicle("metro_b")
    tracks = {n: load_track(n) for n in cal.TRACKS}
    try:
        rows = cal.search(base, tracks, a.samples, a.refine, a.seed, a.executor,
                          None if a.scheduler else a.workers, a.scheduler)
    except ModelError as e:
        print(f"calibrate_vehicle: error: {e}", file=sys.stderr)
        sys.exit(2)
    if a.csv:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    current = cal.evaluate(base, tracks, {k: getattr(base, k) for k in cal.RANGES}, check_load=True)
    # the rows shown with their spring-set load solved (the search leaves it NaN: unmet)
    rows[:8] = [cal.evaluate(base, tracks, {k: r[k] for k in cal.RANGES}, check_load=True) for r in rows[:8]]
    print(f"targets: {', '.join(cal.TARGETS)}; constraints: {', '.join(cal.CONSTRAINTS)}")
    print(f"{len(rows)} candidates ({a.samples} + {a.refine}), {time.perf_counter() - t0:.0f} s on {a.workers} workers")
    print("label    score  ok  P2 slab60/slab20/booted_Hz  body_Hz/zeta  bogie_zeta min/max  car_t  " + "  ".join(cal.RANGES))
    for label, r in [("current", current)] + [(f"#{i + 1}", r) for i, r in enumerate(rows[:8])]:
        print(f"{label:8s} {r['score']:7.3f} {'yes' if cal.meets_everything(r, tracks) else 'no ':3s} "
              f"{r['p2_slab60_Hz']:.2f}/{r['p2_slab20_Hz']:.2f}/{r['p2_booted_Hz']:.2f}  "
              f"{r['car_body_bounce_Hz']:.3f}/{r['car_body_bounce_damping_ratio']:.3f}  "
              f"{r['bogie_damping_ratio_min']:.3f}/{r['bogie_damping_ratio_max']:.3f}  {r['full_car_t']:.1f}  "
              + "  ".join(f"{r[k]:.4g}" for k in cal.RANGES))
    print(f"best candidate: largest spring-set load {rows[0]['spring_set_load_N'] / 1e3:.2f} kN (paper 22 kN)")
    print("best candidate, values within 5 % of a range edge: " + ("; ".join(cal.range_edges(rows[0])) or "none"))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
