#!/usr/bin/env python3
"""Fatigue damage and life of the coil springs from a ride, rainflow against spectral, through the
public API only.

Runs a ride (or reads a ``metro-exudyn ride --out`` directory with ``--from``), counts rainflow
cycles of the total stress (ASTM E1049-85, Goodman, Miner on the torsional S-N curve) and compares
with the spectral methods (Dirlik, Tovo-Benasciutti, narrow band) on the same curve at the 1.2-coil
positions; prints damage per km, life and the critical position, and writes the files of
``metro-exudyn fatigue --out``.

    python scripts/fatigue_estimate.py [--quick] [--out DIR] [--force] [--from RUN_DIR]
                                       [--track T] [--roughness R] [--speed KMH] [--seed N]

``--quick``: a 12 s ride (10 s analysed) and 20 Gaussian records per location for the
record-length check, instead of the 62 s ride and 200.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import metro_exudyn as mx

QUICK_DURATION_S = 12.0
QUICK_SCATTER_RECORDS = 20
METHODS = ("rainflow", "dirlik", "tovo_benasciutti", "narrow_band")


def _g(x: float) -> str:
    return "inf" if x == math.inf else f"{x:.3g}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a short ride and few records for the scatter check")
    ap.add_argument("--out", default="out/fatigue_estimate", metavar="DIR", help="output directory")
    ap.add_argument("--force", action="store_true", help="replace an existing DIR")
    ap.add_argument("--from", dest="from_dir", metavar="RUN_DIR", help="a ride written by 'metro-exudyn ride --out'")
    ap.add_argument("--track", default="slab60")
    ap.add_argument("--roughness", default="aar5")
    ap.add_argument("--speed", type=float, default=90.0, help="running speed [km/h]")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sn-curve", default="spring_steel")
    a = ap.parse_args(argv)
    if Path(a.out).exists() and not a.force:       # before any work, not after it
        print(f"fatigue_estimate: error: {a.out}: output directory exists (use --force to replace it)", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    scatter = QUICK_SCATTER_RECORDS if a.quick else 200
    try:
        if a.from_dir:
            fr = mx.fatigue(a.from_dir, sn_curve=a.sn_curve, scatter_records=scatter)
        else:
            kw = {"duration_s": QUICK_DURATION_S} if a.quick else {}
            fr = mx.fatigue(track=a.track, roughness=a.roughness, speed_kmh=a.speed, seed=a.seed, sn_curve=a.sn_curve,
                            scatter_records=scatter, **kw)
        files = fr.write(a.out, force=a.force)
    except mx.ModelError as e:
        print(f"fatigue_estimate: error: {e}", file=sys.stderr)
        return 2
    rs = fr.stress
    print(f"{rs.case.get('track')}, {rs.case.get('roughness')}, seed {rs.case.get('seed')}: {rs.duration_s:.1f} s analysed "
          f"({rs.distance_km:.3f} km), {time.perf_counter() - t0:.1f} s wall")
    print("Damage per km [1/km] at 1.2 coils from each end (S-N: " + fr.sn_curve.description + "):")
    print("  box spring end      rainflow      Dirlik   Tovo-Ben.   narrow b.  Dirlik/RF  TB/RF   life [km]")
    for r in fr.records:
        d = {m: fr.damage_per_km(r["spring"], r["end"], r["axle_box"], m) for m in METHODS}
        print(f"  {r['axle_box']:3d} {r['spring']:6s} {r['end']:6s} " + " ".join(f"{d[m]:11.3g}" for m in METHODS)
              + f" {d['dirlik'] / d['rainflow']:10.2f} {d['tovo_benasciutti'] / d['rainflow']:6.2f}"
                f" {_g(fr.life_km(r['spring'], r['end'], r['axle_box'])):>11s}")
    for p in fr.analysis["pooled"]:
        print(f"  summed over the axle boxes, {p['spring']} {p['end']}: Dirlik / rainflow {p['dirlik_to_rainflow']:.2f}, "
              f"Tovo-Benasciutti / rainflow {p['tovo_benasciutti_to_rainflow']:.2f}")
    for (box, spring, end), v in fr.analysis["scatter"].items():
        print(f"  record length, box {box} {spring} {end}: Dirlik / rainflow of {v.n_records} Gaussian records of "
              f"{v.record_s:.1f} s: {v.dirlik_to_rainflow_p10:.2f}-{v.dirlik_to_rainflow_p90:.2f} (10-90 %)")
    c = fr.critical
    print(f"Critical position: {c.spring} spring, axle box {c.axle_box}, {c.coils_from_end:.2f} coils from the {c.end}; "
          f"life {_g(c.life_km)} km = {_g(c.life_years)} years at {fr.annual_km:g} km a year")
    print(f"Files in {a.out}: " + ", ".join(files.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
