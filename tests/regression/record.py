"""Re-record the prediction goldens (``make golden``): refuses unless docs/model_changes.md has a new,
complete entry (what changed in the model, why, by how much) that no golden names yet.

    python tests/regression/record.py                 # every case
    python tests/regression/record.py --case ride     # some cases (repeatable); the others keep their entry
    python tests/regression/record.py --check         # only the entry check (exit 2 when it refuses)

Each case runs twice, with BLAS held to one thread and left free; the change between the two runs
is the measured noise each tolerance is built from (golden.py).
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from importlib.metadata import version
from pathlib import Path

from golden import (
    CASE,
    CASES,
    FLOOR_REL,
    GOLDEN_DIR,
    MODEL_CHANGES,
    NOISE_FACTOR,
    _is_number,
    entry_problems,
    flatten,
    list_scales,
    model_change_entries,
    run_case,
    tolerance,
)

ONE_THREAD = {k: "1" for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


def new_entry() -> str:
    """The id of the newest docs/model_changes.md entry, if it is complete and no golden names it."""
    entries = model_change_entries()
    if not entries:
        raise SystemExit(f"{MODEL_CHANGES}: no entry (allowed: '## MC-NNN title' with **What changed**, **Why**, **By how much**)")
    newest = max(entries)
    missing = entry_problems(entries[newest])
    if missing:
        raise SystemExit(f"{MODEL_CHANGES}: {newest}: missing {', '.join(missing)} (each as '**Field**: text')")
    named = {json.loads(f.read_text(encoding="utf-8"))["model_change"] for f in GOLDEN_DIR.glob("*.json")}
    if newest in named:
        raise SystemExit(f"{MODEL_CHANGES}: no new entry since {newest}, which the goldens already record: add "
                         f"'## MC-{int(newest[3:]) + 1:03d} ...' saying what changed in the model, why and by how much")
    return newest


def record(case, ride_dirs: dict, entry: str) -> dict:
    free = flatten(run_case(case, ride_dirs["free"]))
    one = flatten(run_case(case, ride_dirs["one"], env=ONE_THREAD))
    if free.keys() != one.keys():
        raise SystemExit(f"{case.name}: the quantities differ between one and free BLAS threads: {sorted(free.keys() ^ one.keys())[:5]}")
    scales = list_scales(free)
    quantities, moved, worst = {}, 0, 0.0
    for path, v in free.items():
        if _is_number(v):
            noise = abs(float(v) - float(one[path]))
            moved += noise > 0
            worst = max(worst, noise / abs(float(v)) if v else 0.0)
            quantities[path] = {"value": v, "tolerance": tolerance(path, v, scales, noise)}
        else:
            if v != one[path]:
                raise SystemExit(f"{case.name}: {path} is {v!r} with free BLAS threads and {one[path]!r} with one")
            quantities[path] = {"value": v}
    return {
        "case": case.name, "what": case.what, "command": "metro-exudyn " + " ".join(case.argv) + " --json",
        "model_change": entry,
        "recorded_with": {"python": platform.python_version(), "machine": platform.machine(),
                          **{p: version(p) for p in ("metro-exudyn", "exudyn", "numpy", "scipy")}},
        "tolerance_rule": f"max({FLOOR_REL:g} x |value| (list elements: x the list's largest |element|), "
                          f"{NOISE_FACTOR:g} x |one-thread run - free-thread run|); text and integers as counted: exact",
        "noise": {"how": "the case run twice, BLAS (OpenBLAS/OpenMP/MKL) held to one thread and left free",
                  "quantities_that_moved": moved, "largest_relative_change": worst},
        "quantities": quantities,
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", action="append", choices=sorted(CASE), help="record only these cases")
    p.add_argument("--check", action="store_true", help="only check docs/model_changes.md")
    args = p.parse_args()
    try:
        entry = new_entry()
    except SystemExit as e:
        print(f"make golden: refused: {e}", file=sys.stderr)
        return 2
    if args.check:
        print(f"make golden: {entry} may be recorded")
        return 0
    cases = [CASE[n] for n in args.case] if args.case else list(CASES)
    if any(c.name == "fatigue" for c in cases) and not any(c.name == "ride" for c in cases):
        cases.insert(0, CASE["ride"])       # the fatigue case reads the ride case's directory
    GOLDEN_DIR.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        dirs = {"free": Path(tmp) / "free" / "ride", "one": Path(tmp) / "one" / "ride"}
        results = {}
        ride_first = [c for c in cases if c.name == "ride"]
        for c in ride_first:
            results[c.name] = record(c, dirs, entry)
            print(f"recorded {c.name}: {len(results[c.name]['quantities'])} quantities", flush=True)
        with ThreadPoolExecutor(max_workers=2) as pool:
            futures = {c.name: pool.submit(record, c, dirs, entry) for c in cases if c.name != "ride"}
            for name, f in futures.items():
                results[name] = f.result()
                print(f"recorded {name}: {len(results[name]['quantities'])} quantities", flush=True)
    for name, golden in results.items():    # written together, after every case ran
        (GOLDEN_DIR / f"{name}.json").write_text(json.dumps(golden, indent=1) + "\n", encoding="utf-8")
    print(f"make golden: {len(results)} goldens recorded for {entry}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
