"""The sweep's figures: the coincidence map and the variant designs."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from metro_exudyn.model.config import ModelError, warn
from metro_exudyn.studies.sweep.grid import column_name

CORRUGATION_MODEL = "corrugation"   # models/roughness/corrugation.toml: its dominant wavelengths are drawn
DOMINANT_WITHIN_DB = 1.0           # bands within this of the strongest corrugation band (0.40 and 0.50 m)


def figure_layout(grid) -> tuple[str, str | None, list[str]]:
    """(x-axis parameter, category column, axes that split the figures).

    x: speed when it has more than one value, else the first numeric model axis (its own axis, not
    a one-column speed axis).  Category: the track when it is an axis, else the first text axis
    (e.g. spring.variant) or the first remaining axis.  Seeds are averaged."""
    names = [a.name for a in grid.axes if a.name != "seed"]
    values = {a.name: a.values for a in grid.axes}
    numeric = [n for n in names if n not in ("track", "spring.variant")]
    multi = [n for n in numeric if len(values[n]) > 1]
    x = "speed" if "speed" in multi else (multi[0] if multi else ("speed" if "speed" in names else
                                                                    (numeric[0] if numeric else "speed")))
    rest = [n for n in names if n != x]
    cat = "track" if "track" in rest else next((n for n in rest if n == "spring.variant"), rest[0] if rest else None)
    split = [n for n in rest if n != cat]
    return x, (None if cat is None else column_name(cat)), split


def x_axis(name: str):
    """The x axis of a swept parameter: column, label with unit, log scale when it spans > 10x."""
    from metro_exudyn.output.figures.sweep import Axis
    from metro_exudyn.studies.sweep.grid import MODEL_KEYS, file_path
    if name == "speed":
        return Axis("speed_km_per_h", "speed [km/h]", True)
    return Axis(column_name(name), f"{file_path(name)} [{MODEL_KEYS.get(name, '1')}]", False)


def excitations(rows: list[dict], roughness: str) -> list:
    """Sleeper passing of the tracks in the rows and the dominant corrugation wavelengths (of the
    sweep's roughness if it has bands, else of the embedded corrugation model)."""
    from metro_exudyn.output.figures.sweep import Excitation
    from metro_exudyn.parts.roughness import RoughnessSpec, load_roughness, open_roughness
    from metro_exudyn.parts.track import load_track
    out, seen = [], set()
    for name in dict.fromkeys(r.get("track") for r in rows):
        try:
            d = load_track(name).sleeper_spacing
        except ModelError as e:    # a track file gone or changed since the run: no line rather than no figure
            warn(f"coincidence map: no sleeper-passing line for track {name} ({e})")
            continue
        if d not in seen:
            seen.add(d)
            out.append(Excitation(f"sleeper passing ({d:g} m)", d, "-."))
    spec = open_roughness(roughness)
    if not (isinstance(spec, RoughnessSpec) and spec.bands is not None):
        spec = load_roughness(CORRUGATION_MODEL)
    lam, lev = np.asarray(spec.bands.wavelength_m), np.asarray(spec.bands.level_dB)
    for k, w in enumerate(lam[lev >= lev.max() - DOMINANT_WITHIN_DB]):
        out.append(Excitation(f"corrugation band ({spec.name})", float(w), ("--", ":", (0, (3, 1)))[k % 3]))
    return out


def rises_with_speed(grid, rows: list[dict]) -> bool | None:
    """Whether the inner-spring rms rises at every speed step of every curve (rows alike in every
    other axis, seeds apart); None unless speed is an axis with at least two values."""
    axes = {a.name: a.values for a in grid.axes}
    if len(axes.get("speed", ())) < 2:
        return None
    others = [column_name(n) for n in axes if n != "speed"]
    curves: dict[tuple, list[tuple[float, float]]] = {}
    for r in rows:
        curves.setdefault(tuple(str(r.get(c)) for c in others), []).append(
            (r["speed_km_per_h"], r["inner_rms_dynamic_MPa"]))
    return all(bool((np.diff([rms for _, rms in sorted(c)]) > 0).all()) for c in curves.values())


def speed_note(settings, x, rising: bool | None = None) -> str | None:
    """What wheelbase filtering does to the stress over speed (the user sees it next to the map);
    ``rising``: whether this grid's stress rises at every speed step (the note must not claim a dip
    the table does not show)."""
    if not x.is_speed:
        return None
    from metro_exudyn.studies.sweep.case import base_vehicle
    wheelbase = 2.0 * base_vehicle(settings.vehicle).semi_wheelbase
    why = (f"the two wheels of a bogie ({wheelbase:g} m apart) see the same roughness wheelbase / v apart, so at a "
           "frequency f their inputs add or cancel as f x wheelbase / v passes whole and half numbers "
           "(wheelbase filtering)")
    if rising:
        return f"The inner-spring stress rises at every speed step of this grid, unevenly: {why}."
    return f"Not monotonic in speed: {why}."


def write_figures(out: Path, result) -> dict:
    import os

    from metro_exudyn.output.figures.sweep import coincidence_map
    x_name, category, split = figure_layout(result.grid)
    x = x_axis(x_name)
    groups: dict[str, list[dict]] = {}
    for r in result.rows:
        groups.setdefault(", ".join(f"{n}={r.get(column_name(n))}" for n in split), []).append(r)
    s = result.grid.settings
    n_seeds = len({r.get("seed") for r in result.rows})
    for old in out.glob("coincidence_map*.png"):   # maps of an earlier (interrupted) run
        old.unlink()
    files = {}
    fixed = [f"{s.speed_km_per_h:g} km/h" if x_name != "speed" and s.speed_km_per_h else "",
             f"track {s.track}" if s.track else ""]
    for k, (label, rows) in enumerate(groups.items()):
        name = "coincidence_map.png" if len(groups) == 1 else f"coincidence_map_{k + 1}.png"
        title = (f"Coincidence diagram — {s.domain} domain, {s.roughness}"
                 + "".join(f", {t}" for t in fixed if t) + (f", {label}" if label else "")
                 + (f", mean over {n_seeds} seeds" if n_seeds > 1 else ""))
        tmp = out / f".{name}.{os.getpid()}.tmp.png"   # whole or not at all
        coincidence_map(tmp, rows, title, x, category, excitations(rows, s.roughness),
                        note=speed_note(s, x, rises_with_speed(result.grid, rows)))
        os.replace(tmp, out / name)
        files[name.removesuffix(".png")] = name
    return files


def variant_designs(grid) -> dict | None:
    """Design numbers and feasibility of the grid's spring variants against the baseline set."""
    axes = {a.name: a.values for a in grid.axes}
    if "spring.variant" not in axes:
        return None
    from metro_exudyn.model.record import to_jsonable
    from metro_exudyn.parts.variants import apply_variant, check_variant
    from metro_exudyn.studies.sweep.case import base_vehicle
    base = base_vehicle(grid.settings.vehicle).spring_set
    out = {}
    for name in axes["spring.variant"]:
        rep = check_variant(apply_variant(name, base), base, name)
        out[name] = {**to_jsonable(rep), "feasible": rep.feasible}
    return out


def sweep_summary(result, out_dir: Path | str | None, files: dict | None) -> dict:
    """The sweep's ``--json`` document: counts, the grid, every row, the spring variants' designs and
    where the files are (``out_dir`` None: run in a temporary store, nothing kept)."""
    from metro_exudyn.studies.sweep.case import base_vehicle
    return {"variants": variant_designs(result.grid), "n_cases": len(result.grid.cases()),
            "n_computed": len(result.computed),
            "n_resumed": len(result.resumed), "n_failed": len(result.failed), "failed": result.failed,
            "wall_time_s": result.wall_time_s, "executor": result.executor, "workers": result.workers,
            "grid": result.grid.spec(), "rows": result.rows,
            "wheelbase_m": 2.0 * base_vehicle(result.grid.settings.vehicle).semi_wheelbase,
            "inner_rms_rises_with_speed": rises_with_speed(result.grid, result.rows),
            "out_dir": None if out_dir is None else str(out_dir), "files": files}
