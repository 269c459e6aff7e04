#!/usr/bin/env python3
"""Reconstruct the corrugation level against the paper's 20 dB (frequency domain, §4.3).

Prints the frequency-domain gain of the current models/roughness/corrugation.toml, the uniform level
shift that gives 20 dB (closed form; metro_exudyn.studies.corrugation_reconstruction) and the shifted
band levels to write into corrugation.toml and corrugation_near_periodic.toml.

Usage: python scripts/reconstruct_corrugation.py [--vehicle metro_b] [--gain 20]
"""
from __future__ import annotations

import argparse

from metro_exudyn.parts.roughness import load_roughness
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.studies.corrugation_reconstruction import PAPER_GAIN_DB, level_shift_for_gain


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", default="metro_b")
    ap.add_argument("--gain", type=float, default=PAPER_GAIN_DB, help="target gain [dB] (paper §4.3: 20)")
    a = ap.parse_args()
    r = level_shift_for_gain(load_vehicle(a.vehicle), load_roughness("corrugation"), a.gain)
    print(f"frequency-domain gain 40-80 Hz now {r['gain_before_dB']:.2f} dB; shift {r['shift_dB']:+.2f} dB "
          f"-> {r['gain_after_dB']:.2f} dB")
    print("level = [" + ", ".join(f"{x:.2f}" for x in r["levels_dB"]) + "]")


if __name__ == "__main__":
    main()
