"""Sweep grids: parameter keys (dotted paths into the model dataclasses), ``--param`` parsing, settings and cases."""
from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, fields, replace
from typing import Iterable

import numpy as np

from metro_exudyn.model.config import ModelError
from metro_exudyn.model.units import KMH
from metro_exudyn.parts.materials import sn_curve_identity
from metro_exudyn.solvers.ride import RideSettings

DOMAINS = ("time", "frequency")
DAMPING = ("hysteretic", "viscous")
SPRING_MODELS = ("chain", "helix")   # chain: calibrated against the drawing's helix; helix: the reduced helix
FREQUENCY_GRID_HZ = np.arange(1.0, 250.0 + 1e-9, 0.1)   # 0.1 Hz: rms converged to 0.4 % (0.05 Hz check)
SEED_DEFAULT = 1

# --- parameter keys --------------------------------------------------------------------------

_SPRING_FIELDS = {"wire_diameter": "m", "coil_diameter": "m", "active_coils": "1", "total_coils": "1",
                  "shear_modulus": "Pa", "density": "kg/m^3", "loss_factor": "1",
                  "free_length": "m", "youngs_modulus": "Pa"}
_PAD_FIELDS = {"outer_diameter": "m", "inner_diameter": "m", "height": "m", "youngs_modulus": "Pa",
               "loss_factor": "1"}
_VEHICLE_FIELDS = {"bogie_semi_spacing": "m", "semi_wheelbase": "m", "wheel_radius": "m",
                   "car_body_mass": "kg", "car_body_pitch_inertia": "kg*m^2", "frame_mass": "kg",
                   "frame_pitch_inertia": "kg*m^2", "wheelset_mass": "kg", "arm_mass": "kg",
                   "arm_inertia": "kg*m^2", "bush_offset": "m", "spring_offset": "m", "damper_offset": "m",
                   "bush_vertical_stiffness": "N/m", "bush_rotational_stiffness": "N*m/rad",
                   "bush_loss_factor": "1", "primary_damping": "N*s/m", "secondary_stiffness": "N/m",
                   "secondary_damping": "N*s/m", "hertz_constant": "N/m^1.5"}
_TRACK_FIELDS = {"rail.mass_per_length": "kg/m", "rail.bending_stiffness": "N*m^2",
                 "rail.shear_stiffness": "N", "rail.rotary_inertia": "kg*m", "rail.loss_factor": "1",
                 "fastener.stiffness": "N/m", "fastener.loss_factor": "1", "boot.stiffness": "N/m",
                 "boot.loss_factor": "1", "sleeper_spacing": "m", "sleeper_mass": "kg"}

#: every numeric model key -> SI unit
MODEL_KEYS: dict[str, str] = {
    **{f"spring.{s}.{k}": u for s in ("inner", "outer") for k, u in _SPRING_FIELDS.items()},
    **{f"spring.pad.{k}": u for k, u in _PAD_FIELDS.items()},
    "spring.seat_mass": "kg", "spring.preload": "N", "spring.viscous_reference_frequency": "Hz",
    **{f"vehicle.{k}": u for k, u in _VEHICLE_FIELDS.items()},
    **{f"track.{k}": u for k, u in _TRACK_FIELDS.items()},
}
#: dotted paths as written in the model files (models/vehicle/*.toml [table] key, models/springs [set],
#: models/track [sleeper]) -> the key above; the others already read the same in file and model
TOML_PATHS: dict[str, str] = {
    **{f"vehicle.geometry.{k}": f"vehicle.{k}" for k in ("bogie_semi_spacing", "semi_wheelbase", "wheel_radius")},
    "vehicle.car_body.mass": "vehicle.car_body_mass", "vehicle.car_body.pitch_inertia": "vehicle.car_body_pitch_inertia",
    "vehicle.bogie_frame.mass": "vehicle.frame_mass", "vehicle.bogie_frame.pitch_inertia": "vehicle.frame_pitch_inertia",
    "vehicle.wheelset.mass": "vehicle.wheelset_mass",
    "vehicle.radial_arm.mass": "vehicle.arm_mass", "vehicle.radial_arm.inertia": "vehicle.arm_inertia",
    **{f"vehicle.radial_arm.{k}": f"vehicle.{k}" for k in ("bush_offset", "spring_offset", "damper_offset")},
    **{f"vehicle.bush.{k}": f"vehicle.bush_{k}" for k in ("vertical_stiffness", "rotational_stiffness", "loss_factor")},
    "vehicle.primary_damper.damping": "vehicle.primary_damping",
    "vehicle.secondary.stiffness": "vehicle.secondary_stiffness", "vehicle.secondary.damping": "vehicle.secondary_damping",
    "vehicle.contact.hertz_constant": "vehicle.hertz_constant",
    "track.sleeper.spacing": "track.sleeper_spacing", "track.sleeper.mass": "track.sleeper_mass",
    **{f"spring.set.{k}": f"spring.{k}" for k in ("seat_mass", "preload", "viscous_reference_frequency")},
}
_FILE_PATH = {v: k for k, v in TOML_PATHS.items()}
SPECIAL_KEYS = ("speed", "track", "seed", "spring.variant")
_INTEGER_KEYS = {"seed"}
_TEXT_KEYS = {"track", "spring.variant"}

_UNIT_SUFFIX = {"1": "", "m": "_m", "Pa": "_Pa", "N/m": "_N_per_m", "kg": "_kg", "kg/m^3": "_kg_per_m3",
                "N": "_N", "Hz": "_Hz", "N*s/m": "_N_s_per_m", "N*m/rad": "_N_m_per_rad",
                "kg*m^2": "_kg_m2", "kg/m": "_kg_per_m", "N*m^2": "_N_m2", "kg*m": "_kg_m",
                "N/m^1.5": "_N_per_m1p5"}


def file_path(key: str) -> str:
    """The dotted path of a model key as the model files spell it (``vehicle.wheelset.mass``)."""
    return _FILE_PATH.get(key, key)


def canonical_key(name: str) -> str:
    """A dotted path as in the model files, or the dataclass form, -> the key of MODEL_KEYS."""
    return TOML_PATHS.get(name, name)


def allowed_keys_text() -> str:
    """The allowed --param names, compactly (for one-line errors), spelt as in the model files."""
    groups: dict[str, list[str]] = {}
    for k in map(file_path, MODEL_KEYS):
        head, _, tail = k.rpartition(".")
        groups.setdefault(head, []).append(tail)
    parts = [f"{h}.{{{','.join(v)}}}" for h, v in groups.items()]
    return "speed (km/h), track, seed, spring.variant, " + ", ".join(parts) + " (SI units)"


def column_name(key: str) -> str:
    """Results-table column of a parameter, with its unit."""
    if key == "speed":
        return "speed_km_per_h"
    if key in _TEXT_KEYS or key == "seed":
        return key.replace(".", "_")
    return key.replace(".", "_") + _UNIT_SUFFIX[MODEL_KEYS[key]]


# --- grid parsing ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Axis:
    name: str
    values: tuple


def _number(text: str, opt: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ModelError(f"--param {opt}: '{text}' is not a number (expected NAME=a:b:step or "
                         f"NAME=v1,v2,...)") from None
    if not math.isfinite(v):
        raise ModelError(f"--param {opt}: '{text}' is not a finite number")
    return v


def _check_value(name: str, v, opt: str):
    """Per-key range of a numeric value; returns the value in its stored type."""
    if name in _INTEGER_KEYS:
        if abs(v - round(v)) > 1e-9:
            raise ModelError(f"--param {opt}: {name} must be an integer, got {v:g}")
        v = int(round(v))
        lo = 0 if name == "seed" else 1
        if v < lo:
            raise ModelError(f"--param {opt}: {name} = {v} not allowed (allowed: >= {lo})")
        return v
    if name == "speed":
        if not 0 < v <= 400:
            raise ModelError(f"--param {opt}: speed {v:g} km/h not allowed (allowed: 0 < speed <= 400 km/h)")
        return v
    if name.endswith("loss_factor"):
        if not 0 <= v < 1:
            raise ModelError(f"--param {opt}: {name} = {v:g} not allowed (allowed: 0 <= value < 1)")
        return v
    if not v > 0:
        raise ModelError(f"--param {opt}: {name} = {v:g} not allowed (allowed: > 0 [{MODEL_KEYS[name]}])")
    return v


def parse_param(text: str) -> Axis:
    """``name=a:b:step`` (inclusive) or ``name=v1,v2,...`` -> Axis; ModelError (one line) otherwise."""
    name, sep, rhs = text.partition("=")
    name, rhs = name.strip(), rhs.strip()
    if not sep or not name:
        raise ModelError(f"--param {text}: expected NAME=a:b:step or NAME=v1,v2,... "
                         f"(allowed names: {allowed_keys_text()})")
    name = canonical_key(name)
    if name not in SPECIAL_KEYS and name not in MODEL_KEYS:
        import difflib
        known = [*SPECIAL_KEYS, *map(file_path, MODEL_KEYS)]
        match = difflib.get_close_matches(name, known, n=1, cutoff=0.75)
        hint = f"; did you mean '{match[0]}'?" if match else ""
        raise ModelError(f"--param {text}: unknown name '{name}' (allowed: {allowed_keys_text()}){hint}")
    if not rhs:
        raise ModelError(f"--param {text}: no values (expected NAME=a:b:step or NAME=v1,v2,...)")
    if ":" in rhs:
        if name in _TEXT_KEYS:
            raise ModelError(f"--param {text}: {name} takes a list v1,v2,..., not a range")
        parts = rhs.split(":")
        if len(parts) != 3:
            raise ModelError(f"--param {text}: a range is a:b:step (inclusive), got '{rhs}'")
        a, b, step = (_number(p.strip(), text) for p in parts)
        if not step > 0:
            raise ModelError(f"--param {text}: step {step:g} not allowed (allowed: step > 0)")
        if b < a:
            raise ModelError(f"--param {text}: empty range {a:g}:{b:g} (allowed: start <= stop)")
        n = int(math.floor((b - a) / step * (1 + 1e-12) + 1e-9)) + 1
        raw = [float(f"{a + i * step:.12g}") for i in range(n)]
    else:
        items = [p.strip() for p in rhs.split(",")]
        if any(not p for p in items):
            raise ModelError(f"--param {text}: empty item in the list '{rhs}'")
        raw = items if name in _TEXT_KEYS else [_number(p, text) for p in items]
    if name in _TEXT_KEYS:
        values = tuple(raw)
        if name == "spring.variant":
            from metro_exudyn.parts.variants import variant_names
            bad = [v for v in values if v not in variant_names()]
            if bad:
                raise ModelError(f"--param {text}: unknown spring variant '{bad[0]}' "
                                 f"(allowed: {', '.join(variant_names())})")
    else:
        values = tuple(_check_value(name, v, text) for v in raw)
    if len(set(values)) != len(values):
        raise ModelError(f"--param {text}: repeated value")
    return Axis(name, values)


# --- grid and cases ----------------------------------------------------------------------------

@dataclass(frozen=True)
class SweepSettings:
    """Everything a case needs besides its parameters (the same for every case of a grid)."""

    domain: str = "time"
    roughness: str = "aar5"
    vehicle: str = "metro_b"
    track: str | None = "slab60"           # when track is not an axis (None when it is)
    speed_km_per_h: float | None = 90.0    # when speed is not an axis [km/h] (None when it is)
    duration: float = RideSettings.duration     # time domain: simulated time incl. run-in [s]
    run_in: float = RideSettings.run_in         # [s]
    dt: float = RideSettings.dt                 # [s]
    contact: str = RideSettings.contact
    damping: str = "hysteretic"     # frequency domain: the paper's hysteretic or Exudyn's viscous
    spring_model: str = "chain"     # "helix": the reduced helical-wire springs (either domain)
    spring_set: str | None = None   # a spring-set name or file replacing the vehicle file's (--spring)
    excitation: str | None = None   # wheel out-of-roundness / welds (models/excitations/ name or file; a duty's)
    assembly: str = RideSettings.assembly   # time domain: the ride's assembly (matrix, or every item its own)

    def validate(self) -> None:
        if self.domain not in DOMAINS:
            raise ModelError(f"--domain {self.domain} not allowed (allowed: {', '.join(DOMAINS)})")
        if self.spring_model not in SPRING_MODELS:
            raise ModelError(f"--spring-model {self.spring_model} not allowed (allowed: {', '.join(SPRING_MODELS)})")
        if self.damping not in DAMPING:
            raise ModelError(f"--damping {self.damping} not allowed (allowed: {', '.join(DAMPING)})")
        if self.spring_set is not None:     # a missing file or bad key: the loader's one line, before any case
            from metro_exudyn.parts.spring_file import load_spring_set
            load_spring_set(self.spring_set, derive=False)
        if self.excitation is not None:     # likewise: the excitation loader's one line
            from metro_exudyn.parts.roughness.excitation_input import load_excitation
            ex = load_excitation(self.excitation)
            if self.domain == "frequency":
                try:
                    ex.frequency_lines(1.0, 1.0)      # what is time domain only depends on neither
                except ModelError as e:
                    raise ModelError(f"excitation {self.excitation}: {e}") from None
        if self.domain == "time":
            self.ride_settings((self.speed_km_per_h or 90.0) * KMH, SEED_DEFAULT).validate()
        from metro_exudyn.parts.roughness import open_roughness, open_spectrum
        if self.domain == "frequency":
            open_spectrum(self.roughness, "--domain frequency", otherwise=", or --domain time")
        else:
            open_roughness(self.roughness)             # the name or file must exist in either domain

    def ride_settings(self, speed_m_s: float, seed: int):
        return RideSettings(speed=speed_m_s, duration=self.duration, run_in=self.run_in, dt=self.dt,
                            seed=seed, contact=self.contact, spring_model=self.spring_model, assembly=self.assembly)

    def spec(self) -> dict:
        """The settings that enter a case (and its id).  ``spring_model`` enters only when it is not
        the chain, so the ids of chain cases stored before the option existed stay valid, and a helix
        case never has a chain case's id (a resumed store never mixes the two).  ``spring_set`` (given
        only by ``--spring``) enters with the SHA-256 of its file: an edited spring file is another case.
        ``excitation`` likewise, only when given (the ids of cases without one stay as they were).
        ``assembly`` enters a time-domain case unless it is ``reference``: the cases stored before the
        matrix became the default (MC-011) were reference rides and keep their ids, and a store of
        those is not resumed as matrix rides."""
        d = {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}
        if self.spring_model == "chain":
            d.pop("spring_model")
        if self.spring_set is not None:
            from metro_exudyn.parts.spring_file import spring_set_identity
            d["spring_set_sha256"] = spring_set_identity(self.spring_set)["sha256"]
        if self.excitation is not None:
            from metro_exudyn.parts.roughness.excitation_input import excitation_identity
            d["excitation_sha256"] = excitation_identity(self.excitation)["sha256"]
        if self.domain == "frequency":   # these do not enter a frequency-domain case
            for k in ("duration", "run_in", "dt", "contact", "assembly"):
                d.pop(k)
        else:
            d.pop("damping")
            if self.assembly == "reference":
                d.pop("assembly")
        return d


@dataclass(frozen=True)
class Case:
    params: tuple          # ((name, value), ...) in axis order
    settings: SweepSettings

    def get(self, name: str, default=None):
        return dict(self.params).get(name, default)

    @property
    def speed_km_per_h(self) -> float:
        return float(self.get("speed", self.settings.speed_km_per_h))

    @property
    def track_name(self) -> str:
        return str(self.get("track", self.settings.track))

    @property
    def seed(self) -> int:
        return int(self.get("seed", SEED_DEFAULT))

    @property
    def case_id(self) -> str:
        # the default S-N curve's file enters: a store damaged on another curve is never resumed
        blob = json.dumps({"params": [list(p) for p in self.params], "settings": self.settings.spec(),
                           "sn_curve_sha256": sn_curve_identity()["sha256"]}, sort_keys=True)
        return hashlib.sha1(blob.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Grid:
    axes: tuple            # (Axis, ...)
    settings: SweepSettings

    def __post_init__(self):
        names = [a.name for a in self.axes]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ModelError(f"--param {sorted(dup)[0]}: given more than once (give one list per name)")
        if self.settings.domain == "frequency" and "seed" in names:
            raise ModelError("--param seed / --seeds: the frequency domain has no roughness realisations "
                             "(allowed: --domain time)")

    def cases(self) -> list[Case]:
        names = [a.name for a in self.axes]
        return [Case(tuple(zip(names, combo)), self.settings)
                for combo in itertools.product(*(a.values for a in self.axes))]

    def spec(self) -> dict:
        return {"params": [[a.name, list(a.values)] for a in self.axes], "settings": self.settings.spec()}


def make_grid(params: Iterable[str], settings: SweepSettings, seeds: int | None = None) -> Grid:
    axes = [parse_param(p) for p in params]
    if seeds is not None:
        if seeds < 1:
            raise ModelError(f"--seeds {seeds}: not allowed (allowed: >= 1)")
        if any(a.name == "seed" for a in axes):
            raise ModelError("--seeds and --param seed=...: give one of them")
        axes.append(Axis("seed", tuple(range(1, seeds + 1))))
    names = {a.name for a in axes}
    # a default that an axis overrides is not part of the grid (a resume must not depend on it)
    settings = replace(settings, track=None if "track" in names else settings.track,
                       speed_km_per_h=None if "speed" in names else settings.speed_km_per_h)
    return Grid(tuple(axes), settings)
