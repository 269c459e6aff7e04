"""Calibration of the vehicle values the paper omits (its Table 3), against paper model data only.

Calibration is not validation: a reconstructed value is fitted only to what the paper states as model
data or as a system frequency, and every result the paper argues with is held out.

Targets (the only paper quantities read here):

- the 22 kN combined spring-set preload (paper §2.2): the car-body mass follows from it through the
  arm lever (:func:`candidate`), so it holds by construction and is checked;
- the three P2 frequencies 61 / 38 / 42 Hz (paper §4.2, read off Fig. 5: where the vehicle's own
  wheel receptance crosses each track's), each to be met within 1 Hz;
- the car-body bounce near 1 Hz (a B-type metro car; the paper's vehicle model of §3.1).

Plausibility constraints (:mod:`metro_exudyn.parts.vehicle_plausibility`, shared with the
uncertainty study; not paper numbers): the damped modes on rigid supports keep the car-body bounce at 0.8-1.2 Hz
with a damping ratio of 0.1-0.3 and the bogie bounce and pitch modes at damping ratios of 0.15-0.5;
the full car (two sides) weighs 35-45 t; every searched value stays in its literature range
(:data:`RANGES`).

Held out (never computed or read here; ``tests/test_vehicle_calibration.py`` enforces it): the
stress PSD peak frequencies of both springs, the inner/outer rms ratio, the two track ratios, the
corrugation gain, the contact-force peaks and the critical position.  The spring set itself (its
geometry and chain, fitted to the paper's FE stiffnesses and modes) is an input here.

Score (lower is better): squared P2 misses in units of the 1 Hz window, the car-body bounce miss in
units of 0.1 Hz, 100 per unit of constraint violation, plus a small pull (0.05 per squared half
range) towards the middle of each literature range, so that among candidates that meet the
targets the most typical values win instead of an arbitrary one.
"""
from __future__ import annotations

from dataclasses import replace
from functools import partial

import numpy as np

from metro_exudyn.parts.vehicle import GRAVITY, Vehicle
from metro_exudyn.parts.vehicle_plausibility import BOGIE_ZETA_RANGE, CAR_BODY_BOUNCE_RANGE_HZ, CAR_BODY_ZETA_RANGE, FULL_CAR_MASS_RANGE_T

TRACKS = ("slab60", "slab20", "booted")    # their files carry the paper's P2 (61 / 38 / 42 Hz)
P2_WINDOW_HZ = 1.0
CAR_BODY_BOUNCE_HZ = 1.0
CAR_BODY_BOUNCE_SCALE_HZ = 0.1
PENALTY_PER_UNIT = 100.0
TYPICAL_PULL = 0.05
P2_CALIBRATION_GRID_HZ = np.arange(20.0, 100.0 + 1e-9, 0.1)   # every paper P2 with room for the persistence check

# literature ranges, SI, one side of the car (half masses), with their sources
RANGES = {
    "bush_offset": (0.25, 0.50),            # radial-arm pivot to axle, m (radial-arm bogies)
    "spring_offset": (0.0, 0.35),           # axle to spring-set centre, m (offset spring, paper Fig. 4)
    "damper_offset": (0.10, 0.40),          # axle to primary damper, m
    "frame_mass": (1250.0, 1750.0),         # half of a 2.5-3.5 t metro bogie frame, kg
    "wheelset_mass": (700.0, 950.0),        # half of a 1.4-1.9 t wheelset, kg
    "arm_mass": (60.0, 150.0),              # cast axle-box arm, kg
    "arm_inertia": (1.0, 10.0),             # about the axle, kg m^2
    "bush_vertical_stiffness": (5e6, 20e6),  # radial stiffness of an arm node bush, N/m
    "bush_loss_factor": (0.10, 0.20),       # natural rubber
    "primary_damping": (3e3, 15e3),         # metro primary vertical damper, N s/m
    "secondary_damping": (8e3, 30e3),       # secondary vertical damper per bogie and side, N s/m
}
TARGETS = ("spring_set_load_N", "p2_slab60_Hz", "p2_slab20_Hz", "p2_booted_Hz", "car_body_bounce_Hz")
CONSTRAINTS = ("car_body_bounce_Hz", "car_body_bounce_damping_ratio", "bogie_damping_ratio_min",
               "bogie_damping_ratio_max", "full_car_t")


def candidate(base: Vehicle, p: dict) -> Vehicle:
    """The vehicle for parameters p: the car body from the 22 kN preload through the arm lever, the
    air spring and the pitch inertias scaled with the masses (car-body bounce kept near 1 Hz)."""
    lever = (p["bush_offset"] + p["spring_offset"]) / p["bush_offset"]
    box_mass = base.spring_set.preload * lever / GRAVITY            # sprung mass per axle box [kg]
    car = 4.0 * (box_mass - p["frame_mass"] / 2.0)                    # one side, two bogies
    scale = car / base.car_body_mass
    return replace(base, car_body_mass=car, car_body_pitch_inertia=base.car_body_pitch_inertia * scale,
                   secondary_stiffness=base.secondary_stiffness * scale,
                   frame_pitch_inertia=base.frame_pitch_inertia * p["frame_mass"] / base.frame_mass, **p)


def evaluate(base: Vehicle, tracks: dict, p: dict, check_load: bool = False) -> dict:
    """Targets, constraints and score of one candidate (frequency-domain, rigid-support modes).

    The spring-set load holds by construction (:func:`candidate`); ``check_load`` solves the statics
    to show it (slow: the preload settling), else it is reported as NaN."""
    from metro_exudyn.solvers.vehicle_response import linear_vehicle, p2_frequencies, static_loads, vehicle_modes
    v = candidate(base, p)
    p2 = p2_frequencies(linear_vehicle(v), tracks, P2_CALIBRATION_GRID_HZ)
    modes = vehicle_modes(v, f_max=40.0)
    body = next((m for m in modes if m["name"] == "car-body bounce"), None)
    bogie = [m["damping_ratio"] for m in modes if m["name"].startswith("bogie")]
    load = float(np.max(np.abs(static_loads(v).spring_set_load_N))) if check_load else float("nan")
    car_t = 2 * (v.car_body_mass + 2 * v.frame_mass + 4 * v.wheelset_mass + 4 * v.arm_mass) / 1e3
    r = {**p, "spring_set_load_N": load, **{f"p2_{k}_Hz": p2[k] for k in tracks},
         "car_body_bounce_Hz": body["frequency_Hz"] if body else float("nan"),
         "car_body_bounce_damping_ratio": body["damping_ratio"] if body else float("nan"),
         "bogie_damping_ratio_min": min(bogie) if bogie else float("nan"),
         "bogie_damping_ratio_max": max(bogie) if bogie else float("nan"),
         "bogie_modes_found": len(bogie), "full_car_t": car_t}
    r["score"] = score(r, tracks)
    return r


def _outside(x: float, lo: float, hi: float, scale: float) -> float:
    if not np.isfinite(x):
        return 10.0
    return (max(0.0, lo - x) + max(0.0, x - hi)) / scale


def score(r: dict, tracks: dict) -> float:
    """Lower is better; below 1 means every P2 within its window and no constraint violated."""
    s = sum(((r[f"p2_{k}_Hz"] - t.paper_p2_frequency) / P2_WINDOW_HZ) ** 2 for k, t in tracks.items())
    s += ((r["car_body_bounce_Hz"] - CAR_BODY_BOUNCE_HZ) / CAR_BODY_BOUNCE_SCALE_HZ) ** 2 \
        if np.isfinite(r["car_body_bounce_Hz"]) else 100.0
    violation = (_outside(r["car_body_bounce_Hz"], *CAR_BODY_BOUNCE_RANGE_HZ, 0.1)
                 + _outside(r["car_body_bounce_damping_ratio"], *CAR_BODY_ZETA_RANGE, 0.05)
                 + _outside(r["bogie_damping_ratio_min"], *BOGIE_ZETA_RANGE, 0.05)
                 + _outside(r["bogie_damping_ratio_max"], *BOGIE_ZETA_RANGE, 0.05)
                 + _outside(r["full_car_t"], *FULL_CAR_MASS_RANGE_T, 1.0)
                 + (0.0 if r["bogie_modes_found"] >= 2 else 1.0)
                 + sum(max(0.0, abs(r[f"p2_{k}_Hz"] - t.paper_p2_frequency) - P2_WINDOW_HZ) for k, t in tracks.items()))
    s += PENALTY_PER_UNIT * violation
    s += TYPICAL_PULL * sum(((r[k] - 0.5 * (lo + hi)) / (0.5 * (hi - lo))) ** 2 for k, (lo, hi) in RANGES.items())
    return float(s)


def range_edges(p: dict, fraction: float = 0.05) -> list[str]:
    """Names of the values within ``fraction`` of their range width from an edge."""
    out = []
    for k, (lo, hi) in RANGES.items():
        d = min(p[k] - lo, hi - p[k]) / (hi - lo)
        if d <= fraction:
            out.append(f"{k} = {p[k]:.4g} (range {lo:g}-{hi:g})")
    return out


def meets_everything(r: dict, tracks: dict) -> bool:
    """Every target within its window and every constraint held.  A spring-set load not solved
    (NaN: :func:`evaluate` without ``check_load``) is not met: evaluate with ``check_load=True``."""
    return (all(abs(r[f"p2_{k}_Hz"] - t.paper_p2_frequency) <= P2_WINDOW_HZ for k, t in tracks.items())
            and abs(r["spring_set_load_N"] / 22e3 - 1) <= 0.02           # False for NaN
            and CAR_BODY_BOUNCE_RANGE_HZ[0] <= r["car_body_bounce_Hz"] <= CAR_BODY_BOUNCE_RANGE_HZ[1]
            and CAR_BODY_ZETA_RANGE[0] <= r["car_body_bounce_damping_ratio"] <= CAR_BODY_ZETA_RANGE[1]
            and BOGIE_ZETA_RANGE[0] <= r["bogie_damping_ratio_min"]
            and r["bogie_damping_ratio_max"] <= BOGIE_ZETA_RANGE[1]
            and FULL_CAR_MASS_RANGE_T[0] <= r["full_car_t"] <= FULL_CAR_MASS_RANGE_T[1])


def _evaluate_numbered(base: Vehicle, tracks: dict, item: tuple[int, dict]) -> tuple[int, dict]:
    number, p = item
    return number, evaluate(base, tracks, p)


def _evaluate_all(base: Vehicle, tracks: dict, candidates: list[dict], executor: str, workers: int | None,
                  scheduler: str | None) -> list[dict]:
    """``evaluate`` over ``candidates`` on the project's executor, results in the candidates' order."""
    from metro_exudyn.studies.executor import execute
    rows = [None] * len(candidates)
    job = partial(_evaluate_numbered, base, tracks)
    for _, result, err in execute(job, list(enumerate(candidates)), executor, workers, scheduler):
        if err is not None:
            raise err
        number, row = result
        rows[number] = row
    return rows


def search(base: Vehicle, tracks: dict, samples: int = 300, refine: int = 150, seed: int = 1,
           executor: str = "local", workers: int | None = 2, scheduler: str | None = None) -> list[dict]:
    """Latin-hypercube search within :data:`RANGES`, then a local refinement around the best six.

    Parameters
    ----------
    base : Vehicle
        The vehicle whose :data:`RANGES` values are searched (everything else is kept).
    tracks : dict
        Track name -> Track, carrying the paper's P2 frequency (:data:`TRACKS`).
    samples : int
        Latin-hypercube candidates.
    refine : int
        Local candidates: a Gaussian step (6 % of each range width) from one of the six best.
    seed : int
        Seed of the hypercube and the refinement steps.
    executor, workers, scheduler
        Where the candidates run (:func:`metro_exudyn.studies.executor.execute`: a local fork pool
        or Dask, each worker's BLAS held to one thread).

    Returns
    -------
    list of dict
        Every candidate's :func:`evaluate` row (``samples + refine`` rows), lowest score first.
    """
    from scipy.stats import qmc
    if samples < 1 or refine < 0:
        from metro_exudyn.model.config import ModelError
        raise ModelError(f"--samples {samples} / --refine {refine} not allowed (allowed: samples >= 1, refine >= 0)")
    lo = np.array([r[0] for r in RANGES.values()])
    hi = np.array([r[1] for r in RANGES.values()])
    draw = lambda x: dict(zip(RANGES, map(float, np.clip(x, lo, hi))))
    unit = qmc.LatinHypercube(d=len(lo), seed=seed).random(samples)
    rng = np.random.default_rng(seed)
    rows = _evaluate_all(base, tracks, [draw(lo + u * (hi - lo)) for u in unit], executor, workers, scheduler)
    best = sorted(rows, key=lambda r: r["score"])[:6]
    local = [draw(np.array([b[k] for k in RANGES]) + rng.normal(0, 0.06, len(lo)) * (hi - lo))
             for b in (best[rng.integers(len(best))] for _ in range(refine))]
    rows += _evaluate_all(base, tracks, local, executor, workers, scheduler)
    return sorted(rows, key=lambda r: r["score"])
