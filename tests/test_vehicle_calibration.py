"""The vehicle calibration (issue 14): targets only paper model data and system frequencies, held-out
quantities never read, plausibility constraints met by the adopted vehicle."""
import ast
import importlib
from pathlib import Path

import numpy as np
import pytest

from metro_exudyn.parts.track import load_track
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.studies import vehicle_calibration as cal

ROOT = Path(__file__).resolve().parents[1]
HELD_OUT_WORDS = ("stress", "rms", "ratio_slab", "corrugation", "critical", "contact", "margin", "peak", "psd",
                  "damage")
HELD_OUT_MODULES = ("metro_exudyn.analysis", "metro_exudyn.solvers.frequency", "metro_exudyn.solvers.ride",
                    "metro_exudyn.parts.roughness", "metro_exudyn.studies.paper", "metro_exudyn.studies.compare",
                    "metro_exudyn.studies.frequency_study")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_targets_are_paper_model_data_only():
    assert set(cal.TARGETS) == {"spring_set_load_N", "p2_slab60_Hz", "p2_slab20_Hz", "p2_booted_Hz",
                                "car_body_bounce_Hz"}
    for name in cal.TARGETS + cal.CONSTRAINTS:
        assert not any(w in name for w in HELD_OUT_WORDS), name


def test_calibration_code_never_imports_a_held_out_computation():
    for path in (ROOT / "src/metro_exudyn/studies/vehicle_calibration.py", ROOT / "scripts/calibrate_vehicle.py"):
        for mod in _imports(path):
            assert not mod.startswith(HELD_OUT_MODULES), (path.name, mod)


def test_evaluate_runs_with_every_held_out_computation_disabled(monkeypatch):
    """Break the stress, spectra, roughness and frequency-model code: the calibration must not notice."""
    def refuse(*a, **k):
        raise AssertionError("the calibration read a held-out quantity")
    for mod, names in (("metro_exudyn.analysis.frequency_records", ("summarise",)),
                       ("metro_exudyn.analysis.spectra", ("peak_frequency", "rms_from_psd")),
                       ("metro_exudyn.parts.roughness", ("open_roughness", "load_roughness")),
                       ("metro_exudyn.solvers.frequency", ("roughness_psd",))):
        m = importlib.import_module(mod)
        for n in names:
            monkeypatch.setattr(m, n, refuse)
    monkeypatch.setattr(importlib.import_module("metro_exudyn.solvers.frequency").FrequencyModel, "build", refuse)
    base = load_vehicle()
    r = cal.evaluate(base, {n: load_track(n) for n in cal.TRACKS}, {k: getattr(base, k) for k in cal.RANGES})
    assert not any(any(w in k for w in HELD_OUT_WORDS) for k in r), sorted(r)
    assert np.isfinite(r["score"])


def test_candidate_keeps_the_22kN_preload():
    """The car-body mass follows the lever: the static spring-set load stays at the paper's 22 kN."""
    from metro_exudyn.solvers.vehicle_response import static_loads
    base = load_vehicle()
    p = {k: getattr(base, k) for k in cal.RANGES} | {"bush_offset": 0.30, "spring_offset": 0.15}
    loads = static_loads(cal.candidate(base, p)).spring_set_load_N
    assert loads == pytest.approx(base.spring_set.preload, rel=0.02)


def test_range_edges_are_reported():
    p = {k: 0.5 * (lo + hi) for k, (lo, hi) in cal.RANGES.items()}
    assert cal.range_edges(p) == []
    p["damper_offset"] = 0.39          # 0.39 of 0.10-0.40: 3 % of the width from the edge
    assert len(cal.range_edges(p)) == 1 and cal.range_edges(p)[0].startswith("damper_offset")


def test_default_vehicle_meets_targets_and_plausibility_constraints():
    base = load_vehicle()
    tracks = {n: load_track(n) for n in cal.TRACKS}
    r = cal.evaluate(base, tracks, {k: getattr(base, k) for k in cal.RANGES}, check_load=True)
    for name, track in tracks.items():                   # paper §4.2: P2 61 / 38 / 42 Hz within 1 Hz
        assert abs(r[f"p2_{name}_Hz"] - track.paper_p2_frequency) <= 1.0, r
    assert abs(r["spring_set_load_N"] / 22e3 - 1) <= 0.02, r        # paper §2.2
    assert 0.8 <= r["car_body_bounce_Hz"] <= 1.2 and 0.1 <= r["car_body_bounce_damping_ratio"] <= 0.3, r
    assert 0.15 <= r["bogie_damping_ratio_min"] and r["bogie_damping_ratio_max"] <= 0.5, r
    assert cal.meets_everything(r, tracks)


def test_script_runs_its_candidates_on_the_project_executor():
    """No pool of its own (it would start a BLAS thread pool per worker): the search is the library's."""
    mods = _imports(ROOT / "scripts/calibrate_vehicle.py")
    assert not {"multiprocessing", "concurrent.futures"} & mods
    assert "cal.search(" in (ROOT / "scripts/calibrate_vehicle.py").read_text()
    assert "metro_exudyn.studies.executor" in _imports(ROOT / "src/metro_exudyn/studies/vehicle_calibration.py")


@pytest.mark.slow
def test_search_gives_the_same_candidates_on_two_workers_as_serially():
    """3 + 2 candidates: the fork pool returns every row, in the serial run's order, scores sorted."""
    base = load_vehicle()
    tracks = {n: load_track(n) for n in cal.TRACKS}
    serial = cal.search(base, tracks, samples=3, refine=2, seed=4, workers=1)
    pooled = cal.search(base, tracks, samples=3, refine=2, seed=4, workers=2)
    assert len(serial) == 5
    assert [r["score"] for r in serial] == sorted(r["score"] for r in serial)
    assert len(pooled) == len(serial)
    for a, b in zip(pooled, serial):          # spring_set_load_N is NaN (not solved) in both
        assert a == pytest.approx(b, rel=1e-9, nan_ok=True)
    for r in serial:
        assert all(lo <= r[k] <= hi for k, (lo, hi) in cal.RANGES.items())


def test_search_rejects_no_samples():
    from metro_exudyn.model.config import ModelError
    with pytest.raises(ModelError, match="--samples 0"):
        cal.search(load_vehicle(), {}, samples=0)
