"""The coupled time-domain ride: vehicle + spring chains + modal track + Hertz contact (paper §4).

Wheels stand still on the finite modal rail and the roughness is pulled through under them at the
running speed, as in the paper's model (docs/exudyn_notes.md §2).
Wheel i sees the profile at s_i(t) = v t - (x_1 - x_i): the leading wheel first.  The roughness is
faded in over the first half of the run-in (cosine ramp) and the whole run-in is discarded.

With ``coupling="moving"`` (``--moving``) the vehicle instead travels over discretely supported
track and sees the sleepers pass (ride_moving.py); the rest of the sequence is the same.

Sequence: build -> static equilibrium (gravity, spring preload, Hertz compression at the static
wheel loads) -> generalised-alpha integration with a pre-step function that feeds each contact its
roughness value and records the coordinates -> spring-element forces from those coordinates with
the same linear maps the frequency domain uses.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import exudyn as exu
import numpy as np

from metro_exudyn.assembly.contacts import add_contacts
from metro_exudyn.assembly.linearise import quiet_settings
from metro_exudyn.assembly.matrix_connectors import ASSEMBLIES, to_matrix
from metro_exudyn.assembly.vehicle import build_vehicle, finish_point_maps, settle_preload
from metro_exudyn.model.config import ModelError
from metro_exudyn.model.units import KMH
from metro_exudyn.parts.contact import hertz_force, linear_stiffness, static_compression
from metro_exudyn.parts.vehicle import Vehicle
from metro_exudyn.solvers.ride_handles import RideHandles
from metro_exudyn.solvers.ride_records import RecordStore, StepRoughness, StreamedRide, store_attrs, temporary_store_dir
from metro_exudyn.solvers.step_clock import StepClock
from metro_exudyn.solvers.vehicle_response import segment_maps, static_loads

esym = exu.symbolic
CONTACT_MODELS = ("hertz", "linear")
DAMPING_MODELS = ("maxwell", "viscous")   # loss factors as Maxwell series or dashpots (default)
SPRING_MODELS = ("chain", "helix")   # helix: reduced helical-wire springs, fixed or moving wheels
COUPLINGS = ("fixed", "moving")   # moving: vehicle travels over discrete supports (ride_moving.py)
POINTS_PER_PERIOD = 20   # dt must resolve the highest analysed frequency with this many steps


@dataclass(frozen=True)
class RideSettings:
    speed: float = 25.0             # m/s (90 km/h, paper §4.1)
    duration: float = 62.0          # simulated time including the run-in [s]: 60 s (1.5 km) analysed,
                                    # so that one ride's rainflow damage (slope 8) scatters within
                                    # about +-20 % (10-90 %) of its expectation; 16 s: -40/+45 %
    run_in: float = 2.0             # discarded start [s]: roughness fade-in over the first half,
                                    # then > 2 decay times of the inner surge mode (0.5 s, zeta 0.55 %)
    dt: float = 2e-4                # time step [s]: halving it changes the stresses < 0.1 % (tests)
    output_rate: float = 2500.0     # recorded samples per second [Hz] (43 per period at 58 Hz)
    f_max: float = 200.0            # highest frequency analysed (paper: 0-200 Hz)
    seed: int = 1
    roughness_scale: float = 1.0
    contact: str = "hertz"          # "linear" for like-for-like comparison with the frequency model
    spectral_radius: float = 0.9    # generalised-alpha rho_inf
    newton_relative_tolerance: float = 2e-3   # one modified-Newton iteration per step under AAR5
                                              # (it cuts the residual ~1e-3): the default ride's
                                              # summary moves < 0.01 % against 1e-4 (2 iterations),
                                              # a corrugation ride with contact loss < 0.1 % rms,
                                              # 1 % damage; 1e-2 would move the latter 4 % (docs/performance.md)
    coupling: str = "fixed"         # "moving": the vehicle travels over discrete supports (ride_moving.py)
    damping: str = "viscous"        # loss factors of track layers, pad and bush: "viscous" c = eta k / w_ref
                                    # or "maxwell" series (models/damping/maxwell.toml); viscous only
                                    # with coupling "moving" (its travelling-frame fasteners are dashpots)
    spring_model: str = "chain"     # "helix": Craig-Bampton helical-wire springs (assembly/helix_set.py)
    assembly: str = "matrix"        # "matrix": the linear connectors and weights as one object; "reference": each
                                    # its own Exudyn item, the same model (histories within 3e-8; MC-011, docs/performance.md)

    def validate(self) -> None:
        if not self.speed > 0:
            raise ModelError(f"--speed: {self.speed / KMH:g} km/h not allowed (allowed: > 0)")
        if not self.run_in >= 0:
            raise ModelError(f"--run-in: {self.run_in:g} s not allowed (allowed: >= 0)")
        if not self.duration > self.run_in:
            raise ModelError(f"--duration: {self.duration:g} s must be longer than the run-in "
                             f"({self.run_in:g} s)")
        dt_max = 1.0 / (POINTS_PER_PERIOD * self.f_max)
        if not 0 < self.dt <= dt_max:
            raise ModelError(f"--dt: {self.dt:g} s too coarse for the highest analysed frequency "
                             f"{self.f_max:g} Hz (allowed: 0 < dt <= {dt_max:g} s, "
                             f"{POINTS_PER_PERIOD} steps per period)")
        if self.contact not in CONTACT_MODELS:
            raise ModelError(f"contact model '{self.contact}' not allowed (allowed: {', '.join(CONTACT_MODELS)})")
        if self.damping not in DAMPING_MODELS:
            raise ModelError(f"damping model '{self.damping}' not allowed (allowed: {', '.join(DAMPING_MODELS)})")
        if self.damping == "maxwell" and self.spring_model != "chain":
            raise ModelError(f"damping 'maxwell' with spring model '{self.spring_model}' not allowed "
                             "(allowed: damping 'viscous' for the helix springs)")
        if self.coupling not in COUPLINGS:
            raise ModelError(f"coupling '{self.coupling}' not allowed (allowed: {', '.join(COUPLINGS)})")
        if self.coupling == "moving" and self.damping != "viscous":
            # the moving frame's fastener and boot matrices (ride_moving.MovingFrame) hold dashpots only
            raise ModelError(f"--moving with --damping {self.damping}: not supported "
                             "(allowed with --moving: --damping viscous)")
        if self.spring_model not in SPRING_MODELS:
            raise ModelError(f"--spring-model {self.spring_model} not allowed (allowed: {', '.join(SPRING_MODELS)})")
        if self.assembly not in ASSEMBLIES:
            raise ModelError(f"--assembly {self.assembly} not allowed (allowed: {', '.join(ASSEMBLIES)})")
        if not self.output_rate > 0:        # NaN too: round(NaN) below would raise a bare ValueError
            raise ModelError(f"--output-rate: {self.output_rate:g} Hz not allowed (allowed: > 0)")
        ratio = 1.0 / (self.dt * self.output_rate)
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ModelError(f"output rate {self.output_rate:g} Hz must divide 1/dt = {1 / self.dt:g} Hz")
        if self.output_rate < 2.5 * self.f_max:
            raise ModelError(f"output rate {self.output_rate:g} Hz too low for f_max {self.f_max:g} Hz "
                             f"(allowed: >= {2.5 * self.f_max:g} Hz)")


@dataclass
class RideResult:
    settings: RideSettings
    vehicle: Vehicle
    track: object
    t: np.ndarray                       # recorded times after the run-in [s]
    segment_forces: dict                # (axle 0..3, "inner"|"outer"|"pad") -> [n_t, n_seg] total [N]
    static_segment_forces: dict         # same keys -> [n_seg] static [N]
    contact_force: np.ndarray           # [n_t, 4] [N]
    static_contact_force: np.ndarray    # [4] [N]
    roughness_at_wheels: np.ndarray     # [n_t, 4] [m]
    wheel_displacement: np.ndarray      # [n_t, 4] dynamic [m]
    frame_displacement: np.ndarray      # [n_t, 2] bounce [m]
    arm_rotation: np.ndarray            # [n_t, 4] [rad]
    wall_time_s: float
    simulated_time_s: float
    info: dict = field(default_factory=dict)
    # (axle 0..3, "inner"|"outer") -> [n_t, n_seg] block-stop (coil contact) force [N], only where
    # a stop closed; the wire's own force stays in segment_forces (closed coils carry the rest)
    coil_contact_force: dict = field(default_factory=dict)

    @property
    def fs(self) -> float:
        return self.settings.output_rate


def build_ride(mbs, vehicle: Vehicle, track_model, settings: RideSettings, wheel_loads: np.ndarray,
               block_stop: bool = False):
    """Vehicle + Craig-Bampton track + 4 contacts in ``mbs`` (assembled on return); ``block_stop``:
    the chains' block stops (assembly/spring_chain.py)."""
    from metro_exudyn.assembly.track_modal import add_to_exudyn
    from metro_exudyn.parts.viscoelastic import default_maxwell_settings
    maxwell = default_maxwell_settings() if settings.damping == "maxwell" else None
    items = build_vehicle(mbs, vehicle, wheels_fixed=False, gravity=True, spring_model=settings.spring_model,
                          maxwell=maxwell, block_stop=block_stop)
    x_rail = track_model.centred(vehicle.wheel_x)
    cb = track_model.craig_bampton(x_rail)
    if maxwell is not None:
        cb = cb.maxwell_system(maxwell)
    track_node, rail_markers = add_to_exudyn(mbs, cb)
    contacts, symbolic = add_contacts(mbs, vehicle, rail_markers, items.wheel_markers, wheel_loads, settings.contact)
    mbs.Assemble()
    finish_point_maps(mbs, items)
    t0 = mbs.GetNodeODE2Index(track_node)
    n_track = cb.n_coordinates
    n = mbs.systemData.ODE2Size()
    rail_index = [t0 + j for j in range(len(rail_markers))]
    vehicle_index = [j for j in range(n) if not t0 <= j < t0 + n_track]
    record = np.array(vehicle_index + rail_index)
    return RideHandles(items, track_node, contacts, symbolic, rail_index, record, segment_maps(mbs, items), n_track)


def _wheel_roughness(profile: Callable, vehicle: Vehicle, settings: RideSettings, t: np.ndarray) -> np.ndarray:
    """Roughness under each wheel at times t, faded in over the first half of the run-in [m]."""
    x = np.asarray(vehicle.wheel_x)
    s = settings.speed * t[:, None] - (x[0] - x)[None, :]
    ramp_end = 0.5 * settings.run_in
    w = np.ones_like(t) if ramp_end <= 0 else np.where(t < ramp_end, 0.5 * (1 - np.cos(np.pi * np.clip(t / ramp_end, 0, 1))), 1.0)
    if hasattr(profile, "excitation_at"):     # roughness_scale is the random roughness's, not a polygon's or weld's
        return w[:, None] * (settings.roughness_scale * profile.profile(s) + profile.excitation_at(s))
    return settings.roughness_scale * w[:, None] * profile(s)


def _divergence_message(k: int, settings: RideSettings, r_steps, detail: str) -> str:
    t = k * settings.dt
    window = r_steps.values(k - 2, k + 2)
    if not np.all(np.isfinite(window)):
        cause = "the roughness is not finite there (NaN/inf in the profile)"
    elif np.max(np.abs(window)) > 0.01:
        cause = f"roughness of {np.max(np.abs(window)) * 1e3:.0f} mm under a wheel (impacts after loss of contact)"
    else:
        cause = "time step too large for the contact stiffness, or loss of contact with impact"
    return f"integration diverged at t = {t:.4f} s ({detail}); likely cause: {cause}"


BLOCK_STOPS = ("auto", "always", "never")
# a stopped run whose segments go further past block than this fraction of the block force is not
# kept (docs/spring.md#coils-that-clash-the-chains-block-stop: at rho_inf 0.9 a 62 s corrugation ride under crush load went
# 164 % past, with a 3.7 MN contact spike and 18 GPa at a gauge; at BLOCK_STOP_SPECTRAL_RADIUS 3.3 %)
STOP_OVERSHOOT_LIMIT = 0.1
BLOCK_STOP_NEWTON_TOLERANCE = 1e-5   # Newton relative tolerance of a ride with the block stops
                                     # (docs/spring.md#coils-that-clash-the-chains-block-stop: the default 2e-3 diverges at the first clash)
# generalised-alpha rho_inf of a ride with the block stops: a chain mass on a closed stop rings at
# 1-3 kHz (omega dt ~ 1-3, unresolved by the step), and at 0.9 that mode, pumped by the stops'
# opening and closing, grew into impacts 190-270 % of the block force past block within 4 s of the
# corrugation ride under crush load; 0.6 damps it (< 3 % over 62 s) and moves the AAR5 ride's
# segment and contact forces by < 0.03 % (docs/spring.md#coils-that-clash-the-chains-block-stop)
BLOCK_STOP_SPECTRAL_RADIUS = 0.6


def stopped_spectral_radius(settings: "RideSettings") -> float:
    """rho_inf of a ride with the chains' block stops (the integrator's and its record's)."""
    return min(settings.spectral_radius, BLOCK_STOP_SPECTRAL_RADIUS)


RECORDS = ("memory", "stream")   # stream: records to disk in chunks (solvers/ride_records.py)


def run_ride(vehicle: Vehicle, track_model, profile: Callable, settings: RideSettings,
             progress: Callable[[float], None] | None = None, block_stop: str = "auto",
             records: str = "memory") -> RideResult:
    """Integrate the coupled system; ``profile(s)`` gives the rail roughness [m] at distance s [m].

    Coils that clash (chain springs): ``block_stop`` "auto" integrates without the block stops and,
    if a chain segment's elastic compression reaches its block travel anywhere in the record,
    integrates again from the start with them (:mod:`metro_exudyn.assembly.spring_chain`): a stop
    that never closes exerts no force, so the first run is then exactly the stopped model's
    solution, and the stops' cost (~35-50 % integration CPU time with 64 stop connectors,
    docs/spring.md#coils-that-clash-the-chains-block-stop) is paid only where coils close.  "always": with the stops from the start;
    "never": the linear chain (coil contact detected in the record, not simulated).  Should the run
    with the stops diverge or go further past block than ``STOP_OVERSHOOT_LIMIT`` of the block force
    (an impact the stop and the 2e-4 s step do not resolve: docs/spring.md#coils-that-clash-the-chains-block-stop), "auto" returns the run without
    them, its contact detected, and says why (``info["block_stop"]["stopped_run_failed"]``).

    ``records`` "stream" (spring chains): the records go to disk in chunks while the ride runs and
    a :class:`~metro_exudyn.solvers.ride_records.StreamedRide` is returned (memory flat in the
    duration; the analysis reads the chunks back); "memory": a RideResult with the whole record."""
    if block_stop not in BLOCK_STOPS:
        raise ModelError(f"block_stop '{block_stop}' not allowed (allowed: {', '.join(BLOCK_STOPS)})")
    if records not in RECORDS or (records == "stream" and settings.spring_model != "chain"):
        raise ModelError(f"records '{records}' with spring model '{settings.spring_model}' not allowed "
                         f"(allowed: {', '.join(RECORDS)}; stream with the chain springs)")
    if settings.spring_model == "helix":
        return _run_helix(vehicle, track_model, profile, settings, progress, block_stop)
    with_stops = block_stop == "always" and settings.spring_model == "chain"
    res = _run_once(vehicle, track_model, profile, settings, progress, with_stops, records)
    closed = _block_reached(res)
    if block_stop == "auto" and closed and settings.spring_model == "chain":
        first = res
        try:
            res = _run_once(vehicle, track_model, profile, settings, progress, True, records)
            worst = stop_overshoot(res)
            if worst > STOP_OVERSHOOT_LIMIT:
                raise RuntimeError(f"the stopped run went {100 * worst:.0f} % of the block force past block "
                                   f"(limit {100 * STOP_OVERSHOOT_LIMIT:g} %: an impact the stop and the time step "
                                   "do not resolve)")
        except RuntimeError as e:   # the stopped run failed: keep the linear one, contact detected only
            first.info["block_stop"]["stopped_run_failed"] = str(e)
            return first
        res.info["block_stop"]["first_run_without_stops"] = {
            "wall_time_s": first.wall_time_s, "integration_cpu_time_s": first.info["integration_cpu_time_s"],
            "springs_reaching_block": sorted({name for (_, name) in closed})}
        res.wall_time_s += first.wall_time_s
    return res


def _run_helix(vehicle: Vehicle, track_model, profile: Callable, settings: RideSettings,
               progress: Callable[[float], None] | None, block_stop: str) -> RideResult:
    """:func:`run_ride` with the helices (coils that clash, assembly/helix_set.py): "auto" integrates
    the linear helices and, if active coils of any axle box close in the record, again from the start
    with a unilateral contact at the closing wire-point pairs (``closing_contact_spec``); "always":
    with contacts at the smallest static gaps; "never": the linear helix, contact detected.  Should
    the run with the contacts fail, "auto" keeps the linear one and says why."""
    from metro_exudyn.assembly.helix_set import closing_contact_spec, static_contact_spec
    spec = static_contact_spec(vehicle.spring_set) if block_stop == "always" else None
    res = _run_once(vehicle, track_model, profile, settings, progress, spec or False)
    if block_stop != "auto":
        return res
    info = res.info["helix"]
    spec = closing_contact_spec(info["min_gap"], info["items"].helices)
    if spec is None:
        return res
    first = res
    try:
        res = _run_once(vehicle, track_model, profile, settings, progress, spec)
    except RuntimeError as e:   # the run with the contacts failed: keep the linear one, contact detected only
        first.info["helix"]["contact_run_failed"] = str(e)
        return first
    res.info["helix"]["first_run_without_contact"] = {
        "wall_time_s": first.wall_time_s, "integration_cpu_time_s": first.info["integration_cpu_time_s"],
        "springs_closing": sorted(spec.pairs)}
    res.wall_time_s += first.wall_time_s
    return res


def stop_overshoot(res: "RideResult") -> float:
    """Largest elastic compression past block of any chain segment in a ride, as a fraction of its
    spring's block force k (L0 - n_t d) (the stop's penetration; 0 where none closed)."""
    from metro_exudyn.parts.spring import block_length, static_stiffness
    worst = 0.0
    for (_, name), margin in res.info["block_stop"]["min_margin_N"].items():
        s = res.vehicle.spring_set.spring(name)
        worst = max(worst, -margin / (static_stiffness(s) * (s.free_length - block_length(s))))
    return worst


def _block_reached(res: "RideResult") -> set:
    """(axle box, spring) keys whose chain reaches block anywhere in a ride without the stops (the
    elastic compression F_e / k_e of a segment >= its block travel n_e g); a ride with the stops:
    those whose stops closed."""
    if res.info["block_stop"]["simulated"]:
        return set(res.coil_contact_force)
    return {key for key, margin in res.info["block_stop"]["min_margin_N"].items() if margin <= 0.0}


def _run_once(vehicle: Vehicle, track_model, profile: Callable, settings: RideSettings,
              progress: Callable[[float], None] | None, block_stop: bool, records: str = "memory") -> RideResult:
    settings.validate()
    wheel_loads = static_loads(vehicle).wheel_load_N
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    # --- moving vehicle (ride_moving.py): discrete track, wheels at X_i(0) + v t -------------
    moving = settings.coupling == "moving"
    if moving:
        from metro_exudyn.solvers.ride_moving import build_moving_ride
        h = build_moving_ride(mbs, vehicle, track_model, settings, wheel_loads, block_stop=block_stop)
    else:
        h = build_ride(mbs, vehicle, track_model, settings, wheel_loads, block_stop=block_stop)

    n_steps = int(round(settings.duration / settings.dt))
    every = int(round(1.0 / (settings.dt * settings.output_rate)))
    n_rec = n_steps // every + 1
    t_rec = np.arange(n_rec) * every * settings.dt
    # roughness a block of steps at a time (a list over every step held ~400 MB at 450 s)
    r_steps = StepRoughness(lambda t: _wheel_roughness(profile, vehicle, settings, t), settings.dt, n_steps)
    names = [f"metro_exudyn_r{i}" for i in range(4)]
    if records == "stream":
        store = RecordStore(temporary_store_dir() / "records.h5", n_rec, len(h.record_index),
                            store_attrs(settings, h.record_index, every, n_rec))
    else:
        Q = np.empty((n_rec, len(h.record_index)))
        Qd = np.empty_like(Q)
    state = {"k": 0}
    clock = StepClock(settings.dt, every, n_rec, n_steps)
    start = [None, None]   # an off-grid step's start state: recorded coordinates, velocities
    report_every = max(1, n_steps // 100)

    # the pre-step runs once per step (~15 % of the integration's CPU time at one Newton iteration
    # per step): plain Python floats and bound methods, no numpy scalars in the loop
    r_block = [r_steps.lo, r_steps.hi, r_steps.rows]
    get_q, get_q_t = mbs.systemData.GetODE2Coordinates, mbs.systemData.GetODE2Coordinates_t
    set_variable = esym.variables.Set
    record_index = h.record_index

    def put(k_rec, q, q_t):
        if records == "stream":
            store.write(k_rec, q, q_t)
            return
        Q[k_rec] = q
        Qd[k_rec] = q_t

    def record(k_rec):
        put(k_rec, get_q()[record_index], get_q_t()[record_index])

    def rows_at(k):
        if not r_block[0] <= k < r_block[1]:
            r_block[2] = r_steps.load(k)
            r_block[0], r_block[1] = r_steps.lo, r_steps.hi
        return r_block[2][k - r_block[0]]

    def pre_step(mbs_, t):
        # t is the end of the coming step; the stored state is that of the last accepted step end.
        # Exudyn may reject and shrink steps (adaptiveStep: the stopped runs' clashes), off the dt
        # grid: StepClock says what to record and where the roughness lies (solvers/step_clock.py)
        rec, keep_start, k, w = clock.step(t)
        if rec is not None:
            if rec[1] is None:
                record(rec[0])
            else:                              # a record time inside an off-grid step
                q, q_t = get_q()[record_index], get_q_t()[record_index]
                put(rec[0], start[0] + rec[1] * (q - start[0]), start[1] + rec[1] * (q_t - start[1]))
        if keep_start:
            start[0], start[1] = get_q()[record_index], get_q_t()[record_index]
        if w == 0.0:
            for nm, r in zip(names, rows_at(k)):
                set_variable(nm, r)
        else:                                  # between steps k and k + 1
            for nm, r0, r1 in zip(names, rows_at(k), rows_at(min(k + 1, n_steps))):
                set_variable(nm, r0 + w * (r1 - r0))
        if progress is not None and k % report_every == 0:
            progress(t / settings.duration)
        if moving:
            h.coupling.update(mbs_, t)         # moving: track terms that follow X(t) (ride_moving.py)
        state["k"] = k
        return True

    for nm in names:
        esym.variables.Set(nm, 0.0)
    ss = quiet_settings()
    ss.staticSolver.newton.relativeTolerance = 1e-10
    settle_preload(mbs, h.items, ss)         # static equilibrium at the design geometry
    seg_static = h.maps.static_forces(mbs)     # Exudyn's own connector forces in that state
    if moving:
        h.coupling.start(mbs)                  # statics at X_i(0); from t = 0 the wheels travel
    matrix = to_matrix(mbs) if settings.assembly == "matrix" else None   # same statics, one linear object
    mbs.SetPreStepUserFunction(pre_step)
    ss.timeIntegration.automaticStepSize = False   # fixed steps: the pre-step indexes them
    ss.timeIntegration.endTime = settings.duration
    ss.timeIntegration.numberOfSteps = n_steps
    ss.timeIntegration.newton.useModifiedNewton = True
    ss.timeIntegration.newton.relativeTolerance = settings.newton_relative_tolerance
    if block_stop:   # a closing stop is a kink: Newton must iterate it (at 2e-3 the step diverges)
        ss.timeIntegration.newton.relativeTolerance = min(settings.newton_relative_tolerance,
                                                          BLOCK_STOP_NEWTON_TOLERANCE)
    ss.timeIntegration.generalizedAlpha.spectralRadius = settings.spectral_radius
    if block_stop is True:   # the chains' stops (the helix's contacts pass their spec here)
        ss.timeIntegration.generalizedAlpha.spectralRadius = stopped_spectral_radius(settings)
    # moving: massless coupling rows make M singular; the static start has zero accelerations
    ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = not moving
    t_wall, t_cpu = time.perf_counter(), time.process_time()
    printing = exu.config.printToConsole
    exu.config.printToConsole = False          # Exudyn's own failure banner would pollute --json
    try:
        ok = mbs.SolveDynamic(ss)
    except Exception as e:  # Exudyn raises on Newton failure / non-finite values
        raise RuntimeError(_divergence_message(state["k"], settings, r_steps, str(e))) from None
    finally:
        exu.config.printToConsole = printing
    wall = time.perf_counter() - t_wall
    cpu = time.process_time() - t_cpu   # this process only: a speed measure that other jobs on the cores do not distort
    if ok is False:
        raise RuntimeError(_divergence_message(state["k"], settings, r_steps, "solver returned failure"))
    if n_steps % every == 0:
        record(n_rec - 1)   # the final state is never seen by a pre-step
    if records == "stream":
        return _streamed(store, vehicle, track_model, profile, settings, h, mbs, SC, t_rec, wheel_loads, wall,
                         seg_static, r_steps, every, integration_statistics(mbs, n_steps, cpu))
    if not np.all(np.isfinite(Q)):
        bad = int(np.argmax(~np.all(np.isfinite(Q), axis=1)))
        raise RuntimeError(_divergence_message(bad * every, settings, r_steps, "non-finite coordinates"))
    res = _postprocess(vehicle, track_model, profile, settings, h, mbs, Q, Qd, t_rec, wheel_loads, wall,
                       seg_static)
    res.info.update(integration_statistics(mbs, n_steps, cpu))
    res.info["assembly"] = {"kind": settings.assembly, **({} if matrix is None else matrix.record())}
    return res


def _streamed(store, vehicle, track_model, profile, settings, h, mbs, SC, t_rec, wheel_loads, wall, seg_static,
              r_steps, every, stats) -> StreamedRide:
    """The streamed ride's result: its records checked as the in-memory ride checks them, its
    block-stop record over every chunk (margins, closed samples, largest stop forces)."""
    store.close_writing()
    if not store.all_finite:
        raise RuntimeError(_divergence_message(store.first_non_finite * every, settings, r_steps,
                                               "non-finite coordinates"))
    q_static = store.row(0)
    k0 = int(np.searchsorted(t_rec, settings.run_in - 1e-12))

    def post(a, b):
        Q, Qd = store.read(a, b)
        return _postprocess(vehicle, track_model, profile, settings, h, mbs, Q, Qd, t_rec[a:b], wheel_loads,
                            wall, seg_static, q_static=q_static)

    first = post(k0, min(k0 + 2, store.n_rows))
    res = StreamedRide(store, post, k0, first, keep_alive=(SC, mbs))
    res.info.update(stats)
    margins, closed, force_max, spring_closed = {}, set(), {}, {}
    for c in res.chunks():
        rec = c.info["block_stop"]
        for key, m in rec["min_margin_N"].items():
            margins[key] = min(margins.get(key, np.inf), m)
        closed |= set(rec["closed"])
        for name in {k[1] for k in rec["min_margin_N"]}:    # samples with a segment of any axle box at block
            shut = [rec["closed"][k] for k in rec["closed"] if k[1] == name]
            spring_closed[name] = spring_closed.get(name, 0) + (int(np.count_nonzero(np.any(shut, axis=0))) if shut else 0)
        for key, F in c.coil_contact_force.items():
            force_max[key] = max(force_max.get(key, 0.0), float(F.max()))
    res.info["block_stop"] = {**first.info["block_stop"], "min_margin_N": margins,
                              "closed": {k: True for k in closed}, "closed_samples": spring_closed,
                              "n_samples": res.n_samples}
    res.coil_contact_force = force_max
    return res


def integration_statistics(mbs, n_steps: int, cpu_time_s: float) -> dict:
    """CPU time of the integration and the Newton statistics of the solver Exudyn stored in ``mbs.sys``."""
    iterations = mbs.sys["dynamicSolver"].it
    return {"integration_cpu_time_s": cpu_time_s, "time_steps": n_steps,
            "newton_iterations_per_step": iterations.newtonStepsCount / max(n_steps, 1),
            "jacobian_updates": int(iterations.newtonJacobiCount)}


def _postprocess(vehicle, track_model, profile, settings, h: RideHandles, mbs, Q, Qd, t_rec, wheel_loads,
                 wall, seg_static, q_static=None) -> RideResult:
    """RideResult of the records Q, Qd at t_rec after the run-in; ``q_static``: the static state
    when Q does not start with it (a chunk of a streamed ride)."""
    n_full = mbs.systemData.ODE2Size()
    k0 = int(np.searchsorted(t_rec, settings.run_in - 1e-12))   # records after the run-in: views, no copies
    # work on the recorded coordinates only (full-width copies cost ~4x the memory on long rides)
    column = np.full(n_full, -1)
    column[h.record_index] = np.arange(len(h.record_index))
    q_static = Q[0] if q_static is None else q_static
    dQ = Q[k0:] - q_static[None, :]
    maps = h.maps.on_columns(h.record_index)
    # total force = static connector force + linear map of the motion about the static state
    seg = {k: seg_static[k][None, :] + maps.forces(k, dQ, Qd[k0:]) for k in maps.rows}
    stops = _block_stop_forces(h.items, maps, seg_static, dQ, Qd[k0:])
    if stops["record"]["simulated"]:
        stops["record"]["spectral_radius"] = stopped_spectral_radius(settings)
    t = t_rec[k0:]
    r = _wheel_roughness(profile, vehicle, settings, t)
    wheel_idx = column[h.items.wheel_coordinate_indices(mbs)]
    rail_idx = column[h.rail_index]
    frames = column[[mbs.GetNodeODE2Index(n) + 1 for n in h.items.frame_nodes]]
    arms = column[[mbs.GetNodeODE2Index(n) + 2 for n in h.items.arm_nodes]]
    if np.any(np.concatenate([wheel_idx, rail_idx, frames, arms]) < 0):
        raise RuntimeError("a wheel, rail, frame or arm coordinate is not recorded")
    u = Q[k0:, wheel_idx] - Q[k0:, rail_idx]
    d0 = np.array([static_compression(vehicle.hertz_constant, w) for w in wheel_loads])
    delta = r - u + d0[None, :]
    if settings.contact == "hertz":
        P = hertz_force(vehicle.hertz_constant, delta)
    else:
        P = np.array([linear_stiffness(vehicle.hertz_constant, w) for w in wheel_loads])[None, :] * delta
    u0 = q_static[wheel_idx] - q_static[rail_idx]
    P0 = hertz_force(vehicle.hertz_constant, d0 - u0)
    info = {"ode2_coordinates": n_full, "track_coordinates": h.n_track,
            "damping": settings.damping, "block_stop": stops["record"],
            **({"maxwell": maxwell_record(vehicle, track_model)} if settings.damping == "maxwell" else {})}
    if settings.spring_model == "helix":   # reduced helix coordinates of axle box 1 (analysis/helix_ride.py)
        from metro_exudyn.assembly.helix_set import min_gaps
        ssi = h.items.spring_sets[0]
        info["helix"] = {"items": ssi, **{name: {"q_static": q_static[column[ssi.coordinate_indices(mbs, name)]],
                                                 "dq": dQ[:, column[ssi.coordinate_indices(mbs, name)]],
                                                 # velocities for the contact's damping force
                                                 **({"dq_t": Qd[k0:, column[ssi.coordinate_indices(mbs, name)]]}
                                                    if ssi.helices[name].contact is not None else {})}
                                          for name in ssi.helices},
                         # every axle box's smallest gap per wire-point pair (coils that clash: run_ride)
                         "min_gap": {(a, name): min_gaps(hs, q_static[column[s.coordinate_indices(mbs, name)]],
                                                         dQ[:, column[s.coordinate_indices(mbs, name)]])
                                     for a, s in enumerate(h.items.spring_sets) for name, hs in s.helices.items()}}
    return RideResult(
        settings=settings, vehicle=vehicle, track=track_model, t=t,
        segment_forces=seg, static_segment_forces=seg_static, coil_contact_force=stops["forces"],
        contact_force=P, static_contact_force=np.asarray(P0),
        roughness_at_wheels=r, wheel_displacement=dQ[:, wheel_idx],
        frame_displacement=dQ[:, frames], arm_rotation=dQ[:, arms],
        wall_time_s=wall, simulated_time_s=settings.duration, info=info,
    )



def _block_stop_forces(items, maps, seg_static: dict, dQ: np.ndarray, dQd: np.ndarray) -> dict:
    """Per chain the elastic compression x_e = F_e,static / k_e + R_e dq of every segment against its
    block travel s_e = n_e g: the smallest margin k_e (s_e - x_e) over the record [N] (the same for
    every segment at the spring's block force k n g; negative: closed), the samples with a segment
    at block, and, where the stops
    were in the integration, their force while closed (their own law, spring_chain.stop_law, from the
    recorded coordinates and velocities)."""
    from metro_exudyn.assembly.spring_chain import stop_force
    from metro_exudyn.parts.spring import chain_layout, gap_per_active_coil
    simulated = any(getattr(s, "stop_objects", None) for s in items.spring_sets)
    margins, forces, closed = {}, {}, {}
    ratio = None
    for key in maps.rows:
        a, name = key
        if name == "pad":
            continue
        ssi = items.spring_sets[a]
        spring = ssi.spring_set.spring(name)
        travel = chain_layout(spring).segment_coils * gap_per_active_coil(spring)
        k = maps.stiffness[key]
        x = seg_static[key][None, :] / k + maps.forces(key, dQ) / k
        over = x - travel[None, :]
        margins[key] = float(-(over * k[None, :]).max())    # force margin k_e (s_e - x_e) [N]
        if margins[key] < 0.0:
            closed[key] = np.any(over > 0.0, axis=1)     # samples with a segment at block
        if simulated and margins[key] < 0.0:
            kc, cc = ssi.stop_stiffness[name], ssi.stop_damping[name]
            ratio = float(kc[0] / k[0])
            rate = dQd @ maps.rows[key].T
            forces[key] = stop_force(over, rate, kc[None, :], cc[None, :])
    if simulated and ratio is None:
        s0 = next(s for s in items.spring_sets if getattr(s, "stop_objects", None))
        n0 = next(iter(s0.stop_stiffness))
        ratio = float(s0.stop_stiffness[n0][0] / s0.segment_stiffness[n0][0])
    return {"forces": forces, "record": {"simulated": simulated, "penalty_stiffness_ratio": ratio,
                                         "min_margin_N": margins, "closed": closed}}


def maxwell_record(vehicle: Vehicle, track_model) -> dict:
    """The Maxwell element's parameters and the fitted series of every loss factor the ride uses."""
    from metro_exudyn.parts.viscoelastic import default_maxwell_settings
    ms = default_maxwell_settings()
    t = getattr(track_model, "track", None)
    etas = {"pad": vehicle.spring_set.pad.loss_factor, "bush": vehicle.bush_loss_factor}
    if t is not None:
        etas["fastener"] = t.fastener.loss_factor
        if t.two_layer:
            etas["boot"] = t.boot.loss_factor
    return {"settings": ms, "series": {k: ms.series(eta) for k, eta in etas.items()}}


def roughness_profile(roughness, vehicle: Vehicle, settings: RideSettings):
    """The profile the wheels run over: a seeded realisation of a spectrum (AAR class, corrugation,
    spectrum CSV) over the default wavelength band of the speed, or a measured profile CSV.
    Returns (profile, spec or None, band or None)."""
    from metro_exudyn.parts.roughness import RoughnessProfile, default_band, load_profile_csv, open_roughness, realise_profile
    src = open_roughness(roughness)
    spread = max(vehicle.wheel_x) - min(vehicle.wheel_x)
    s_lo, s_hi = -spread - 1.0, settings.speed * settings.duration + 1.0
    if isinstance(src, RoughnessProfile):
        prof = load_profile_csv(roughness, speed_m_s=settings.speed, f_max_Hz=settings.f_max)
        if prof.x_max - prof.x_min < s_hi - s_lo:
            raise ModelError(f"{roughness}: profile covers {prof.x_max - prof.x_min:g} m but the ride needs "
                             f"{s_hi - s_lo:g} m (speed x duration + wheel spread)")
        shifted = RoughnessProfile(prof.x - prof.x_min + s_lo, prof.z, periodic=False, source=str(roughness))
        return shifted, None, None
    band = default_band(settings.speed)
    # cubic: linear interpolation leaves images near v/dx that the stiff contact picks up (compare.py)
    prof = realise_profile(src, s_hi - s_lo + band.max_m, settings.seed, band, kind="cubic")
    return prof, src, band


def simulate(track="slab60", roughness="aar5", vehicle="metro_b", settings: RideSettings | None = None,
             progress=None, records: str = "memory", excitation=None) -> RideResult:
    """Load the named (or file) models, realise the roughness and run the ride.  ``track`` and
    ``vehicle`` may also be loaded models (e.g. with ``--set`` overrides applied); ``excitation``:
    wheel out-of-roundness and welds on top of the roughness (parts/roughness/excitations.py)."""
    from metro_exudyn.assembly.track_modal import ModalTrack
    from metro_exudyn.parts.track import Track, load_track
    from metro_exudyn.parts.vehicle import load_vehicle
    settings = settings or RideSettings()
    settings.validate()
    v = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
    t = track if isinstance(track, Track) else load_track(track)
    profile, spec, band = roughness_profile(roughness, v, settings)
    if excitation:
        from metro_exudyn.parts.roughness.excitations import excite
        profile, excitation = excite(profile, excitation, v.wheel_x, v.wheel_radius, settings.speed,
                                     settings.run_in, settings.dt)
    if settings.coupling == "moving":   # ring rail on point supports, moving frame (ride_moving.py)
        from metro_exudyn.assembly.ring_track import moving_model
        model = moving_model(t)
    else:
        model = ModalTrack.from_track(t)
    res = run_ride(v, model, profile, settings, progress, records=records)
    res.info.update({"track": t, "roughness": str(roughness), "roughness_band_m": band,
                     "roughness_spec": spec, "profile": profile})
    if excitation:
        res.info["excitation"] = excitation.record(settings.speed, v.wheel_radius)
    if settings.coupling == "moving":
        from metro_exudyn.solvers.ride_moving import moving_info
        res.info["moving"] = moving_info(model, settings)
    return res
