"""Change detectors for every command's predictions: each case's --json summary against its golden
file, quantity by quantity, with the tolerance recorded beside each value (golden.py).  A failure
prints the table of what moved; a deliberate change is recorded with a docs/model_changes.md entry
and `make golden`."""
from __future__ import annotations

import json
import os

import pytest
from golden import CASE, CASES, compare, flatten, load_golden, table

from metro_exudyn.output.schemas import validate_summary

# cases that take more than a few seconds alone (the whole file: see README "Regression suite")
SLOW = {"ride", "fatigue", "compare", "paper_quick", "assess_quick", "assess_frequency", "uncertainty_quick",
        "ride_moving", "ride_helix", "spring_helix"}
REPORT = os.environ.get("METRO_EXUDYN_REGRESSION_REPORT")   # scripts/mutation_check.py reads what moved


def _report(case: str, rows) -> None:
    if REPORT:
        with open(REPORT, "a", encoding="utf-8") as f:
            f.write(json.dumps({"case": case, "moved": [r.quantity for r in rows]}) + "\n")


CASE_PARAMS = [pytest.param(c.name, marks=[pytest.mark.slow] if c.name in SLOW else []) for c in CASES]


@pytest.mark.parametrize("case", CASE_PARAMS)
def test_predictions_match_golden(case, summaries):
    golden = load_golden(case)
    rows = compare(golden, flatten(summaries[case].result()))
    _report(case, rows)
    assert not rows, "\n" + table(case, golden, rows)


@pytest.mark.parametrize("case", CASE_PARAMS)
def test_summary_matches_its_shipped_schema(case, summaries):
    """The same --json against output/schemas/<command>.schema.json (tests/test_json_schemas.py covers
    the options these cases do not run)."""
    validate_summary(CASE[case].argv[0], summaries[case].result())
