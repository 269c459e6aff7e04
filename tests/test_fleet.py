"""Fleet numbers (issue 27 item 6) against the closed forms of a log-normal life with known parameters."""
from __future__ import annotations

import json
import math
from statistics import NormalDist

import pytest

from metro_exudyn.cli.main import main
from metro_exudyn.parts.duty import Fleet, load_duty
from metro_exudyn.studies.service_life.fleet import (
    fleet_numbers,
    fracture_probability,
    interval_at_probability,
    life_log10_std,
)

FLEET = Fleet(cars=10, spring_sets_per_car=8, design_life_years=30.0, inspection_target_probability=0.01)


def test_fracture_probability_is_the_lognormal_cdf():
    """L_50 = 100 years, s = 0.5: P(L < 100 / 10^0.5) = Phi(-1); at the median one half."""
    assert fracture_probability(100.0, 0.5, 100.0 / 10 ** 0.5) == pytest.approx(NormalDist().cdf(-1.0), rel=1e-12)
    assert fracture_probability(100.0, 0.5, 100.0) == pytest.approx(0.5)
    assert fracture_probability(1e6, 0.3, 1.0) == pytest.approx(NormalDist().cdf(-20.0), rel=1e-6)  # far tail, not 0
    assert fracture_probability(10.0, 0.0, 9.9) == 0.0 and fracture_probability(10.0, 0.0, 10.0) == 1.0


def test_inspection_interval_is_where_the_probability_reaches_the_target():
    t = interval_at_probability(100.0, 0.5, 0.01)
    assert t == pytest.approx(100.0 * 10 ** (0.5 * NormalDist().inv_cdf(0.01)))
    assert fracture_probability(100.0, 0.5, t) == pytest.approx(0.01)


def test_scatter_combines_sn_and_seed_mean():
    bounds = {"sn_log10_life_std": 0.3, "seed_log10_std": 0.4, "n_seeds": 4}
    assert life_log10_std(bounds) == pytest.approx(math.hypot(0.3, 0.2))
    assert life_log10_std({**bounds, "seed_log10_std": None}) == pytest.approx(0.3)


def test_fleet_numbers_closed_form():
    """80 springs of each kind; a valid inner spring (L_50 = 50 years) and an outer one without a
    valid life, counted on its valid conditions' life and said so."""
    life = {"inner": {"median": 50.0, "sn_log10_life_std": 0.3, "seed_log10_std": None, "n_seeds": 1},
            "outer": {"median": 1.0, "sn_log10_life_std": 0.3, "seed_log10_std": None, "n_seeds": 1}}
    status = {"inner": {"status": "valid", "valid_only": None},
              "outer": {"status": "no valid life", "valid_only": {"median": 400.0, "log10_std": 0.3}}}
    f = fleet_numbers(FLEET, life, status)
    inner, outer = f["springs"]["inner"], f["springs"]["outer"]
    phi = NormalDist().cdf
    assert inner["n_springs"] == 80 and inner["basis"] == "all conditions"
    assert inner["fracture_probability_design_life"] == pytest.approx(phi(math.log10(30 / 50) / 0.3))
    assert inner["fractures_per_year"] == pytest.approx(80 * phi(math.log10(1 / 50) / 0.3))
    assert inner["fractures_per_year_renewal"] == pytest.approx(80 / (50 * math.exp(0.5 * (0.3 * math.log(10)) ** 2)))
    assert inner["inspection_interval_years"] == pytest.approx(50 * 10 ** (0.3 * NormalDist().inv_cdf(0.01)))
    assert outer["basis"].startswith("valid conditions only") and outer["median_life_years"] == 400.0
    assert f["fractures_per_year"] == pytest.approx(inner["fractures_per_year"] + outer["fractures_per_year"])
    assert f["inspection_interval_years"] == inner["inspection_interval_years"]
    assert fleet_numbers(None, life, status) is None


def test_example_line_states_its_fleet():
    f = load_duty().fleet
    assert (f.cars, f.spring_sets_per_car, f.inspection_target_probability) == (180, 8, 0.01)
    assert f.design_life_years == pytest.approx(30.0)


def test_assess_frequency_domain_reports_the_fleet(capsys):
    assert main(["assess", "--domain", "frequency", "--workers", "1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    f = s["fleet"]
    assert {"fracture_probability_design_life", "fractures_per_year", "inspection_interval_years"} <= set(f)
    for sp in ("inner", "outer"):    # no valid life on the example line: counted on the valid conditions
        v = f["springs"][sp]
        assert v["n_springs"] == 1440 and v["basis"].startswith("valid conditions only")
        assert v["median_life_years"] == s["life_years"][sp]["valid_only"]["median"]
        assert 0 <= v["fracture_probability_design_life"] < 0.5 and v["inspection_interval_years"] > 0
