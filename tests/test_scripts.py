"""The three user scripts (scripts/ride_simulation.py, compare_domains.py, fatigue_estimate.py) run
with --quick on the public API only, write their files and print what those files hold."""
import ast
import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ("ride_simulation.py", "compare_domains.py", "fatigue_estimate.py")


def _run(script: str, out: Path, *extra) -> str:
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / script), "--quick", "--out", str(out), *extra],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout


@pytest.mark.parametrize("script", SCRIPTS)
def test_scripts_import_only_the_public_api(script):
    tree = ast.parse((ROOT / "scripts" / script).read_text(encoding="utf-8"))
    imported = {n.name for node in ast.walk(tree) if isinstance(node, ast.Import) for n in node.names}
    imported |= {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    ours = {m for m in imported if m.split(".")[0] == "metro_exudyn"}
    assert ours == {"metro_exudyn"}, ours


@pytest.mark.parametrize("script", SCRIPTS)
def test_scripts_refuse_an_existing_out_dir(script, tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / script), "--quick", "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "exists" in p.stderr and p.stderr.count("\n") == 1, p.stderr


@pytest.mark.slow
def test_ride_simulation_quick(tmp_path):
    out = tmp_path / "ride"
    text = _run("ride_simulation.py", out)
    s = json.loads((out / "summary.json").read_text())
    for name in ("histories.npz", "spectra.csv", "fig7_stress_psd.png", "fig8_stress_along_spring.png",
                 "fig9_contact_force_psd.png", "fig11_roughness.png"):
        assert (out / name).is_file(), name
    assert s["inputs"]["model"]["settings"]["duration"] == 8.0
    for rec in (r for r in s["stress_locations"] if r["axle_box"] == 1):
        row = re.search(rf"^  {rec['spring']}\s+{rec['end']}\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)$", text, re.M)
        static, rms, mx, peak = map(float, row.groups())
        assert static == pytest.approx(rec["static_MPa"], abs=0.051)
        assert rms == pytest.approx(rec["rms_dynamic_MPa"], abs=0.0051)
        assert mx == pytest.approx(rec["max_abs_dynamic_MPa"], abs=0.0051)
        assert peak == pytest.approx(rec["peak_frequency_Hz"], abs=0.051)


@pytest.mark.slow
def test_compare_domains_quick(tmp_path):
    out = tmp_path / "cmp"
    text = _run("compare_domains.py", out)
    s = json.loads((out / "summary.json").read_text())
    assert {"bands_slab60.csv", "bands_slab60.png", "psd_overlay_slab60.png"} <= {p.name for p in out.iterdir()}
    rows = re.findall(r"^\s+(\d+\.\d)\s+(-?\d+\.\d\d)\s+(-?\d+\.\d\d)\s+([+-]\d+\.\d\d)\s", text, re.M)
    assert len(rows) == 2 * 17                       # two quantities x the 5-200 Hz bands
    for _, t, f, d in rows:
        assert float(d) == pytest.approx(float(t) - float(f), abs=0.011)
    with open(out / "bands_slab60.csv") as fh:
        table = list(csv.DictReader(fh))
    assert float(table[0]["inner_stress_bottom_axle1_difference_dB"]) == pytest.approx(float(rows[0][3]), abs=0.006)
    shown = [float(x) for x in re.findall(r"max \|diff\| 16-160 Hz: (\S+) dB", text)]
    q = {x["name"]: x for x in s["quantities"]}
    assert shown == pytest.approx([q["inner_stress_bottom_axle1"]["max_abs_difference_dB_16_160Hz"],
                                   q["contact_force_wheel1"]["max_abs_difference_dB_16_160Hz"]], abs=0.006)
    # like for like, one short seed: the rms agree as in tests/test_compare.py's short run
    for name in ("inner_stress_bottom_axle1", "contact_force_wheel1"):
        assert 0.9 <= q[name]["rms_ratio_time_to_frequency"] <= 1.1


@pytest.mark.slow
def test_fatigue_estimate_quick(tmp_path):
    out = tmp_path / "fat"
    text = _run("fatigue_estimate.py", out)
    s = json.loads((out / "fatigue_summary.json").read_text())
    assert {"fatigue_locations.csv", "damage_along_spring.png", "rainflow_matrix.png"} <= {p.name for p in out.iterdir()}
    for rec in s["location_details"]:
        row = re.search(rf"^\s+{rec['axle_box']} {rec['spring']}\s+{rec['end']}\s+(.*)$", text, re.M)
        values = row.group(1).split()
        assert float(values[0]) == pytest.approx(rec["damage_per_km_rainflow"], rel=0.006)
        assert float(values[4]) == pytest.approx(rec["dirlik_to_rainflow"], abs=0.0051)
    assert len(s["record_scatter"]) == 4 and all(r["n_records"] == 20 for r in s["record_scatter"])
    # the paper's §2.1 field fractures: inner spring, first active coil (1.0-1.6 coils from an end)
    c = s["critical"]
    assert c["spring"] == "inner" and 1.0 <= c["coils_from_end"] <= 2.0, c
