"""The vehicle study's files: summary.json with the run record and the wheel point receptance (CSV)."""
from __future__ import annotations

from pathlib import Path

from metro_exudyn.model.record import run_record
from metro_exudyn.output.files import staged_dir, write_csv, write_json


def write_outputs(out: Path, force: bool, summary: dict, vehicle) -> list[str]:
    """summary.json and wheel_receptance.csv (|alpha| [m/N] and phase [rad] over frequency [Hz]), whole or not at all."""
    with staged_dir(out, force) as d:
        write_json(d / "summary.json", {**summary, "inputs": run_record(vehicle=vehicle)})
        w = summary["wheel_receptance"]
        write_csv(d / "wheel_receptance.csv", {"frequency_Hz": w["frequency_Hz"],
                                               "point_abs_m_per_N": w["point_abs_m_per_N"],
                                               "point_phase_rad": w["point_phase_rad"]})
    return ["summary.json", "wheel_receptance.csv"]
