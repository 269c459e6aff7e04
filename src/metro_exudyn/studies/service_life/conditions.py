"""The distinct running conditions of a duty cycle as sweep cases, and the worker that runs one.

A condition is (track, speed, roughness, load case); every exposure of the duty cycle
(:meth:`metro_exudyn.parts.duty.DutyCycle.exposures`) maps onto one, so a condition met on several
sections runs once.  Each becomes a :class:`metro_exudyn.studies.sweep.Case` (one per seed in the
time domain) whose parameters are the track, the speed and the loaded car-body mass and pitch
inertia (:func:`metro_exudyn.parts.duty.loaded_vehicle`), applied by the sweep's own
:func:`~metro_exudyn.studies.sweep.case_models`; its id (a hash of parameters and settings) keys
the resume store, so a rerun skips every condition already finished.

The worker returns, per 1.2-coil position (paper §4.1: four axle boxes, both springs, both ends),
the static (preload) stress and the damage per km: rainflow (ASTM E1049-85) + Goodman + Miner of
the total-stress history and Dirlik over its Welch PSD in the time domain, Dirlik over the
frequency model's stress PSD in the frequency domain (:mod:`metro_exudyn.analysis.fatigue`), both
on the S-N curve at the survival probability its file states (another P_s scales every life by one
factor, :func:`metro_exudyn.parts.materials.survival_life_factor`, applied once in assess).

Spring model (``SweepSettings.spring_model``, part of every case id): the chain calibrated against
the drawing's helix (default), or in the frequency domain the reduced helix (:func:`_helix_frequency_positions`:
the corrected shear at the inner fibre from the helix's section forces at the 16 positions, its static
value from the helix vehicle's statics, Dirlik damage; the wire damage of every element mid-point of
every axle box for the line's critical position).  The validity guards (deflection, solid and yield
stress, touching coils, contact) of a helix condition are the same drawing's chain's, computed in
the same worker and marked so (``guards_spring_model``): the helix's own deflection and coil-contact
measures are not implemented.  The time domain with the helix is refused (:func:`check_spring_model`
in assess): the helix ride records the wire of axle box 1 only, and the line needs all four.

Wheels (the duty file's ``excitation``, ``SweepSettings.excitation``, in every case id with its file's
SHA-256 only when given): the time domain excites each ride with it as ``ride`` does
(:func:`metro_exudyn.parts.roughness.excitations.excite`: welds placed, the time step checked); the
frequency domain adds its polygon lines to the roughness PSD (:func:`_roughness_psd`, the
approximations in :mod:`metro_exudyn.parts.roughness.excitations`: a line taken as Gaussian in Dirlik,
conservative by up to Gamma(1 + m / 2); wheel phases tied to the wheel spacing) and refuses the
time-domain-only parts (welds, polygons on some wheels, measured radius deviations) in
:func:`condition_cases`, one line naming the duty file's key.
"""
from __future__ import annotations

import math
import threading
import time

import numpy as np

from metro_exudyn.analysis.critical_position import chain_frequency_wire_damage, chain_ride_wire_damage
from metro_exudyn.analysis.trust import closed_samples, spring_extremes_frequency, spring_extremes_time
from metro_exudyn.model.bands import RMS_BAND_HZ
from metro_exudyn.model.config import ModelError
from metro_exudyn.model.units import KMH
from metro_exudyn.parts.duty import DutyCycle, loaded_vehicle
from metro_exudyn.parts.materials import DEFAULT_SN_CURVE, sn_curve_identity
from metro_exudyn.parts.spring import SPRING_NAMES
from metro_exudyn.studies.sweep import Case, SweepSettings, case_models
from metro_exudyn.studies.sweep.case import base_vehicle
from metro_exudyn.studies.sweep.grid import FREQUENCY_GRID_HZ

SENSOR_COILS = 1.2                 # paper §4.1: stress positions 1.2 coils from each end
PSD_SEGMENT_S = 2.0                # Welch segment, as the ride summary and the fatigue command
RESIDUE = "half"                   # ASTM E1049-85 residue as half cycles, as the fatigue command
_LOCK = threading.Lock()           # exudyn.symbolic variables are process-global: one ride at a time


def condition_key(track: str, speed_m_s: float, roughness: str, load_case: str) -> tuple:
    """(track, speed [km/h] rounded to 1e-6, roughness, load case): equal conditions, equal keys."""
    return (track, round(speed_m_s / KMH, 6), roughness, load_case)


def condition_cases(duty: DutyCycle, settings: SweepSettings, seeds: int,
                    sn_curve: str | None = None) -> dict[tuple, list[Case]]:
    """Every distinct condition of the duty cycle -> its cases (one per seed; one in the frequency domain).

    ``sn_curve`` (a name under models/materials/ or a path; None: the default) is the curve the worker
    damages with; it and the SHA-256 of its file are case parameters, so a resume store never gives
    the runs of one curve (or of an edited file) to another."""
    if seeds < 1:
        raise ModelError(f"--seeds {seeds}: not allowed (allowed: >= 1)")
    sn_curve = DEFAULT_SN_CURVE if sn_curve is None else str(sn_curve)
    curve = sn_curve_identity(sn_curve)
    vehicle = base_vehicle(duty.vehicle)
    excitation = None
    if duty.excitation is not None:
        from metro_exudyn.parts.roughness.excitation_input import load_excitation
        try:                                  # load_duty checked it; a replaced DutyCycle may not be
            excitation = load_excitation(duty.excitation)
        except ModelError as e:
            raise ModelError(f"{duty.source}: excitation: {e}") from None
    out: dict[tuple, list[Case]] = {}
    for e in duty.exposures():
        key = condition_key(e.track, e.speed_m_s, e.roughness, e.load_case)
        if key in out:
            continue
        if excitation is not None:
            _check_excitation(duty, excitation, settings, e.speed_m_s, vehicle.wheel_radius)
        v = loaded_vehicle(vehicle, duty.load_case(e.load_case))
        params = (("track", e.track), ("speed", key[1]), ("vehicle.car_body_mass", v.car_body_mass),
                  ("vehicle.car_body_pitch_inertia", v.car_body_pitch_inertia))
        params += (("sn_curve", sn_curve), ("sn_curve_sha256", curve["sha256"]))
        s = SweepSettings(domain=settings.domain, roughness=e.roughness, vehicle=duty.vehicle, track=None,
                          speed_km_per_h=None, duration=settings.duration, run_in=settings.run_in,
                          dt=settings.dt, contact=settings.contact, damping=settings.damping,
                          spring_model=settings.spring_model, spring_set=settings.spring_set,
                          excitation=duty.excitation)
        if settings.domain == "time":
            out[key] = [Case(params + (("seed", k),), s) for k in range(1, seeds + 1)]
        else:
            out[key] = [Case(params, s)]
    return out


def _check_excitation(duty: DutyCycle, excitation, settings: SweepSettings, speed_m_s: float, radius_m: float) -> None:
    """The duty file's excitation at one condition's speed, before any case runs: in the frequency
    domain no time-domain-only part and every polygon line on the grid; in the time domain every
    polygon period and weld resolved by the time step (as the ride checks).  One line naming the key."""
    where = f"{duty.source}: excitation"
    try:
        if settings.domain == "frequency":
            try:
                lines = excitation.frequency_lines(speed_m_s, radius_m)
            except ModelError as e:
                raise ModelError(f"{duty.excitation}: {e}") from None
            from metro_exudyn.parts.roughness.excitations import psd_with_lines
            psd_with_lines(FREQUENCY_GRID_HZ, np.zeros(FREQUENCY_GRID_HZ.shape), lines)
        else:
            excitation.resolved(speed_m_s, settings.run_in).check(speed_m_s, settings.dt, radius_m)
    except ModelError as e:
        raise ModelError(f"{where}: {e}") from None


def _roughness_psd(case: Case, vehicle, f, v: float) -> np.ndarray:
    """The roughness PSD every wheel sees on the grid f at speed v, with the excitation's polygon lines
    (:func:`metro_exudyn.parts.roughness.excitations.psd_with_lines`) when the case has one."""
    from metro_exudyn.parts.roughness import default_band, open_spectrum
    Sz = open_spectrum(case.settings.roughness, "--domain frequency").psd_frequency(f, v, default_band(v))
    if case.settings.excitation is None:
        return Sz
    from metro_exudyn.parts.roughness.excitation_input import load_excitation
    from metro_exudyn.parts.roughness.excitations import psd_with_lines
    try:
        lines = load_excitation(case.settings.excitation).frequency_lines(v, vehicle.wheel_radius)
    except ModelError as e:
        raise ModelError(f"excitation {case.settings.excitation}: {e}") from None
    return psd_with_lines(f, Sz, lines)


def _positions(vehicle):
    from metro_exudyn.analysis.records import coils_from_bottom
    for a in range(4):
        for spring in SPRING_NAMES:
            for end in ("bottom", "top"):
                total = vehicle.spring_set.spring(spring).total_coils
                yield a, spring, end, coils_from_bottom(total, end, SENSOR_COILS)


def _time_positions(case: Case, vehicle, track, sn) -> tuple[list[dict], dict]:
    from metro_exudyn.analysis import fatigue as fa
    from metro_exudyn.analysis.records import dynamic_rms
    from metro_exudyn.analysis.ride_summary import sensor_stress
    from metro_exudyn.assembly.track_modal import ModalTrack
    from metro_exudyn.solvers.ride import roughness_profile, run_ride
    rs = case.settings.ride_settings(case.speed_km_per_h * KMH, case.seed)
    rs.validate()
    profile, _, _ = roughness_profile(case.settings.roughness, vehicle, rs)
    if case.settings.excitation is not None:     # as simulate(excitation=): welds placed, the time step checked
        from metro_exudyn.parts.roughness.excitation_input import load_excitation
        from metro_exudyn.parts.roughness.excitations import excite
        profile, _ = excite(profile, load_excitation(case.settings.excitation), vehicle.wheel_x, vehicle.wheel_radius,
                            rs.speed, rs.run_in, rs.dt)
    with _LOCK:
        res = run_ride(vehicle, ModalTrack.from_track(track), profile, rs)
    out = []
    for a, spring, end, _ in _positions(vehicle):
        x, static = sensor_stress(res, a, spring, end, SENSOR_COILS)
        name = f"stress_axle{a + 1}_{spring}_{end}_Pa"
        curve = sn.for_wire(vehicle.spring_set.spring(spring).wire_diameter)
        T = len(x) / res.fs
        km = rs.speed * T / 1000.0
        f, p = fa.stress_psd(x, res.fs, PSD_SEGMENT_S, name)   # Goodman mean: the static solution's stress
        out.append({"axle_box": a + 1, "spring": spring, "end": end, "static_MPa": static / 1e6,
                    "rms_dynamic_MPa": float(dynamic_rms(x - static, res.fs, PSD_SEGMENT_S)) / 1e6,
                    "damage_per_km_rainflow": fa.history_damage(x, curve, RESIDUE, name=name) / km,
                    "damage_per_km_dirlik": fa.spectral_damage(f, p, T, static, curve, "dirlik") / km})
    fc = res.contact_force
    extra = {"contact_loss_fraction": float(np.mean(fc <= 0.0)), "min_contact_force_kN": float(fc.min()) / 1e3,
             "contact_loss_fraction_worst_wheel": float(np.max(np.mean(fc <= 0.0, axis=0))),
             "extremes": {sp: spring_extremes_time(vehicle.spring_set.spring(sp), [res.segment_forces[(a, sp)] for a in range(4)],
                                                   closed_samples(res, sp))
                          for sp in SPRING_NAMES},
             "static_contact_force_kN": float(np.mean(res.static_contact_force)) / 1e3,
             "analysed_s": float(len(res.t) / res.fs), "integration_wall_time_s": res.wall_time_s,
             "wire_damage": chain_ride_wire_damage(res, sn, residue=RESIDUE),   # every chain segment: the critical position
             # coils that clash: simulated (the block stops in the ride) or detected only (its stopped run failed)
             "coil_contact_simulated": bool(res.info["block_stop"]["simulated"]),
             "stopped_run_failed": res.info["block_stop"].get("stopped_run_failed")}
    return out, extra


def _frequency_positions(case: Case, vehicle, track, sn) -> tuple[list[dict], dict]:
    from metro_exudyn.analysis import fatigue as fa
    from metro_exudyn.analysis.spectra import rms_from_psd
    from metro_exudyn.parts.spring import chain_layout, stress_at
    from metro_exudyn.solvers.frequency import FrequencyModel, stress_transfer
    from metro_exudyn.solvers.vehicle_response import static_loads
    v = case.speed_km_per_h * KMH
    f = FREQUENCY_GRID_HZ
    model = FrequencyModel.build(vehicle, track)
    resp = model.respond(f, v, case.settings.damping)
    Sz = _roughness_psd(case, vehicle, f, v)
    seg = static_loads(vehicle).segment_forces
    km_s = 1000.0 / v           # the damage of one km's running time
    out = []
    for a, spring, end, pos in _positions(vehicle):
        static = float(stress_at(chain_layout(vehicle.spring_set.spring(spring)), seg[(a, spring)], pos))
        S = np.abs(stress_transfer(vehicle, resp, a, spring, pos)) ** 2 * Sz
        out.append({"axle_box": a + 1, "spring": spring, "end": end, "static_MPa": static / 1e6,
                    "rms_dynamic_MPa": float(rms_from_psd(f, S, *RMS_BAND_HZ)) / 1e6,
                    "damage_per_km_dirlik": fa.spectral_damage(f, S, km_s, static,
                                                               sn.for_wire(vehicle.spring_set.spring(spring).wire_diameter),
                                                               "dirlik")})
    extremes = {sp: spring_extremes_frequency(vehicle.spring_set.spring(sp), f, [resp.segment_force[(a, sp)] for a in range(4)],
                                              [seg[(a, sp)] for a in range(4)], Sz) for sp in SPRING_NAMES}
    P = resp.contact_force
    # the Gaussian contact-loss probability needs the whole process: the full-grid standard deviation
    std_P = max(float(rms_from_psd(f, np.abs(P[:, w]) ** 2 * Sz, f[0], f[-1])) for w in range(4))
    extra = {"static_contact_force_kN": float(np.mean(model.wheel_loads)) / 1e3,
             "max_std_full_grid_contact_force_kN": std_P / 1e3,
             # Gaussian contact force: probability of tension (the linear model cannot open)
             "contact_loss_fraction": float(0.5 * math.erfc(float(np.min(model.wheel_loads)) / std_P / math.sqrt(2))),
             "extremes": extremes, "wire_damage": chain_frequency_wire_damage(vehicle, resp, Sz, sn)}
    return out, extra


def _helix_frequency_positions(case: Case, vehicle, track, sn) -> tuple[list[dict], dict]:
    """The frequency-domain positions with the reduced helices: inner-fibre corrected shear at 1.2
    coils of every axle box, spring and end (static from the helix vehicle's statics), Dirlik damage;
    the wire damage at every element mid-point (inner fibre) of every axle box; the guards and the
    contact from the chain model of the same drawing (module docstring)."""
    from metro_exudyn.analysis import critical_position as cp
    from metro_exudyn.analysis import fatigue as fa
    from metro_exudyn.analysis import helix_frequency
    from metro_exudyn.analysis.frequency_records import sensor_stress_psd
    from metro_exudyn.analysis.records import ANALYSIS_BAND_HZ, coils_from_bottom
    from metro_exudyn.analysis.spectra import integrate_psd, rms_from_psd
    from metro_exudyn.solvers.frequency import FrequencyModel
    from metro_exudyn.solvers.vehicle_response import helix_static_state
    v = case.speed_km_per_h * KMH
    f = FREQUENCY_GRID_HZ
    model = FrequencyModel.build(vehicle, track, "helix")
    resp = model.respond(f, v, case.settings.damping)
    Sz = _roughness_psd(case, vehicle, f, v)
    static = helix_static_state(vehicle)
    km_s = 1000.0 / v
    out = []
    for a in range(4):
        for spring in SPRING_NAMES:
            state = static[(a, spring)]
            total = helix_frequency.total_coils(state[1])
            curve = sn.for_wire(vehicle.spring_set.spring(spring).wire_diameter)
            for end in ("bottom", "top"):
                st = helix_frequency.static_stress(state, coils_from_bottom(total, end, SENSOR_COILS))
                S = sensor_stress_psd(vehicle, resp, Sz, a, spring, end)
                out.append({"axle_box": a + 1, "spring": spring, "end": end, "static_MPa": st / 1e6,
                            "rms_dynamic_MPa": float(rms_from_psd(f, S, f[0], f[-1])) / 1e6,
                            "damage_per_km_dirlik": fa.spectral_damage(f, S, km_s, st, curve, "dirlik")})
    wire = {}
    for spring in SPRING_NAMES:
        dmg, rms, st_all = [], [], []
        h = static[(0, spring)][1]
        curve = sn.for_wire(vehicle.spring_set.spring(spring).wire_diameter)
        for a in range(4):
            x_mid, H = helix_frequency.stress_transfer_along(resp, a, spring)
            dq, hh = static[(a, spring)]
            _, A = helix_frequency._maps(hh)
            st = np.abs(A @ dq)
            Sa = (np.abs(H) ** 2 * Sz[:, None]).T
            dmg.append(cp.dirlik_damage_per_km(f, Sa, st, curve, v, name=f"helix wire PSD, axle box {a + 1}, {spring}").tolist())
            rms.append(np.sqrt(integrate_psd(f, Sa, *ANALYSIS_BAND_HZ)).tolist())
            st_all.append(st.tolist())
        wire[spring] = {"coils_from_bottom": np.asarray(x_mid).tolist(), "total_coils": helix_frequency.total_coils(h),
                        "damage_per_km": dmg, "rms_dynamic_Pa": rms, "static_Pa": st_all}
    _, chain_extra = _frequency_positions(case, vehicle, track, sn)       # the guards: the same drawing's chain
    extra = {k: v for k, v in chain_extra.items() if k != "wire_damage"}     # contact and guard extremes
    extra.update(wire_damage=wire, guards_spring_model="chain (the same drawing's, the helix's own guards are not "
                                                        "implemented)")
    return out, extra


def run_condition(case: Case) -> dict:
    """Run one condition (one seed); the worker the executor calls.

    Parameters
    ----------
    case : Case
        From :func:`condition_cases`.

    Returns
    -------
    dict
        Plain JSON types: the condition, the spring-set load, per 1.2-coil position the static
        stress [MPa], rms dynamic stress [MPa] and damage per km (on the S-N curve, at its file's P_s), contact-loss
        fraction, per spring the extremes its validity guards compare
        (:func:`metro_exudyn.analysis.trust.spring_extremes_time` / ``_frequency``), wall time.
    """
    from metro_exudyn.model.record import to_jsonable
    from metro_exudyn.parts.materials import load_sn_curve
    from metro_exudyn.solvers.vehicle_response import static_loads
    t0 = time.perf_counter()
    vehicle, track = case_models(case)
    sn = load_sn_curve(case.get("sn_curve", DEFAULT_SN_CURVE))
    runner = (_time_positions if case.settings.domain == "time" else
              _helix_frequency_positions if case.settings.spring_model == "helix" else _frequency_positions)
    positions, extra = runner(case, vehicle, track, sn)
    # --spring: the file and its hash in the row (the other domain's twins must share the spring set)
    spring_file = {k: v for k, v in case.settings.spec().items()
                   if k in ("spring_set", "spring_set_sha256", "excitation", "excitation_sha256")}   # and the wheels
    row = {"case_id": case.case_id, "domain": case.settings.domain, "spring_model": case.settings.spring_model,
           "track": case.track_name,
           "speed_km_per_h": case.speed_km_per_h, "roughness": case.settings.roughness,
           "car_body_mass_kg": vehicle.car_body_mass,
           "sn_curve": case.get("sn_curve", DEFAULT_SN_CURVE), "sn_curve_sha256": case.get("sn_curve_sha256"),
           **spring_file,
           "seed": case.seed if case.settings.domain == "time" else None,
           "spring_set_load_N": float(np.mean(static_loads(vehicle).spring_set_load_N)),
           "positions": positions, **extra, "wall_time_s": time.perf_counter() - t0}
    return to_jsonable(row)
