"""Does the prediction regression suite catch a model change, and say what moved?

Copies models/ once per mutation, changes one value in the copy, runs tests/regression against it
(``METRO_EXUDYN_MODELS``) and reports which mutations were caught and by which quantities.  The
unmutated copy runs first and must pass.  Not part of `make test`: it runs the suite once per
mutation (about as long as `pytest tests/regression` each).

    python scripts/mutation_check.py --json
    python scripts/mutation_check.py --mutation wheelset_mass_+3%     # one mutation (repeatable)
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUITE = ROOT / "tests" / "regression" / "test_predictions.py"


@dataclass(frozen=True)
class Mutation:
    name: str
    file: str          # under models/
    table: str         # the [table] the key is in
    key: str
    scale: float = 1.0
    add: float = 0.0

    def apply(self, models: Path) -> tuple[float, float]:
        """Change the value in the copy; (before, after)."""
        path = models / self.file
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
        table, done = "", None
        for i, line in enumerate(lines):
            head = re.match(r"^\[([^\]]+)\]\s*$", line.strip())
            if head:
                table = head.group(1).strip()
                continue
            m = re.match(rf"^(\s*{re.escape(self.key)}\s*=\s*\{{\s*value\s*=\s*)([-+0-9.eE]+)(.*)$", line, re.S)
            if table == self.table and m:
                before = float(m.group(2))
                after = before * self.scale + self.add
                lines[i] = f"{m.group(1)}{after!r}{m.group(3)}"
                done = (before, after)
                break
        if done is None:
            raise SystemExit(f"{path}: [{self.table}] {self.key} = {{ value = ... }} not found")
        path.write_text("".join(lines), encoding="utf-8")
        return done


MUTATIONS = (
    Mutation("inner_shear_modulus_+2%", "springs/primary_set.toml", "inner", "shear_modulus", scale=1.02),
    Mutation("slab60_fastener_loss_factor_+20%", "track/slab60.toml", "fastener", "loss_factor", scale=1.20),
    Mutation("primary_damper_+10%", "vehicle/metro_b.toml", "primary_damper", "damping", scale=1.10),
    Mutation("wheelset_mass_+3%", "vehicle/metro_b.toml", "wheelset", "mass", scale=1.03),
    Mutation("sn_slope_+0.5", "materials/spring_steel.toml", "sn_curve", "exponent", add=0.5),
)


def run_suite(models: Path, report: Path, pytest_args: list[str]) -> tuple[int, dict[str, list[str]], float]:
    """pytest over the suite with the models copy; (exit code, {case: moved quantities}, wall seconds)."""
    report.unlink(missing_ok=True)
    start = time.perf_counter()
    env = {**os.environ, "METRO_EXUDYN_MODELS": str(models), "METRO_EXUDYN_REGRESSION_REPORT": str(report)}
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(SUITE), *pytest_args],
                       capture_output=True, text=True, env=env, cwd=ROOT)
    moved = {}
    if report.exists():
        for line in report.read_text(encoding="utf-8").splitlines():
            rec = json.loads(line)
            moved[rec["case"]] = rec["moved"]
    if p.returncode not in (0, 1) or not moved:
        raise SystemExit(f"the regression suite did not run (exit {p.returncode}): {p.stdout[-1500:]}{p.stderr[-1500:]}")
    failed = [line for line in p.stdout.splitlines() if line.startswith("FAILED")]
    if p.returncode == 1 and not any(moved.values()):       # failures that are no moved quantity (e.g. a schema)
        print("\n".join(failed), file=sys.stderr)
    return p.returncode, moved, time.perf_counter() - start


def headline(moved: dict[str, list[str]], per_case: int) -> list[str]:
    """Up to ``per_case`` moved quantities per case, as ``case: quantity``."""
    return [f"{case}: {q}" for case, qs in sorted(moved.items()) for q in qs[:per_case]]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print a machine-readable summary")
    p.add_argument("--mutation", action="append", choices=[m.name for m in MUTATIONS], help="only these (repeatable)")
    p.add_argument("--per-case", type=int, default=5, help="moved quantities listed per case (default 5; all are counted)")
    p.add_argument("-k", dest="keyword", help="pytest -k expression: only these cases (e.g. 'spring or track')")
    args = p.parse_args()
    pytest_args = ["-k", args.keyword] if args.keyword else []
    chosen = [m for m in MUTATIONS if not args.mutation or m.name in args.mutation]
    out = {"unmutated": None, "mutations": []}
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "report.jsonl"
        base = Path(tmp) / "models"
        shutil.copytree(ROOT / "models", base)
        code, moved, wall = run_suite(base, report, pytest_args)
        out["unmutated"] = {"passed": code == 0, "cases": len(moved), "moved": headline(moved, args.per_case),
                            "wall_s": round(wall, 1)}
        progress = sys.stderr if args.json else sys.stdout     # --json keeps stdout for the summary
        print(f"unmutated models: {'pass' if code == 0 else 'FAIL'} ({len(moved)} cases)", file=progress, flush=True)
        for m in chosen:
            models = Path(tmp) / m.name
            shutil.copytree(ROOT / "models", models)
            before, after = m.apply(models)
            code, moved, wall = run_suite(models, report, pytest_args)
            counts = {case: len(qs) for case, qs in sorted(moved.items()) if qs}
            rec = {"name": m.name, "file": f"models/{m.file}", "key": f"{m.table}.{m.key}", "from": before, "to": after,
                   "caught": code == 1 and bool(counts), "cases_moved": counts, "quantities": headline(moved, args.per_case),
                   "wall_s": round(wall, 1)}
            out["mutations"].append(rec)
            print(f"{m.name}: {'caught' if rec['caught'] else 'NOT CAUGHT'} by {sum(counts.values())} quantities in "
                  f"{len(counts)} cases ({', '.join(f'{c} {n}' for c, n in counts.items())})", file=progress, flush=True)
            if not args.json:
                for q in rec["quantities"][:3 * args.per_case]:
                    print(f"    {q}")
    if args.json:
        print(json.dumps(out, indent=1))
    ok = out["unmutated"]["passed"] and all(m["caught"] for m in out["mutations"])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
