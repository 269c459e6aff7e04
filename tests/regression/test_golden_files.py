"""The golden files and docs/model_changes.md agree: every case has a golden, every golden names a
complete entry, `make golden` refuses without a new one; and the comparison really fails on a move."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from golden import CASES, GOLDEN_DIR, ROOT, compare, entry_problems, flatten, list_scales, load_golden, model_change_entries, table, tolerance

RECORD = Path(__file__).resolve().parent / "record.py"


def test_every_case_has_a_golden_and_every_golden_a_case():
    assert {f.stem for f in GOLDEN_DIR.glob("*.json")} == {c.name for c in CASES}


@pytest.mark.parametrize("case", [c.name for c in CASES])
def test_golden_names_a_complete_model_change_entry(case):
    golden = load_golden(case)
    entries = model_change_entries()
    assert golden["model_change"] in entries, f"golden/{case}.json names {golden['model_change']}, not in docs/model_changes.md"
    assert entry_problems(entries[golden["model_change"]]) == []
    assert golden["command"].startswith("metro-exudyn ")


def test_make_golden_refuses_without_a_new_entry():
    """Every golden names the newest entry, so re-recording now must be refused (exit 2, one line)."""
    p = subprocess.run([sys.executable, str(RECORD), "--check"], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "no new entry since" in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_make_golden_runs_the_check_first():
    text = (ROOT / "Makefile").read_text(encoding="utf-8")
    assert "tests/regression/record.py" in text.split("golden:", 1)[1].split("\n\n", 1)[0]


def test_an_entry_lacking_a_field_is_incomplete():
    entries = model_change_entries("## MC-007: x\n**What changed**: the pad\n**Why**: \n")
    assert entry_problems(entries["MC-007"]) == ["Why", "By how much"]


SUMMARY = {"inputs": {"vehicle": {"mass": 1.0}}, "wall_time_s": 3.2,
           "stress_locations": [{"spring": "inner", "axle_box": 1, "rms_dynamic_MPa": 20.0, "peak_frequency_Hz": 57.5}],
           "psd": list(range(1, 101)), "critical": "inner", "source": "/x/y.toml"}


def _golden(summary):
    flat = flatten(summary)
    scales = list_scales(flat)
    return {"model_change": "MC-001", "quantities": {
        p: ({"value": v, "tolerance": tolerance(p, v, scales)} if isinstance(v, (int, float)) and not isinstance(v, bool)
            else {"value": v}) for p, v in flat.items()}}


def test_flatten_names_each_prediction_and_leaves_out_the_run_record():
    flat = flatten(SUMMARY)
    assert flat["stress_locations[0|spring=inner,axle_box=1].rms_dynamic_MPa"] == 20.0
    assert flat["psd[max]"] == 100 and flat["psd[argmax]"] == 99 and flat["psd[len]"] == 100
    assert not any(p.startswith(("inputs", "wall_time_s", "source")) for p in flat)


def test_a_move_beyond_its_tolerance_fails_and_the_table_says_what_moved():
    golden = _golden(SUMMARY)
    moved = json.loads(json.dumps(SUMMARY))
    moved["stress_locations"][0]["rms_dynamic_MPa"] *= 1 + 1e-4
    moved["critical"] = "outer"
    rows = compare(golden, flatten(moved))
    assert {r.quantity for r in rows} == {"stress_locations[0|spring=inner,axle_box=1].rms_dynamic_MPa", "critical"}
    text = table("ride", golden, rows)
    assert "rms_dynamic_MPa" in text and "+0.01%" in text and "tolerance" in text.splitlines()[1]


def test_a_move_inside_its_tolerance_and_a_nan_do_not_both_pass():
    golden = _golden(SUMMARY)
    near = json.loads(json.dumps(SUMMARY))
    near["stress_locations"][0]["peak_frequency_Hz"] *= 1 + 1e-8
    assert compare(golden, flatten(near)) == []
    near["stress_locations"][0]["peak_frequency_Hz"] = float("nan")
    assert len(compare(golden, flatten(near))) == 1


def test_a_missing_or_new_quantity_fails():
    golden = _golden(SUMMARY)
    renamed = json.loads(json.dumps(SUMMARY))
    renamed["critical_spring"] = renamed.pop("critical")
    assert {r.quantity for r in compare(golden, flatten(renamed))} == {"critical", "critical_spring"}
