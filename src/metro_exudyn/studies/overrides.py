"""Single-value model overrides, ``--set PATH=VALUE``: the dotted paths of ``sweep --param``.

A path mirrors the model files (``vehicle.wheelset.mass``, ``track.fastener.stiffness``,
``spring.inner.active_coils``; the dataclass form ``vehicle.wheelset_mass`` is accepted too) and the
value is in SI units, as in the files.  The override is applied to the loaded models exactly as a
sweep case applies its parameters (:func:`metro_exudyn.studies.sweep.case_models`), so a ride with
``--set`` and the matching sweep case run the same model.
"""
from __future__ import annotations

from metro_exudyn.model.config import ModelError
from metro_exudyn.studies.sweep.case import case_models
from metro_exudyn.studies.sweep.grid import Case, SweepSettings, file_path, parse_param

NOT_OVERRIDES = {"speed": "--speed", "track": "--track", "seed": "--seed"}


def parse_overrides(texts) -> tuple[tuple[str, object], ...]:
    """``["vehicle.wheelset.mass=900", ...]`` -> ((key, value), ...); ModelError (one line) for a bad one.

    Parameters
    ----------
    texts : iterable of str
        ``PATH=VALUE`` items (one value each).

    Returns
    -------
    tuple
        (key, value) pairs, keys as :data:`metro_exudyn.studies.sweep.grid.MODEL_KEYS`.
    """
    out = {}
    for text in texts or ():
        name = text.partition("=")[0].strip()
        if name in NOT_OVERRIDES:
            raise ModelError(f"--set {text}: use {NOT_OVERRIDES[name]} for {name} (allowed in --set: model paths)")
        try:
            axis = parse_param(text)
        except ModelError as e:
            raise ModelError(str(e).replace("--param", "--set", 1)) from None
        if len(axis.values) != 1:
            raise ModelError(f"--set {text}: one value only (allowed: PATH=VALUE; lists and ranges are for "
                             "'metro-exudyn sweep --param')")
        if axis.name in out:
            raise ModelError(f"--set {text}: {file_path(axis.name)} given more than once")
        out[axis.name] = axis.values[0]
    return tuple(out.items())


def stated_range(vehicle: str, track: str, key: str):
    """The ``range = [low, high]`` the model file states for a key (None if it states none)."""
    import tomllib

    from metro_exudyn.model.config import resolve_model_file
    path = file_path(key).split(".")
    try:
        if path[0] == "vehicle":
            f = resolve_model_file(vehicle, "vehicle")
        elif path[0] == "track":
            f = resolve_model_file(track, "track")
        else:
            v = tomllib.loads(resolve_model_file(vehicle, "vehicle").read_text(encoding="utf-8"))
            f = resolve_model_file(v["spring_set"], "springs")
        node = tomllib.loads(f.read_text(encoding="utf-8"))
        for part in path[1:]:
            node = node[part]
        lo, hi = node["range"]
        return float(lo), float(hi), str(f)
    except (KeyError, TypeError, ValueError, OSError, ModelError):
        return None


def models_with_overrides(vehicle: str, track: str, overrides) -> tuple:
    """(Vehicle, Track) loaded by name or file with the overrides applied (as a sweep case); an
    override outside the range its model file states gives a ModelWarning, as the file value would."""
    from metro_exudyn.model.config import warn
    for key, value in overrides:
        r = stated_range(vehicle, track, key) if isinstance(value, (int, float)) else None
        if r is not None and not r[0] <= value <= r[1]:
            warn(f"--set {file_path(key)}={value:g}: outside the range {r[0]:g}-{r[1]:g} stated in {r[2]}: "
                 "the results may not be physical")
    case = Case(tuple(overrides), SweepSettings(vehicle=vehicle, track=track))
    return case_models(case)


def overrides_text(overrides) -> str:
    """'vehicle.wheelset.mass=900' for headers (paths as in the model files)."""
    return ", ".join(f"{file_path(k)}={v:g}" if isinstance(v, (int, float)) else f"{file_path(k)}={v}"
                     for k, v in overrides)
