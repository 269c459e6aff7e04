#!/usr/bin/env python3
"""Time domain against frequency domain on the same model, band by band, through the public API only.

Runs rides (seeds 1..N) and the frequency model on the same model description, roughness spectrum
and speed, and prints the 1/3-octave band table (time, frequency, difference, the time domain's
95 % confidence interval) of the inner-spring stress at 1.2 coils and the contact force of wheel 1,
the largest difference 16-160 Hz and the rms ratio; writes the band tables, PSDs and the overlay
figures of ``metro-exudyn compare --out``.

    python scripts/compare_domains.py [--quick] [--out DIR] [--force] [--track T,...]
                                      [--mode like-for-like|model-form] [--speed KMH]

``--quick``: one seed of 7 s (6 s analysed, Welch 2.5 s segments) instead of compare's 3 seeds x 12 s.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import metro_exudyn as mx

QUICK = {"seeds": 1, "duration_s": 7.0, "run_in_s": 1.0, "segment_s": 2.5}
SHOWN = ("inner_stress_bottom_axle1", "contact_force_wheel1")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one short seed instead of compare's defaults")
    ap.add_argument("--out", default="out/compare_domains", metavar="DIR", help="output directory")
    ap.add_argument("--force", action="store_true", help="replace an existing DIR")
    ap.add_argument("--track", default="slab60", help="comma-separated track names")
    ap.add_argument("--mode", default="like-for-like", choices=("like-for-like", "model-form"))
    ap.add_argument("--speed", type=float, default=90.0, help="running speed [km/h]")
    ap.add_argument("--workers", type=int, default=2, help="parallel ride processes")
    a = ap.parse_args(argv)
    if Path(a.out).exists() and not a.force:       # before any work, not after it
        print(f"compare_domains: error: {a.out}: output directory exists (use --force to replace it)", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    try:
        cr = mx.compare([t.strip() for t in a.track.split(",") if t.strip()], speed_kmh=a.speed, mode=a.mode,
                        workers=a.workers, **(QUICK if a.quick else {}))
        files = cr.write(a.out, force=a.force)
    except mx.ModelError as e:
        print(f"compare_domains: error: {e}", file=sys.stderr)
        return 2
    st = cr.summary["settings"]
    print(f"{cr}: {len(st['seeds'])} seed(s) x {st['analysed_s_per_seed']:g} s analysed, "
          f"{time.perf_counter() - t0:.1f} s wall")
    for track in cr.tracks:
        for name in SHOWN:
            q = cr.quantity(name, track)
            print(f"{track}: {q['label']} [dB re {q['level_reference']}]")
            print("   band [Hz]  time [dB]  freq [dB]  diff [dB]  95 % CI of time [dB]")
            for b in q["bands"]:
                lo, hi = b["time_ci_dB"]
                print(f"  {b['center_Hz']:9.1f} {b['time_dB']:10.2f} {b['frequency_dB']:10.2f} {b['difference_dB']:+10.2f}"
                      f"   {lo:+6.2f} / {hi:+6.2f}")
            print(f"  max |diff| 16-160 Hz: {cr.max_abs_difference_dB(name, track):.2f} dB; rms ratio time/frequency "
                  f"{q['rms_ratio_time_to_frequency']:.3f}")
    print(f"Files in {a.out}: " + ", ".join([*files.values(), "summary.json"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
