"""Parameter studies: grid parsing, the case model, executors and the resume store.

A grid is the Cartesian product of ``--param`` axes, ``name=a:b:step`` (inclusive range) or
``name=v1,v2,...``.  Names: ``speed`` [km/h], ``track`` (model names or files), ``seed``,
``spring.variant`` (:mod:`variants`) and dotted paths into the frozen model dataclasses
(``spring.inner.active_coils``, ``track.fastener.stiffness``, ``vehicle.wheelset_mass``, ... in SI
units), applied with :func:`dataclasses.replace` on the loaded models.

Each case runs the time-domain ride (:mod:`ride`) or the frequency-domain model (:mod:`frequency`)
in its own process: a local fork pool by default (one Exudyn model per process, never a shared
``mbs``) or a Dask ``distributed`` cluster.  The driver writes every finished case atomically to
``DIR/cases/<id>.json``; a rerun of the same grid skips them (resume after interruption).

Per case (axle box 1, 1.2 coils from the bottom of each spring, paper §4.1): rms and peak frequency
of the dynamic stress of both springs, contact force of wheel 1 (rms, peak frequency, maximum),
P2 of the case's track with the case's vehicle (:func:`vehicle_response.p2_frequencies`), the first
surge mode of the case's inner spring (Eq. 2 and the model's chain), and the inner spring's damage
per km and life: frequency domain by Dirlik's method over the stress PSD (:func:`fatigue.spectral_damage`),
time domain from ``ride_fatigue.add_damage_to_summary`` when that module exists (rainflow and Dirlik
over the Welch PSD of the history); ``inner_damage_per_km_dirlik`` / ``inner_life_km_dirlik`` are in
both domains.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import shutil
import socket
import threading
import time
from dataclasses import dataclass, fields, is_dataclass, replace
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

import numpy as np

from .config import ModelError
from .ride import RideSettings
from .units import KMH

DOMAINS = ("time", "frequency")
EXECUTORS = ("local", "dask")
DAMPING = ("hysteretic", "viscous")
FREQUENCY_GRID_HZ = np.arange(1.0, 250.0 + 1e-9, 0.1)   # 0.1 Hz: rms converged to 0.4 % (0.05 Hz check)
SEED_DEFAULT = 1

# --- parameter keys --------------------------------------------------------------------------

_SPRING_FIELDS = {"wire_diameter": "m", "coil_diameter": "m", "active_coils": "1", "total_coils": "1",
                  "shear_modulus": "Pa", "density": "kg/m^3", "loss_factor": "1",
                  "chain.n_masses": "1", "chain.end_mass_ratio": "1", "chain.mass_ratio": "1",
                  "chain.end_stiffness_ratio": "1"}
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
SPECIAL_KEYS = ("speed", "track", "seed", "spring.variant")
_INTEGER_KEYS = {"seed", "spring.inner.chain.n_masses", "spring.outer.chain.n_masses"}
_TEXT_KEYS = {"track", "spring.variant"}

_UNIT_SUFFIX = {"1": "", "m": "_m", "Pa": "_Pa", "N/m": "_N_per_m", "kg": "_kg", "kg/m^3": "_kg_per_m3",
                "N": "_N", "Hz": "_Hz", "N*s/m": "_N_s_per_m", "N*m/rad": "_N_m_per_rad",
                "kg*m^2": "_kg_m2", "kg/m": "_kg_per_m", "N*m^2": "_N_m2", "kg*m": "_kg_m",
                "N/m^1.5": "_N_per_m1p5"}


def allowed_keys_text() -> str:
    """The allowed --param names, compactly (for one-line errors)."""
    groups: dict[str, list[str]] = {}
    for k in MODEL_KEYS:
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
    if name not in SPECIAL_KEYS and name not in MODEL_KEYS:
        raise ModelError(f"--param {text}: unknown name '{name}' (allowed: {allowed_keys_text()})")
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
            from .variants import variant_names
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

    def validate(self) -> None:
        if self.domain not in DOMAINS:
            raise ModelError(f"--domain {self.domain} not allowed (allowed: {', '.join(DOMAINS)})")
        if self.damping not in DAMPING:
            raise ModelError(f"--damping {self.damping} not allowed (allowed: {', '.join(DAMPING)})")
        if self.domain == "time":
            self.ride_settings((self.speed_km_per_h or 90.0) * KMH, SEED_DEFAULT).validate()
        from .roughness import open_roughness, open_spectrum
        if self.domain == "frequency":
            open_spectrum(self.roughness, "--domain frequency", otherwise=", or --domain time")
        else:
            open_roughness(self.roughness)             # the name or file must exist in either domain

    def ride_settings(self, speed_m_s: float, seed: int):
        return RideSettings(speed=speed_m_s, duration=self.duration, run_in=self.run_in, dt=self.dt,
                            seed=seed, contact=self.contact)

    def spec(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}
        if self.domain == "frequency":   # these do not enter a frequency-domain case
            for k in ("duration", "run_in", "dt", "contact"):
                d.pop(k)
        else:
            d.pop("damping")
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
        blob = json.dumps({"params": [list(p) for p in self.params], "settings": self.settings.spec()},
                          sort_keys=True)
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

    def validate(self) -> None:
        """Build every distinct model of the grid once, so that a bad value fails before any run."""
        self.settings.validate()
        seen = set()
        for c in self.cases():
            key = tuple((n, v) for n, v in c.params if n not in ("speed", "seed"))
            if key not in seen:
                seen.add(key)
                case_models(c)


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


# --- models of a case ----------------------------------------------------------------------------

def _replace_path(obj, parts: list[str], value, key: str):
    head = parts[0]
    if not is_dataclass(obj) or head not in {f.name for f in fields(obj)}:
        raise ModelError(f"--param {key}: the model has no field '{head}'")
    if len(parts) == 1:
        if head == "active_coils":  # keep the dead coils of each end: total coils move with n
            return replace(obj, active_coils=value, total_coils=value + 2.0 * obj.dead_coils_per_end)
        return replace(obj, **{head: value})
    child = getattr(obj, head)
    if child is None:
        raise ModelError(f"--param {key}: this model has no '{head}' (e.g. a single-layer track has no boot)")
    return replace(obj, **{head: _replace_path(child, parts[1:], value, key)})


def _check_spring_set(ss, key: str) -> None:
    for s in (ss.inner, ss.outer):
        if not s.wire_diameter < s.coil_diameter:
            raise ModelError(f"--param {key}: {s.name} wire diameter {s.wire_diameter:g} m must be smaller "
                             f"than its coil diameter {s.coil_diameter:g} m")
        if s.total_coils < s.active_coils:
            raise ModelError(f"--param {key}: {s.name} total coils {s.total_coils:g} < active coils {s.active_coils:g}")
    if not ss.inner.coil_diameter + ss.inner.wire_diameter < ss.outer.coil_diameter - ss.outer.wire_diameter:
        raise ModelError(f"--param {key}: the inner spring (outside diameter "
                         f"{ss.inner.coil_diameter + ss.inner.wire_diameter:g} m) no longer fits inside the "
                         f"outer spring (inside diameter {ss.outer.coil_diameter - ss.outer.wire_diameter:g} m)")
    if not ss.pad.inner_diameter < ss.pad.outer_diameter:
        raise ModelError(f"--param {key}: pad inner diameter must be smaller than its outer diameter")


@lru_cache(maxsize=8)
def _base_vehicle(name: str):
    from .vehicle import load_vehicle
    return load_vehicle(name)


@lru_cache(maxsize=16)
def _base_track(name: str):
    from .track import load_track
    return load_track(name)


def case_models(case: Case):
    """(vehicle, track) of a case: the loaded models with the variant and overrides applied."""
    from .variants import apply_variant
    v = _base_vehicle(case.settings.vehicle)
    ss = v.spring_set
    if case.get("spring.variant") is not None:
        ss = apply_variant(case.get("spring.variant"), ss)
    key = ""
    for name, value in case.params:
        if name.startswith("spring.") and name != "spring.variant":
            key = name
            ss = _replace_path(ss, name.split(".")[1:], value, name)
    _check_spring_set(ss, key or "spring.variant")
    v = replace(v, spring_set=ss)
    for name, value in case.params:
        if name.startswith("vehicle."):
            v = _replace_path(v, name.split(".")[1:], value, name)
    if v.semi_wheelbase >= v.bogie_semi_spacing:
        raise ModelError("--param vehicle.semi_wheelbase: must be smaller than vehicle.bogie_semi_spacing")
    t = _base_track(case.track_name)
    for name, value in case.params:
        if name.startswith("track."):
            t = _replace_path(t, name.split(".")[1:], value, name)
    return v, t


# --- running one case ------------------------------------------------------------------------

_PROCESS_LOCK = threading.Lock()   # exudyn.symbolic variables are process-global: one ride per process


@lru_cache(maxsize=8)
def _linear_vehicle(vehicle):
    from .vehicle_response import linear_vehicle
    return linear_vehicle(vehicle)


@lru_cache(maxsize=32)
def _p2(vehicle, track) -> float:
    from .vehicle_response import p2_frequencies
    return float(p2_frequencies(_linear_vehicle(vehicle), {"t": track})["t"])


@lru_cache(maxsize=8)
def _static_stress(vehicle) -> dict:
    """Static stress at 1.2 coils from the bottom of each spring, axle box 1 [Pa]."""
    from .records import coils_from_bottom
    from .spring import SPRING_NAMES, chain_layout, stress_at
    from .vehicle_response import static_loads
    seg = static_loads(vehicle).segment_forces
    out = {}
    for name in SPRING_NAMES:
        s = vehicle.spring_set.spring(name)
        out[name] = float(stress_at(chain_layout(s), seg[(0, name)], coils_from_bottom(s.total_coils, "bottom")))
    return out


@lru_cache(maxsize=4)
def _roughness_spec(name: str):
    from .roughness import load_roughness
    return load_roughness(name)


def clear_caches() -> None:
    """Forget the per-process model caches (benchmarks: every run starts cold)."""
    for fn in (_base_vehicle, _base_track, _linear_vehicle, _p2, _static_stress, _roughness_spec, _frequency_model):
        fn.cache_clear()


def _model_columns(vehicle, track) -> dict:
    from .spring import chain_eigenfrequencies, chain_layout, static_stiffness, surge_frequency_fixed_fixed
    row = {"p2_frequency_Hz": _p2(vehicle, track)}
    for name in ("inner", "outer"):
        s = vehicle.spring_set.spring(name)
        row[f"{name}_surge_eq2_Hz"] = surge_frequency_fixed_fixed(s)
        row[f"{name}_surge_chain_Hz"] = float(chain_eigenfrequencies(chain_layout(s), "fixed-fixed")[0])
        row[f"{name}_static_stiffness_eq1_N_per_m"] = static_stiffness(s)
    return row


def _stress_columns(rec: dict, name: str) -> dict:
    return {f"{name}_static_MPa": rec["static_MPa"], f"{name}_rms_dynamic_MPa": rec["rms_dynamic_MPa"],
            f"{name}_max_abs_dynamic_MPa": rec["max_abs_dynamic_MPa"],
            f"{name}_peak_frequency_Hz": rec["peak_frequency_Hz"]}


def _time_damage(summary: dict, res) -> dict:
    """Damage columns from the fatigue layer's ride hook, if it exists (else none)."""
    try:
        from . import ride_fatigue
    except ImportError:
        return {}
    hook = getattr(ride_fatigue, "add_damage_to_summary", None)
    if hook is None:
        return {}
    import inspect
    n_args = len(inspect.signature(hook).parameters)
    out = hook(summary, res) if n_args >= 2 else hook(summary)
    summary = out if isinstance(out, dict) else summary
    rec = next(r for r in summary["stress_locations"]
               if r["axle_box"] == 1 and r["spring"] == "inner" and r["end"] == "bottom")
    out = {}
    for k, v in rec.items():
        if ("damage" in k or "life" in k) and isinstance(v, (int, float)) and not isinstance(v, bool):
            out["inner_life_km_rainflow" if k == "life_km" else f"inner_{k}"] = float(v)  # hook: life by rainflow
    d = out.get("inner_damage_per_km_dirlik")
    if d is not None:
        out["inner_life_km_dirlik"] = math.inf if d == 0 else 1.0 / d
    return out


def _run_time(case: Case, vehicle, track) -> dict:
    from .commands.ride import ride_summary
    from .ride import roughness_profile, run_ride
    from .track_modal import ModalTrack
    rs = case.settings.ride_settings(case.speed_km_per_h * KMH, case.seed)
    rs.validate()
    profile, spec, band = roughness_profile(case.settings.roughness, vehicle, rs)
    with _PROCESS_LOCK:
        res = run_ride(vehicle, ModalTrack.from_track(track), profile, rs)
    res.info.update({"track": track, "roughness": case.settings.roughness, "roughness_band_m": band,
                     "roughness_spec": spec, "profile": profile})
    summary = ride_summary(res)
    loc = {(r["spring"], r["end"]): r for r in summary["stress_locations"] if r["axle_box"] == 1}
    c = summary["contact"][0]
    row = {**_stress_columns(loc[("inner", "bottom")], "inner"), **_stress_columns(loc[("outer", "bottom")], "outer"),
           "contact_rms_dynamic_kN": c["rms_dynamic_N"] / 1e3, "contact_peak_frequency_Hz": c["peak_frequency_Hz"],
           "contact_max_kN": float(np.max(res.contact_force[:, 0])) / 1e3,
           "contact_loss_fraction": c["contact_loss_fraction"],
           "simulated_time_s": res.simulated_time_s, "integration_wall_time_s": res.wall_time_s}
    row.update(_time_damage(summary, res))
    return row


@lru_cache(maxsize=8)
def _frequency_model(vehicle, track):
    from .frequency import FrequencyModel
    return FrequencyModel.build(vehicle, track)


def _run_frequency(case: Case, vehicle, track) -> dict:
    from .fatigue import life_from_damage, spectral_damage
    from .frequency import stress_transfer
    from .materials import load_sn_curve
    from .records import contact_record, coils_from_bottom, stress_location_record
    from .roughness import default_band
    v = case.speed_km_per_h * KMH
    f = FREQUENCY_GRID_HZ
    resp = _frequency_model(vehicle, track).respond(f, v, case.settings.damping)
    Sz = _roughness_spec(case.settings.roughness).psd_frequency(f, v, default_band(v))
    static = _static_stress(vehicle)
    sn = load_sn_curve()
    row = {}
    km_s = 1000.0 / v   # seconds per km
    for name in ("inner", "outer"):
        s = vehicle.spring_set.spring(name)
        H = stress_transfer(vehicle, resp, 0, name, coils_from_bottom(s.total_coils, "bottom"))
        S = np.abs(H) ** 2 * Sz
        rec = stress_location_record(0, name, "bottom", f, S, static_Pa=static[name])
        row.update(_stress_columns(rec, name))
        d_km = spectral_damage(f, S, km_s, static[name], sn, "dirlik")
        life = life_from_damage(d_km, km_s, v)
        row[f"{name}_damage_per_km_dirlik"] = d_km
        row[f"{name}_life_km_dirlik"] = life.life_km
    P = resp.contact_force[:, 0]
    c = contact_record(0, f, np.abs(P) ** 2 * Sz)
    row.update({"contact_rms_dynamic_kN": c["rms_dynamic_N"] / 1e3, "contact_peak_frequency_Hz": c["peak_frequency_Hz"],
                "contact_max_kN": None, "contact_loss_fraction": None})
    return row


def run_case(case: Case) -> dict:
    """One case -> one results-table row (plain JSON types).  Runs in a worker process."""
    started = time.time()
    t0, c0 = time.perf_counter(), time.process_time()
    vehicle, track = case_models(case)
    row = {"case_id": case.case_id}
    for name, value in case.params:
        row[column_name(name)] = value
    if "speed" not in dict(case.params):
        row["speed_km_per_h"] = case.speed_km_per_h
    if "track" not in dict(case.params):
        row["track"] = case.track_name
    row["domain"] = case.settings.domain
    row.update(_model_columns(vehicle, track))
    row.update(_run_time(case, vehicle, track) if case.settings.domain == "time"
               else _run_frequency(case, vehicle, track))
    row.update({"wall_time_s": time.perf_counter() - t0, "cpu_time_s": time.process_time() - c0,
                "started_at_unix_s": started,
                "finished_at_unix_s": time.time(), "pid": os.getpid(), "host": socket.gethostname()})
    from .output import to_jsonable
    return to_jsonable(row)


# --- executors ----------------------------------------------------------------------------------

_BLAS_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
                 "openblas_set_num_threads64_", "openblas_set_num_threads")


def limit_blas_threads(n: int = 1) -> int:
    """Hold every loaded OpenBLAS (numpy's and scipy's) to ``n`` threads in this process; returns
    how many libraries were set.  Process-parallel cases must not each start a BLAS thread pool
    as large as the machine: measured here, two fork workers with 2-thread OpenBLAS ran the
    frequency-domain case 3.7x slower than one (spinning BLAS threads fight over the cores)."""
    import ctypes
    try:
        maps = Path("/proc/self/maps").read_text().splitlines()
    except OSError:
        return 0
    libs = sorted({ln.split()[-1] for ln in maps if "openblas" in ln.lower() and ln.split()[-1].startswith("/")})
    count = 0
    for lib in libs:
        try:
            handle = ctypes.CDLL(lib)
        except OSError:
            continue
        for sym in _BLAS_SETTERS:
            fn = getattr(handle, sym, None)
            if fn is not None:
                fn(ctypes.c_int(n))
                count += 1
                break
    return count


def _worker_init() -> None:
    limit_blas_threads(1)


def run_case_in_worker(case: Case) -> dict:
    """run_case for a pool or cluster worker process: BLAS held to one thread first."""
    limit_blas_threads(1)
    return run_case(case)


def _serial(fn, items) -> Iterator[tuple[Any, Any, BaseException | None]]:
    for it in items:
        try:
            yield it, fn(it), None
        except (ModelError, RuntimeError, ValueError, ArithmeticError) as e:
            yield it, None, e


def _local_pool(fn, items, workers: int):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    # fork: workers inherit the imported modules (spawn would re-import Exudyn, ~1 s per worker)
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"),
                               initializer=_worker_init)
    try:
        futures = {pool.submit(fn, it): it for it in items}
        for fut in as_completed(futures):
            e = fut.exception()
            yield futures[fut], (None if e else fut.result()), e
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _dask(fn, items, workers: int | None, scheduler: str | None):
    import logging
    from distributed import Client, LocalCluster, as_completed
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as e:
            raise ModelError(f"--scheduler {scheduler}: cannot connect ({e})") from None
    else:
        # one thread per worker: a time-domain case owns its process (exudyn.symbolic is global)
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    try:
        if fn is run_case:
            fn = run_case_in_worker
        futures = client.map(fn, items, pure=False)
        index = {f.key: it for f, it in zip(futures, items)}
        for fut in as_completed(futures):
            e = fut.exception()
            yield index[fut.key], (None if e else fut.result()), e
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def execute(fn: Callable, items: list, executor: str = "local", workers: int | None = None,
            scheduler: str | None = None) -> Iterator[tuple[Any, Any, BaseException | None]]:
    """Run ``fn`` over ``items``; yields (item, result, exception) as cases finish."""
    check_executor(executor, workers, scheduler)
    n = workers or os.cpu_count() or 1
    if not items:
        return iter(())
    if executor == "dask":
        return _dask(fn, items, n, scheduler)
    if n == 1 or len(items) == 1:
        return _serial(fn, items)
    return _local_pool(fn, items, min(n, len(items)))


def check_executor(executor: str, workers: int | None, scheduler: str | None) -> None:
    if executor not in EXECUTORS:
        raise ModelError(f"--executor {executor} not allowed (allowed: {', '.join(EXECUTORS)})")
    if scheduler and executor != "dask":
        raise ModelError("--scheduler: only with --executor dask")
    if workers is not None and workers < 1:
        raise ModelError(f"--workers {workers}: not allowed (allowed: >= 1)")
    if scheduler and workers is not None:
        raise ModelError("--workers: the cluster at --scheduler has its own workers (give one of them)")


# --- resume store ---------------------------------------------------------------------------

GRID_FILE = "grid.json"
CASES_DIR = "cases"


def atomic_write_text(path: Path, text: str) -> None:
    """Write a file whole or not at all (temporary sibling + os.replace)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


class CaseStore:
    """DIR/grid.json (the grid) and DIR/cases/<case_id>.json (one finished case each)."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.cases_dir = self.root / CASES_DIR

    def open(self, grid: Grid, force: bool = False) -> None:
        """Create the store, or reopen it for resume when it holds the same grid."""
        spec = json.loads(json.dumps(grid.spec()))
        if self.root.exists() and not self.root.is_dir():
            raise ModelError(f"--out {self.root}: exists and is not a directory")
        if self.root.exists() and force:
            shutil.rmtree(self.root)
        if self.root.exists() and any(self.root.iterdir()):
            gf = self.root / GRID_FILE
            if not gf.is_file():
                raise ModelError(f"--out {self.root}: exists and is not a sweep directory (no {GRID_FILE}); "
                                 f"use a new DIR or --force")
            stored = json.loads(gf.read_text(encoding="utf-8"))
            if stored != spec:
                raise ModelError(f"--out {self.root}: holds a different grid ({_grid_text(stored)}; requested "
                                 f"{_grid_text(spec)}); resume needs the same grid: use a new DIR or --force")
        self.cases_dir.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.root / GRID_FILE, json.dumps(spec, indent=2) + "\n")

    def path(self, case_id: str) -> Path:
        return self.cases_dir / f"{case_id}.json"

    def done(self) -> set[str]:
        return {p.stem for p in self.cases_dir.glob("*.json")}

    def write(self, row: dict) -> None:
        atomic_write_text(self.path(row["case_id"]), json.dumps(row) + "\n")

    def read(self, case_id: str) -> dict:
        return json.loads(self.path(case_id).read_text(encoding="utf-8"))


def _grid_text(spec: dict) -> str:
    axes = " ".join(f"{n}={','.join(str(x) for x in v)}" for n, v in spec["params"])
    s = spec["settings"]
    return f"{axes or 'no axes'}; " + ", ".join(f"{k}={v}" for k, v in s.items())


# --- the sweep -----------------------------------------------------------------------------------

@dataclass
class SweepResult:
    grid: Grid
    rows: list[dict]                   # in grid order, finished cases only
    computed: list[str]                # case ids run now
    resumed: list[str]                 # case ids found in the store
    failed: dict[str, str]             # case id -> error
    wall_time_s: float
    executor: str
    workers: int | None


def run_sweep(grid: Grid, out: Path, executor: str = "local", workers: int | None = None,
              scheduler: str | None = None, force: bool = False,
              on_case: Callable[[dict], None] | None = None, progress: bool = False) -> SweepResult:
    """Run the pending cases of ``grid`` and store each in ``out``; read back all finished ones.

    ``on_case(row)`` is called after each case is stored (a KeyboardInterrupt raised there, as by
    Ctrl-C, stops the sweep with every finished case kept)."""
    check_executor(executor, workers, scheduler)
    grid.validate()
    store = CaseStore(out)
    store.open(grid, force)
    cases = grid.cases()
    done = store.done()
    pending = [c for c in cases if c.case_id not in done]
    resumed = [c.case_id for c in cases if c.case_id in done]
    computed, failed = [], {}
    bar = None
    if progress:
        import sys
        from tqdm import tqdm
        tqdm.monitor_interval = 0      # no monitor thread in a process that forks
        bar = tqdm(total=len(cases), initial=len(resumed), file=sys.stderr, desc="sweep", unit="case")
    t0 = time.perf_counter()
    try:
        for case, row, err in execute(run_case, pending, executor, workers, scheduler):
            if err is not None:
                failed[case.case_id] = f"{type(err).__name__}: {err}"
            else:
                store.write(row)
                computed.append(case.case_id)
                if on_case is not None:
                    on_case(row)
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    have = store.done()
    rows = [store.read(c.case_id) for c in cases if c.case_id in have]
    add_baseline_ratios(rows, grid)
    return SweepResult(grid, rows, computed, resumed, failed, wall, executor, workers)


def add_baseline_ratios(rows: list[dict], grid: Grid) -> None:
    """With a spring.variant axis holding 'baseline': each row's inner damage and rms over the
    baseline row with the same other parameters (the guideline study's factor)."""
    names = [a.name for a in grid.axes]
    if "spring.variant" not in names or "baseline" not in dict((a.name, a.values) for a in grid.axes)["spring.variant"]:
        return
    others = [column_name(n) for n in names if n != "spring.variant"]
    base = {tuple(r.get(k) for k in others): r for r in rows if r.get("spring_variant") == "baseline"}
    for r in rows:
        b = base.get(tuple(r.get(k) for k in others))
        for col, key in (("inner_rms_dynamic_MPa", "inner_rms_ratio_to_baseline"),
                         ("inner_damage_per_km_dirlik", "inner_damage_ratio_to_baseline")):
            if b is not None and isinstance(r.get(col), (int, float)) and isinstance(b.get(col), (int, float)) \
                    and b[col] != 0:
                r[key] = r[col] / b[col]


# --- results table ---------------------------------------------------------------------------------

def table_columns(rows: list[dict]) -> list[str]:
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def write_results(out: Path, result: SweepResult) -> dict:
    """results.csv (units in the column names) and results.json; returns the file names."""
    import csv
    import io
    from .output import dumps
    cols = table_columns(result.rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in result.rows:
        w.writerow(["" if r.get(c) is None else (repr(r[c]) if isinstance(r[c], float) else r[c]) for c in cols])
    atomic_write_text(Path(out) / "results.csv", buf.getvalue())
    doc = {"grid": result.grid.spec(), "n_cases": len(result.grid.cases()), "rows": result.rows,
           "failed": result.failed}
    atomic_write_text(Path(out) / "results.json", dumps(doc) + "\n")
    return {"results_csv": "results.csv", "results_json": "results.json"}
