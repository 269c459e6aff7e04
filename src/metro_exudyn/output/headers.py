"""The first line of every output: which model files, which roughness, how much was analysed.

A newcomer must be able to tell from a printout or a figure title alone what it shows: the vehicle,
track and roughness by name *and* file (a user file by its path, an embedded model by its place
under ``models/``), whether the roughness is a seeded realisation of a spectrum or a measured
profile (which has no seed), the speed, and the analysed duration and distance.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from metro_exudyn.model.config import models_dir
from metro_exudyn.model.units import KMH

if TYPE_CHECKING:
    from metro_exudyn.analysis.ride_stress import RideStress


def model_file(source: str | None, name: str | None = None) -> str:
    """``name`` for an embedded model (``slab60 [models/track/slab60.toml]``), else the user's path."""
    if not source:
        return str(name)
    p = Path(source)
    try:
        rel = p.resolve().relative_to(models_dir().resolve())
    except (ValueError, OSError):
        return str(source)
    label = name or p.stem
    return f"{label} [models/{rel.as_posix()}]"


def named_model(name_or_path: str, kind: str) -> str:
    """A model given by name or path, with its file: ``metro_b [models/vehicle/metro_b.toml]``."""
    from metro_exudyn.model.config import ModelError, resolve_model_file
    p = Path(str(name_or_path))
    if p.suffix.lower() == ".csv":
        return str(p)
    try:
        return model_file(str(resolve_model_file(name_or_path, kind)), None if p.suffix else str(name_or_path))
    except ModelError:
        return str(name_or_path)


def roughness_label(model: dict) -> str:
    """'aar5 [models/roughness/aar5.toml], realisation seed 1' or 'measured profile FILE'."""
    src = model.get("roughness_source")
    name = model.get("roughness")
    if model.get("roughness_kind") == "measured profile":
        return f"measured profile {src or name}"
    seed = (model.get("settings") or {}).get("seed")
    return f"{model_file(src, name) if src else name}, realisation seed {seed}"


def ride_case(model: dict) -> str:
    """Vehicle, track and roughness files of a ride's resolved model (``summary["inputs"]["model"]``)."""
    veh, tr = model.get("vehicle") or {}, model.get("track") or {}
    if isinstance(veh, dict):
        vehicle = model_file(veh["source"], Path(veh["source"]).stem) if veh.get("source") else "(not recorded)"
    else:
        vehicle = str(veh)
    if isinstance(tr, dict):
        track = model_file(tr.get("source"), tr.get("name")) if tr.get("source") else str(tr.get("name"))
    else:
        track = str(tr)
    return f"vehicle {vehicle}, track {track}, roughness {roughness_label(model)}"


def analysed(analysed_s: float, speed_m_s: float, simulated_s: float | None = None,
             run_in_s: float | None = None) -> str:
    """'90 km/h, 60.0 s analysed (1.50 km) of 62.0 s simulated (2.0 s run-in discarded)'."""
    txt = f"{speed_m_s / KMH:.0f} km/h, {analysed_s:.1f} s analysed ({speed_m_s * analysed_s / 1e3:.2f} km)"
    if simulated_s is not None:
        txt += f" of {simulated_s:.1f} s simulated"
        if run_in_s is not None:
            txt += f" ({run_in_s:.1f} s run-in discarded)"
    return txt


def stress_case_title(rs: RideStress) -> str:
    """The case of a ride's stress record in one line, for fatigue figure titles and headers.

    Parameters
    ----------
    rs : metro_exudyn.analysis.ride_stress.RideStress
        Its ``case`` gives track, roughness and seed; speed and analysed length come from the record.

    Returns
    -------
    str
        e.g. ``'slab60, aar5, 90 km/h, seed 1, 60.0 s analysed (1.50 km)'``.
    """
    c = rs.case
    return (f"{c.get('track')}, {c.get('roughness')}, {rs.speed_m_per_s / KMH:.0f} km/h, seed {c.get('seed')}, "
            f"{rs.duration_s:.1f} s analysed ({rs.distance_km:.2f} km)")
