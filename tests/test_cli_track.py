"""`metro-exudyn track`: JSON layout, files, bad input, and the wheel-receptance plug-in."""
import argparse
import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

from metro_exudyn.cli.commands import track as track_cmd
from metro_exudyn.cli.main import main
from metro_exudyn.model.config import models_dir
from metro_exudyn.parts.track import load_track, receptance

NAMES = ("slab60", "slab20", "booted")
RECEPTANCE_KEYS = {"frequency_Hz", "analytical_point_abs_m_per_N", "analytical_point_phase_rad",
                   "modal_point_abs_m_per_N", "analytical_transfer_abs_m_per_N"}


@pytest.fixture(scope="module")
def summary():
    r = subprocess.run([sys.executable, "-m", "metro_exudyn.cli", "track", "--wheel", "mass", "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_json_layout(summary):
    """Exactly the keys of issue 3; grid 1-300 Hz in steps <= 1 Hz; phase of displacement/force."""
    assert set(summary) == {"tracks"} and set(summary["tracks"]) == set(NAMES)
    for name, s in summary["tracks"].items():
        assert set(s) == {"static_stiffness_N_per_m", "p2_frequency_Hz", "unsprung_mass_kg", "receptance"}
        r = s["receptance"]
        assert set(r) == RECEPTANCE_KEYS and set(r["analytical_transfer_abs_m_per_N"]) == {"2.2", "12.6"}
        f = np.array(r["frequency_Hz"])
        assert f[0] == 1.0 and f[-1] == 300.0 and np.all(np.diff(f) > 0) and np.all(np.diff(f) <= 1.0)
        arrays = [r[k] for k in RECEPTANCE_KEYS - {"frequency_Hz", "analytical_transfer_abs_m_per_N"}]
        arrays += list(r["analytical_transfer_abs_m_per_N"].values())
        assert all(len(a) == len(f) for a in arrays)
        t = load_track(name)
        np.testing.assert_allclose(r["analytical_point_abs_m_per_N"], np.abs(receptance(t, f)), rtol=1e-12)
        np.testing.assert_allclose(r["analytical_point_phase_rad"], np.angle(receptance(t, f)), rtol=1e-12)
        assert np.all(np.array(r["analytical_point_phase_rad"]) < 0)   # e^{iwt}: displacement lags force
        m = np.array(r["modal_point_abs_m_per_N"])
        assert np.all(np.abs(20 * np.log10(m / np.abs(receptance(t, f, damping="viscous")))) < 1.0)
        assert s["unsprung_mass_kg"] == 900.0
        assert s["static_stiffness_N_per_m"] == pytest.approx(1 / receptance(t, 0.0, damping="none").real)
        # P2: crossing of |alpha| with 1/(m w^2), m = 900 kg (default), within 0.5 Hz
        root = brentq(lambda x: abs(complex(receptance(t, x))) - 1 / (900.0 * (2 * np.pi * x) ** 2), 5, 300)
        assert abs(s["p2_frequency_Hz"] - root) < 0.5


def test_text_summary(capsys):
    assert main(["track", "--track", "slab20", "--wheel", "mass", "--unsprung-mass", "1000"]) == 0
    out = capsys.readouterr().out
    assert "slab20" in out and "slab60" not in out and "MN/m" in out and "P2" in out and "modes" in out


def test_out_dir_writes_figure_and_csv(tmp_path, capsys):
    out = tmp_path / "track"
    assert main(["track", "--out", str(out), "--wheel", "mass", "--unsprung-mass", "850"]) == 0
    assert (out / "track_receptance.png").stat().st_size > 10_000
    with open(out / "track_receptance.csv") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[0] == "frequency_Hz" and "wheel_point_abs_m_per_N" in header
    assert all(h.endswith(("_Hz", "_m_per_N", "_rad")) for h in header)
    assert "booted_analytical_transfer_12.6m_abs_m_per_N" in header and len(rows) == 301
    saved = json.loads((out / "summary.json").read_text())
    assert saved["tracks"]["slab60"]["unsprung_mass_kg"] == 850.0
    assert saved["modal"]["booted"]["n_coordinates"] == 206
    capsys.readouterr()
    assert main(["track", "--out", str(out)]) == 2                    # exists, no --force
    assert "exists" in capsys.readouterr().err
    assert main(["track", "--out", str(out), "--force", "--track", "slab60"]) == 0


def _bad_file(tmp_path, old, new):
    text = (models_dir() / "track" / "slab60.toml").read_text()
    assert old in text
    f = tmp_path / "bad.toml"
    f.write_text(text.replace(old, new, 1))
    return str(f)


@pytest.mark.parametrize("args", [
    ["--track", "slab99"],
    ["--wheel", "mass", "--unsprung-mass", "0"],
    ["--track", "BAD:stiffness = { value = 60.0e6|stiffness = { value = -1"],
    ["--track", "BAD:loss_factor = { value = 0.25|loss_factor = { value = 1.5"],
    ["--track", "BAD:spacing = { value = 0.6|spacing = { value = 0"],
    ["--track", "BAD:mass_per_length = { value = 60.0|mass_per_length = { value = -60"],
])
def test_bad_input_exit_2_one_line(tmp_path, capsys, args):
    if args[1].startswith("BAD:"):
        old, new = args[1][4:].split("|")
        args = ["--track", _bad_file(tmp_path, old, new)]
    assert main(["track", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("metro-exudyn track: error:") and "\n" not in err and "allowed" in err


def test_wheel_receptance_plug_in():
    """A wheel receptance from the vehicle model replaces the unsprung mass (callable over f)."""
    args = argparse.Namespace(track="slab60", wheel="mass", unsprung_mass=900.0, out=None, force=False, json=True)
    stiff = lambda f: -1.0 / (1200.0 * (2 * np.pi * np.asarray(f)) ** 2) + 0j   # a heavier "vehicle" wheel
    s, _ = track_cmd.run(args, wheel_receptance=stiff)
    s900, _ = track_cmd.run(args)
    r = s["tracks"]["slab60"]
    assert r["unsprung_mass_kg"] is None
    assert r["p2_frequency_Hz"] < s900["tracks"]["slab60"]["p2_frequency_Hz"]


def test_default_wheel_is_the_vehicle_and_gives_the_papers_p2(capsys):
    """Issue 4: P2 from the vehicle's own wheel receptance, paper 61/38/42 Hz within 3 Hz."""
    import json as _json
    assert main(["track", "--json"]) == 0
    s = _json.loads(capsys.readouterr().out)["tracks"]
    for name, paper in (("slab60", 61.0), ("slab20", 38.0), ("booted", 42.0)):
        assert s[name]["unsprung_mass_kg"] is None
        assert abs(s[name]["p2_frequency_Hz"] - paper) <= 3.0, (name, s[name]["p2_frequency_Hz"])


def test_modal_column_follows_damping_option():
    """Issue 18 must-show 1 with the command's own JSON: `track --damping maxwell` puts the
    ride's Maxwell track in modal_point_abs_m_per_N; against the analytical (hysteretic)
    receptance over 10-300 Hz it misses by less than the viscous modal track on every track
    (measured 2.77 / 1.69 / 2.50 dB against 7.5 / 4.1 / 4.1 dB)."""
    out = {}
    for damping in ("viscous", "maxwell"):
        r = subprocess.run([sys.executable, "-m", "metro_exudyn.cli", "track", "--wheel", "mass", "--json",
                            "--damping", damping], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        out[damping] = json.loads(r.stdout)["tracks"]
    for name in NAMES:
        err = {}
        for damping, tracks in out.items():
            rec = tracks[name]["receptance"]
            f = np.array(rec["frequency_Hz"])
            band = (f >= 10) & (f <= 300)
            err[damping] = np.abs(20 * np.log10(np.array(rec["modal_point_abs_m_per_N"])[band]
                                                / np.array(rec["analytical_point_abs_m_per_N"])[band])).max()
        assert err["maxwell"] < err["viscous"], (name, err)
        assert err["maxwell"] < 2.9, (name, err)
