"""Plausible ranges of the reconstructed and literature model values (models/uncertainty/*.toml).

One entry per sampled value, keyed by the sweep's dotted model path (``vehicle.wheelset_mass``,
``spring.inner.coil_diameter``, ``track.rail.shear_stiffness``, ...)::

    ["vehicle.wheelset_mass"]
    low = 700.0
    high = 950.0
    unit = "kg"
    reason = "reconstructed: half of a 1.4-1.9 t metro wheelset ..."

The loader checks every entry against the known paths and their SI units, ``low < high``, a
provenance-style reason, and that the loaded model's own value lies inside ``[low, high]`` (for
``track.*`` paths: every given track's value).  Any problem is one :class:`ModelError` line naming
file, key and the allowed range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, is_dataclass
from pathlib import Path
from typing import Mapping

from metro_exudyn.model import schema
from metro_exudyn.model.config import PROVENANCE_KINDS, ModelError, read_toml, resolve_model_file

#: the keys of one entry, as declared in the schema (uncertainty.*.low, ...)
_ENTRY = {k.path.rpartition(".")[2]: k for k in schema.keys_of("uncertainty", "*")}
_ENTRY_KEYS = tuple(_ENTRY)


@dataclass(frozen=True)
class ParameterRange:
    """One sampled value: dotted model path, uniform range [low, high] in SI units, and why."""

    path: str
    low: float
    high: float
    unit: str
    reason: str

    def contains(self, value: float) -> bool:
        return self.low <= value <= self.high


@dataclass(frozen=True)
class RangeSet:
    """The ranges of one file, in file order."""

    ranges: tuple[ParameterRange, ...]
    source: str

    @property
    def paths(self) -> list[str]:
        return [r.path for r in self.ranges]

    def get(self, path: str) -> ParameterRange:
        return next(r for r in self.ranges if r.path == path)


def model_value(models: Mapping[str, object], path: str) -> float:
    """The value at a dotted path (``vehicle.frame_mass``, ``spring.inner.coil_diameter``,
    ``track.rail.shear_stiffness``) in {"vehicle": Vehicle, "track": Track}; ``spring.*`` is read
    from the vehicle's spring set.  KeyError when the path does not exist."""
    head, *rest = path.split(".")
    if head == "spring":
        obj = models["vehicle"].spring_set
    elif head in models:
        obj = models[head]
    else:
        raise KeyError(path)
    for part in rest:
        if not is_dataclass(obj) or part not in {f.name for f in fields(obj)}:
            raise KeyError(path)
        obj = getattr(obj, part)
    if isinstance(obj, bool) or not isinstance(obj, (int, float)):
        raise KeyError(path)
    return float(obj)


def load_ranges(path: str | Path = "ranges", units: Mapping[str, str] | None = None, vehicle=None,
                tracks: Mapping[str, object] | None = None, targets: Mapping[str, float] | None = None) -> RangeSet:
    """Read and validate a range file (name under models/uncertainty/ or a .toml path).

    Parameters
    ----------
    path
        File name or path.
    units
        Allowed dotted paths -> SI unit (the sweep's ``MODEL_KEYS``); an entry outside it, or with
        another unit, is rejected.  None: any path the models have.
    vehicle, tracks
        The loaded default models; each entry's path must exist in them and their value must lie
        inside the range (``track.*``: in every track that has the path).
    targets
        Values of the default model at paths that are design targets rather than model values
        (e.g. a damping ratio the study samples instead of a damper coefficient); checked the same way.

    Returns
    -------
    RangeSet
    """
    file = resolve_model_file(path, "uncertainty")
    t = read_toml(file, "uncertainty")
    out = []
    for key in list(t.data):
        raw = t.data[key]
        where = f"{file}: [\"{key}\"]"
        if not isinstance(raw, dict):
            raise ModelError(f"{where}: expected a table {{low, high, unit, reason}}, got {type(raw).__name__} "
                             f"(allowed: a table with {', '.join(_ENTRY_KEYS)})")
        extra = sorted(set(raw) - set(_ENTRY_KEYS))
        if extra:
            raise ModelError(f"{where}.{extra[0]}: unknown key (allowed: {', '.join(_ENTRY_KEYS)})")
        for k in _ENTRY_KEYS:
            if k not in raw:
                raise ModelError(f"{where}.{k}: missing key (allowed: {_ENTRY[k].allowed_text()})")
        if units is not None and key not in units:
            raise ModelError(f"{where}: unknown model path (allowed: the sweep's dotted paths, e.g. "
                             f"vehicle.wheelset_mass, spring.inner.coil_diameter, track.rail.shear_stiffness)")
        lo, hi = raw["low"], raw["high"]
        for name, v in (("low", lo), ("high", hi)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ModelError(f"{where}.{name}: must be a finite number (allowed: {_ENTRY[name].allowed_text()}, "
                                 f"low < high), got {v!r}")
        if not lo < hi:
            raise ModelError(f"{where}: low {lo:g} >= high {hi:g} (allowed: low < high)")
        unit = raw["unit"]
        if not isinstance(unit, str):
            raise ModelError(f"{where}.unit: expected a string, got {type(unit).__name__} "
                             f"(allowed: the SI unit of the model path)")
        if units is not None and unit != units[key]:
            raise ModelError(f"{where}.unit: must be \"{units[key]}\" (allowed: the SI unit of the model path), got {unit!r}")
        reason = raw["reason"]
        if not isinstance(reason, str) or reason.split(":")[0].strip() not in PROVENANCE_KINDS:
            raise ModelError(f"{where}.reason: must start with one of {', '.join(PROVENANCE_KINDS)} "
                             f"and say why (allowed: {_ENTRY['reason'].allowed_text()} with its source)")
        r = ParameterRange(key, float(lo), float(hi), unit, reason)
        if targets is not None and key in targets:
            if not r.contains(targets[key]):
                raise ModelError(f"{where}: the model's own value {targets[key]:g} {r.unit} lies outside the "
                                 f"range (allowed: {r.low:g} <= value <= {r.high:g})")
        else:
            _check_model_value(r, where, vehicle, tracks)
        out.append(r)
    if not out:
        raise ModelError(f"{file}: no ranges (expected [\"dotted.path\"] tables)")
    return RangeSet(tuple(out), str(file))


def _check_model_value(r: ParameterRange, where: str, vehicle, tracks) -> None:
    if vehicle is None:
        return
    if r.path.startswith("track."):
        candidates = [(name, {"track": t}) for name, t in (tracks or {}).items()]
    else:
        candidates = [("", {"vehicle": vehicle})]
    found = False
    for name, models in candidates:
        try:
            v = model_value(models, r.path)
        except KeyError:
            continue
        found = True
        if not r.contains(v):
            what = f"the {name} track's" if name else "the model's"
            raise ModelError(f"{where}: {what} own value {v:g} {r.unit} lies outside the range "
                             f"(allowed: {r.low:g} <= value <= {r.high:g})")
    if not found and candidates:
        raise ModelError(f"{where}: the model has no value at this path")
