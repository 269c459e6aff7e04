#!/usr/bin/env python3
"""Time-domain assessment of the example line (`metro-exudyn assess --quick`) with the matrix assembly
against the reference assembly, alternating in one run; prints JSON.

    .venv/bin/python scripts/benchmark_assess.py [--seeds 3] [--workers 2] [--repeats 1] [--duty example_line]

Each run is a fresh `assess --quick --json --out DIR` (no resumed case), so both assemblies integrate
every condition ride. Reported per assembly: wall time of the command, CPU time of it and its workers
(RUSAGE_CHILDREN), and the rides' own wall time split by whether their wheels left the rail (the
cases' ``contact_loss_fraction`` > 0: the corrugated stretch) and by condition; the speedups are
reference / matrix. On a shared machine the CPU ratio is the one to read.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ASSEMBLIES = ("reference", "matrix")


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _one(assembly: str, a, work: Path) -> dict:
    out = work / f"{assembly}-{time.monotonic_ns()}"
    cmd = [sys.executable, "-m", "metro_exudyn", "assess", a.duty, "--quick", "--seeds", str(a.seeds),
           "--workers", str(a.workers), "--assembly", assembly, "--out", str(out), "--json"]
    cpu0, t0 = _children_cpu(), time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    if p.returncode != 0:
        raise SystemExit(f"benchmark_assess: {' '.join(cmd)} failed:\n{p.stderr[-2000:]}")
    summary = json.loads(p.stdout)
    rides = [json.loads(f.read_text()) for f in sorted((out / "cases").glob("*.json"))]
    loss = [r for r in rides if (r.get("contact_loss_fraction") or 0.0) > 0.0]
    return {"wall_s": wall, "cpu_s": cpu, "n_rides": len(rides),
            "rides_wall_s": sum(r["wall_time_s"] for r in rides),
            "contact_loss_rides": len(loss), "contact_loss_rides_wall_s": sum(r["wall_time_s"] for r in loss),
            "life_years": summary["life_years"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duty", default="example_line")
    ap.add_argument("--seeds", type=int, default=3, help="roughness realisations per condition (assess's default 3)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--repeats", type=int, default=1, help="alternating pairs")
    a = ap.parse_args()
    runs = {k: [] for k in ASSEMBLIES}
    load = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory(prefix="bench-assess-") as tmp:
        for i in range(a.repeats):
            for assembly in (ASSEMBLIES if i % 2 == 0 else ASSEMBLIES[::-1]):
                runs[assembly].append(_one(assembly, a, Path(tmp)))
                load.append(os.getloadavg()[0])

    def med(k, key):
        return statistics.median(r[key] for r in runs[k])

    doc = {k: {"wall_s": med(k, "wall_s"), "cpu_s": med(k, "cpu_s"), "rides_wall_s": med(k, "rides_wall_s"),
               "contact_loss_rides_wall_s": med(k, "contact_loss_rides_wall_s"), "runs": runs[k]} for k in ASSEMBLIES}
    for key in ("wall_s", "cpu_s", "rides_wall_s", "contact_loss_rides_wall_s"):
        doc[f"speedup_{key[:-2]}"] = doc["reference"][key] / doc["matrix"][key]
    ref, mat = doc["reference"], doc["matrix"]
    doc["speedup_rides_without_contact_loss"] = ((ref["rides_wall_s"] - ref["contact_loss_rides_wall_s"])
                                                 / (mat["rides_wall_s"] - mat["contact_loss_rides_wall_s"]))
    doc["contact_loss_share_of_ride_time_reference"] = ref["contact_loss_rides_wall_s"] / ref["rides_wall_s"]
    doc["settings"] = {"duty": a.duty, "seeds": a.seeds, "workers": a.workers, "repeats": a.repeats,
                       "load_average_1min": load}
    print(json.dumps(doc, indent=2))


if __name__ == "__main__":
    main()
