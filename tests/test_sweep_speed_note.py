"""The sweep's speed note says what its own table shows: 'not monotonic' only when the inner-spring
stress falls somewhere along a speed curve, otherwise that it rises at every step."""
import json
from types import SimpleNamespace

import numpy as np

from metro_exudyn.cli.main import main
from metro_exudyn.output.sweep_files import rises_with_speed
from metro_exudyn.studies.sweep import parse_param


def _grid(*params):
    return SimpleNamespace(axes=[parse_param(p) for p in params])


def _rows(track_rms):
    return [{"speed_km_per_h": v, "track": t, "inner_rms_dynamic_MPa": rms}
            for t, values in track_rms.items() for v, rms in zip((80.0, 90.0, 100.0), values)]


def test_rises_with_speed_per_curve():
    grid = _grid("speed=80:100:10", "track=slab60,booted")
    assert rises_with_speed(grid, _rows({"slab60": (15.7, 19.4, 20.6), "booted": (10.1, 11.8, 13.1)})) is True
    # one track dipping between 90 and 100 km/h makes the grid not monotonic
    assert rises_with_speed(grid, _rows({"slab60": (15.7, 19.4, 19.3), "booted": (10.1, 11.8, 13.1)})) is False
    assert rises_with_speed(_grid("track=slab60,booted"), _rows({"slab60": (15.7,), "booted": (10.1,)})) is None


def test_cli_note_agrees_with_its_table(tmp_path, capsys):
    argv = ["sweep", "--domain", "frequency", "--param", "speed=80:100:10", "--track", "slab60",
            "--out", str(tmp_path / "s"), "--no-progress", "--workers", "1"]
    assert main([*argv, "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    rms = [r["inner_rms_dynamic_MPa"] for r in sorted(s["rows"], key=lambda r: r["speed_km_per_h"])]
    rising = bool((np.diff(rms) > 0).all())
    assert s["inner_rms_rises_with_speed"] is rising
    assert main([*argv, "--force"]) == 0
    note = next(line for line in capsys.readouterr().out.splitlines() if line.strip().startswith("note:"))
    assert ("rises with speed at every step" in note) is rising
    assert ("not monotonic" in note) is not rising
