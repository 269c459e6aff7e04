"""A condition with a cycle beyond what the S-N curve permits at its mean has infinite Miner damage;
its share of a spring's damage is then the whole, never NaN (a NaN share read as 'valid')."""
import math

import numpy as np
import pytest

from metro_exudyn.parts.materials import load_sn_curve
from metro_exudyn.studies.service_life.assess import damage_share, validity_status


def test_damage_share_of_infinite_sums():
    assert damage_share(math.inf, math.inf) == 1.0
    assert damage_share(2.0, math.inf) == 0.0
    assert damage_share(1.0, 4.0) == 0.25 and damage_share(0.0, 0.0) == 0.0
    with pytest.raises(ValueError):
        damage_share(math.nan, 1.0)


def test_an_invalid_condition_with_infinite_damage_leaves_no_valid_life():
    sn = load_sn_curve().for_wire(0.0214)
    per = np.zeros((2, 2, 2))                 # [exposure, seed, position]
    per[0] = 1e-6                             # a valid condition
    per[1, 0, 0], per[1, 1, 0] = math.inf, 1e-3   # an invalid one, one seed beyond the curve
    positions = [{"spring": "inner", "axle_box": 1, "end": "top", "coils_from_end": 1.2}] * 2
    conditions = [{"section": "a", "stretch": "whole", "load_case": "tare", "speed_km_per_h": 90.0},
                  {"section": "b", "stretch": "corrugated", "load_case": "crush", "speed_km_per_h": 90.0}]
    out = validity_status(per, np.array([True, False]), positions, "inner", conditions, sn, 0.975)
    assert out["status"] == "no valid life" and out["invalid_share"] == 1.0
    assert out["valid_only"]["damage_per_year"] == pytest.approx(1e-6)


def test_an_infinite_damage_survives_the_condition_store():
    """The store is JSON (no infinity): an infinite damage is written as null and must read back as
    inf, not NaN (which made the example line's summary fail once a stopped ride's cycle passed the
    diagram's cap)."""
    import json

    from metro_exudyn.model.record import to_jsonable
    from metro_exudyn.studies.service_life.assess import _damage_per_km, _mean_damage_per_km
    row = {"positions": [{"axle_box": 1, "spring": "inner", "end": "top", "damage_per_km_rainflow": math.inf},
                         {"axle_box": 1, "spring": "inner", "end": "bottom", "damage_per_km_rainflow": 2e-9}]}
    stored = json.loads(json.dumps(to_jsonable(row)))
    assert stored["positions"][0]["damage_per_km_rainflow"] is None
    assert list(_damage_per_km(stored, "rainflow")) == [math.inf, 2e-9]
    assert _mean_damage_per_km([stored, row], (1, "inner", "top"), "rainflow") == math.inf
