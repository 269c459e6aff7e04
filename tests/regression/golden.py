"""The prediction regression suite's machinery: a command's ``--json`` summary flattened into named
quantities, compared with its golden file, and the change table a failure prints.

A golden file (``golden/<case>.json``) holds, per quantity, the recorded value and its tolerance.
A tolerance is the larger of

* ``FLOOR_REL`` x |value| (for a list element: x the largest |element| of its list, so that a
  spectrum's near-zero bins do not get a tolerance of zero): a precaution for another CPU's
  floating-point rounding, since reruns on this machine are bit-identical, and
* ``NOISE_FACTOR`` x the change measured between two runs of the same case with BLAS held to one
  thread and left free (``record.py``): where threads loosen a quantity, its tolerance says so.

Each golden names the ``docs/model_changes.md`` entry it was recorded for (``MC-NNN``).
"""
from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOLDEN_DIR = Path(__file__).resolve().parent / "golden"
MODEL_CHANGES = ROOT / "docs" / "model_changes.md"

FLOOR_REL = 1e-6          # relative floor of every tolerance (see the module docstring)
NOISE_FACTOR = 10.0       # tolerance over the measured thread-to-thread change
LONG_LIST = 24            # longer numeric lists are kept as their summary (len, min, max, mean, argmax)

# Keys that describe the run, not the model's answer: the echoed inputs (the model description
# itself, which a change of a model file would trivially "catch"), timings and file locations.
# The echoed inputs are ``inputs``/``record`` (the run record), ``duty``, ``sn_curve``, ``ranges`` and ``provenance``.
SKIPPED_KEYS = {"inputs", "record", "duty", "sn_curve", "ranges", "provenance", "wall_time_s", "sim_seconds_per_wall_second",
                "peak_rss_MB",
                "timings_s", "warnings", "wall_s", "cpu_s", "elapsed_s", "version", "exudyn_version", "source", "out", "out_dir",
                "files", "run_dir", "path"}
SKIPPED_SUFFIXES = ("_wall_s", "_wall_time_s", "_seconds_per_wall_second", "_file", "_dir", "_path")


# ---------------------------------------------------------------------------------------------------------
# The cases: one command line each, as a user types it (--json is added).  ``{ride_dir}`` is the
# directory the ``ride`` case writes, so the fatigue golden reads the same 62 s ride; ``{work_dir}``
# holds what the other cases write.  Not inside ``{ride_dir}``: the cases run two at a time in the
# order of a set (its string hashes change from run to run), and the ride's --force replaces its
# directory, which once removed the remedies case's files while it ran (a fresh CI run failed so).

@dataclass(frozen=True)
class Case:
    name: str
    argv: tuple[str, ...]
    what: str


CASES = (
    Case("ride", ("ride", "--no-progress", "--out", "{ride_dir}"), "the default 62 s ride (slab60, AAR5, 90 km/h, seed 1)"),
    Case("fatigue", ("fatigue", "--from", "{ride_dir}"), "rainflow and spectral damage of that ride"),
    Case("frequency", ("frequency",), "the frequency-domain model on the three tracks"),
    Case("spring", ("spring",), "the spring set's chain model"),
    Case("spring_helix", ("spring", "--model", "helix"), "the spring set's helical-wire model"),
    Case("track", ("track",), "track receptances and P2"),
    Case("vehicle", ("vehicle",), "static loads, modes, wheel receptance and P2"),
    Case("compare", ("compare", "--no-progress", "--seeds", "2", "--workers", "2"),
         "time against frequency domain, 1/3-octave bands (2 seeds x 12 s)"),
    Case("paper_quick", ("paper", "--quick", "--workers", "2"), "the paper table, short rides"),
    Case("assess_quick", ("assess", "--quick", "--seeds", "2", "--workers", "2"), "service life, time domain, 12 s rides, 2 seeds"),
    Case("assess_frequency", ("assess", "--domain", "frequency", "--workers", "2"), "service life, frequency domain"),
    Case("uncertainty_quick", ("uncertainty", "--quick", "--workers", "2"), "uncertainty study, small design"),
    Case("ride_moving", ("ride", "--moving", "--duration", "6", "--no-progress"), "moving vehicle on discrete supports, 6 s"),
    Case("ride_helix", ("ride", "--spring-model", "helix", "--duration", "6", "--no-progress"), "helix springs at axle box 1, 6 s"),
    Case("measured", ("measured", "examples/measured/run.mf4", "--map", "examples/measured/map.toml", "--simulate"),
         "the example campaign against the frequency model, segment by segment"),
    Case("identify", ("identify", "examples/measured/run.mf4", "--map", "examples/measured/map.toml",
                      "--out", "{work_dir}/identify"), "the example campaign's wheelset mass and inner coil diameter fitted"),
    Case("design_quick", ("design", "--quick", "--out", "{work_dir}/design"), "spring redesign search, quick"),
    Case("remedies", ("remedies", "--spring", "models/springs/primary_set.toml", "--samples", "2",
                      "--out", "{work_dir}/remedies"),
         "the remedies table on the example line (today's drawing as the redesign row, 2 samples) and both limits"),
)
CASE = {c.name: c for c in CASES}


def run_case(case: Case, ride_dir: Path, env: dict | None = None) -> dict:
    """The case's ``--json`` summary, from a fresh process as a user runs it (``{work_dir}``: beside
    ``ride_dir``, never inside it)."""
    work_dir = Path(ride_dir).parent / f"{Path(ride_dir).name}-work"
    argv = [a.replace("{ride_dir}", str(ride_dir)).replace("{work_dir}", str(work_dir)) for a in case.argv]
    if "--out" in argv:
        argv.append("--force")
    p = subprocess.run([sys.executable, "-m", "metro_exudyn", *argv, "--json"], capture_output=True, text=True,
                       env={**os.environ, **(env or {})}, cwd=ROOT)
    if p.returncode != 0:
        raise RuntimeError(f"metro-exudyn {' '.join(argv)}: exit {p.returncode}: {p.stderr.strip()[-2000:]}")
    return json.loads(p.stdout)


# ---------------------------------------------------------------------------------------------------------
# Flattening a summary into named quantities

def _skipped(key: str) -> bool:
    return key in SKIPPED_KEYS or key.endswith(SKIPPED_SUFFIXES) or key.startswith("_")


def _label(item: dict) -> str:
    """A list element's identity for the table: its short text/integer fields (``spring=inner``)."""
    ids = [f"{k}={v}" for k, v in item.items()
           if isinstance(v, (str, int)) and not isinstance(v, bool) and not _skipped(k) and len(str(v)) <= 24][:4]
    return ",".join(ids)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def flatten(obj, prefix: str = "") -> dict[str, object]:
    """``{path: value}`` for every leaf of a summary (numbers, text, booleans, null); long numeric
    lists as ``path[len|min|max|mean|argmax]``; list elements as ``path[i]`` or ``path[i|label]``."""
    out: dict[str, object] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            if not _skipped(str(k)):
                out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(obj, list):
        if len(obj) > LONG_LIST and all(_is_number(v) for v in obj):
            vals = [float(v) for v in obj]
            out[f"{prefix}[len]"] = len(vals)
            out[f"{prefix}[min]"] = min(vals)
            out[f"{prefix}[max]"] = max(vals)
            out[f"{prefix}[mean]"] = math.fsum(vals) / len(vals)
            out[f"{prefix}[argmax]"] = max(range(len(vals)), key=vals.__getitem__)
        else:
            for i, v in enumerate(obj):
                label = _label(v) if isinstance(v, dict) else ""
                out.update(flatten(v, f"{prefix}[{i}|{label}]" if label else f"{prefix}[{i}]"))
    elif isinstance(obj, str) and ("/" in obj or "\\" in obj):
        pass                     # a file location: where the run was, not what it found
    else:
        out[prefix] = obj
    return out


def list_scales(flat: dict[str, object]) -> dict[str, float]:
    """Per list (path up to its last ``[``), the largest |element|: the list's own scale."""
    scales: dict[str, float] = {}
    for path, v in flat.items():
        if _is_number(v) and path.endswith("]") and "|" not in path.rsplit("[", 1)[1]:
            parent = path.rsplit("[", 1)[0]
            scales[parent] = max(scales.get(parent, 0.0), abs(float(v)))
    return scales


def tolerance(path: str, value, scales: dict[str, float], noise: float = 0.0) -> float:
    """The tolerance of one numeric quantity (module docstring)."""
    parent = path.rsplit("[", 1)[0] if path.endswith("]") else None
    scale = max(abs(float(value)), scales.get(parent, 0.0) if parent else 0.0)
    return max(FLOOR_REL * scale, NOISE_FACTOR * noise)


# ---------------------------------------------------------------------------------------------------------
# Comparing with the golden file

@dataclass
class Row:
    quantity: str
    golden: object
    now: object
    tolerance: float | None

    @property
    def change(self) -> str:
        if _is_number(self.golden) and _is_number(self.now):
            d = float(self.now) - float(self.golden)
            rel = f" ({d / float(self.golden):+.2%})" if self.golden else ""
            return f"{d:+.4g}{rel}"
        return "differs"


def compare(golden: dict, now_flat: dict[str, object]) -> list[Row]:
    """The quantities outside their tolerance, and those missing or new."""
    rows = []
    for path, rec in golden["quantities"].items():
        value, tol = rec["value"], rec.get("tolerance")
        if path not in now_flat:
            rows.append(Row(path, value, "(missing)", tol))
            continue
        now = now_flat[path]
        if _is_number(value) and _is_number(now):
            if not abs(float(now) - float(value)) <= tol:      # NaN fails
                rows.append(Row(path, value, now, tol))
        elif now != value:
            rows.append(Row(path, value, now, None))
    for path in now_flat.keys() - golden["quantities"].keys():
        rows.append(Row(path, "(not recorded)", now_flat[path], None))
    return rows


def table(case: str, golden: dict, rows: list[Row], limit: int = 60) -> str:
    """The change table a failure prints: quantity, golden, now, change, tolerance."""
    def fmt(v):
        return f"{v:.6g}" if _is_number(v) else str(v)
    head = (f"{case}: {len(rows)} of {len(golden['quantities'])} quantities moved against golden/{case}.json "
            f"(recorded for {golden['model_change']}); a deliberate change needs a docs/model_changes.md entry and `make golden`")
    lines = [head, f"{'quantity':<70} {'golden':>14} {'now':>14} {'change':>22} {'tolerance':>10}"]
    for r in sorted(rows, key=lambda r: r.quantity)[:limit]:
        lines.append(f"{r.quantity[:70]:<70} {fmt(r.golden):>14} {fmt(r.now):>14} {r.change:>22} "
                     f"{fmt(r.tolerance) if r.tolerance is not None else 'exact':>10}")
    if len(rows) > limit:
        lines.append(f"... and {len(rows) - limit} more")
    return "\n".join(lines)


def load_golden(case: str) -> dict:
    return json.loads((GOLDEN_DIR / f"{case}.json").read_text(encoding="utf-8"))


# ---------------------------------------------------------------------------------------------------------
# docs/model_changes.md: one entry per recorded change of the predictions

ENTRY = re.compile(r"^## (MC-\d{3})\b(.*)$", re.M)
REQUIRED_FIELDS = ("What changed", "Why", "By how much")


def model_change_entries(text: str | None = None) -> dict[str, str]:
    """``{id: body}`` of the entries in docs/model_changes.md, in file order."""
    text = MODEL_CHANGES.read_text(encoding="utf-8") if text is None else text
    marks = list(ENTRY.finditer(text))
    return {m.group(1): text[m.end():(marks[i + 1].start() if i + 1 < len(marks) else len(text))]
            for i, m in enumerate(marks)}


def entry_problems(body: str) -> list[str]:
    """What an entry lacks: each of REQUIRED_FIELDS as ``**Field**:`` followed by text."""
    missing = []
    for f in REQUIRED_FIELDS:
        m = re.search(rf"\*\*{re.escape(f)}\*\*:?\s*(.*)", body)
        if not m or not m.group(1).strip(" .:-"):
            missing.append(f)
    return missing
