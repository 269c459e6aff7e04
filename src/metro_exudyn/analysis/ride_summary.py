"""Ride results -> stress histories at the sensor positions, spectra and the summary records.

Indices: functions here take ``axle`` / ``wheel`` as 0-based array indices (0 = the leading axle
box or wheel); every output (records, file keys, figures, tables) numbers them 1-4, i.e. index + 1.
"""
from __future__ import annotations

import numpy as np

from metro_exudyn.analysis.records import (
    ENDS,
    PEAK_SEARCH_HZ,
    SENSOR_COILS,
    along_spring_record,
    coils_from_bottom,
    contact_record,
    dynamic_rms,
    stress_location_record,
)
from metro_exudyn.analysis.spectra import cross_psd, peak_frequency, psd
from metro_exudyn.analysis.spring_fit import spring_model_block
from metro_exudyn.model.bands import RMS_DEFINITION
from metro_exudyn.model.bands import WELCH_SEGMENT_S as PSD_SEGMENT_S  # 0.5 Hz resolution
from metro_exudyn.model.record import run_record
from metro_exudyn.parts.spring import SPRING_NAMES, chain_layout, stress_at
from metro_exudyn.solvers.ride import RideResult


def sensor_stress(res: RideResult, axle: int, spring: str, end: str, coils_from_end: float = SENSOR_COILS):
    """(total stress history [Pa], static stress [Pa]) at a wire position of one spring;
    ``axle`` 0-based (axle box ``axle + 1`` in the outputs)."""
    s = res.vehicle.spring_set.spring(spring)
    layout = chain_layout(s)
    pos = coils_from_bottom(s.total_coils, end, coils_from_end)
    total = stress_at(layout, res.segment_forces[(axle, spring)], pos)
    static = float(stress_at(layout, res.static_segment_forces[(axle, spring)], pos))
    return total, static


def segment_stress(res: RideResult, axle: int, spring: str) -> tuple[np.ndarray, np.ndarray]:
    """(coils from bottom per segment, total stress history [n_t, n_seg] [Pa]) of every element,
    in the chain's own order (top first); ``axle`` 0-based (axle box ``axle + 1`` in the outputs)."""
    layout = chain_layout(res.vehicle.spring_set.spring(spring))
    return layout.segment_coils_from_bottom, layout.stress_per_force * res.segment_forces[(axle, spring)]


def segment_static_stress(res: RideResult, axle: int, spring: str) -> np.ndarray:
    """Static (preload) stress [Pa] of every element of one spring, the ride's static solution;
    elements in the order of :func:`segment_stress`."""
    layout = chain_layout(res.vehicle.spring_set.spring(spring))
    return np.asarray(layout.stress_per_force * res.static_segment_forces[(axle, spring)], dtype=float)


def contact_transfer(res: RideResult, wheel: int, segment_s: float = PSD_SEGMENT_S) -> np.ndarray:
    """H1 estimate S_rP / S_rr of the contact force per unit roughness under a wheel [N/m]: its peak
    is the coupled wheel-track (P2) resonance, free of the roughness spectrum's f^-4 tilt."""
    r = res.roughness_at_wheels[:, wheel]
    P = res.contact_force[:, wheel]
    _, s_rp = cross_psd(r, P, res.fs, segment_s=segment_s)
    s_rr = psd(r, res.fs, segment_s=segment_s).S
    return s_rp / np.where(s_rr > 0, s_rr, np.inf)


def summarise(res: RideResult, segment_s: float = PSD_SEGMENT_S) -> dict:
    """The ride's summary records (stress_locations, contact, stress_along_spring) and the PSDs."""
    locations, spectra = [], {}
    for a in range(4):
        for spring in SPRING_NAMES:
            for end in ENDS:
                total, static = sensor_stress(res, a, spring, end)
                p = psd(total - static, res.fs, segment_s=segment_s)
                spectra[f"stress_axle{a + 1}_{spring}_{end}_Pa2_per_Hz"] = p.S
                locations.append(stress_location_record(a, spring, end, p.f, p.S, static_Pa=static,
                                                        dynamic_history_Pa=total - static))
    contact = []
    for w in range(4):
        P = res.contact_force[:, w]
        p = psd(P - res.static_contact_force[w], res.fs, segment_s=segment_s)
        spectra[f"contact_wheel{w + 1}_N2_per_Hz"] = p.S
        rec = contact_record(w, p.f, p.S, static_N=res.static_contact_force[w], history_N=P)
        h = contact_transfer(res, w, segment_s)
        rec["transfer_peak_frequency_Hz"] = peak_frequency(p.f, np.abs(h), *PEAK_SEARCH_HZ)
        contact.append(rec)
    along = {}
    for spring in SPRING_NAMES:
        pos, sig = segment_stress(res, 0, spring)
        along[spring] = along_spring_record(pos, dynamic_rms(sig, res.fs, segment_s))
    return {"stress_locations": locations, "contact": contact, "stress_along_spring": along,
            "psd": {"frequency_Hz": p.f, **spectra}, "welch": {"segment_s": segment_s,
                                                               "averages_equivalent": p.n_avg_equivalent}}


def ride_validity(res, coil_contact: dict | None = None, sn=None, extremes: dict | None = None) -> dict:
    """The validity guards of a chain ride {guard: {value, limit, ok}}, the same as assess's
    (:mod:`metro_exudyn.analysis.trust`): per spring the largest deflection against L0 - s_c - S_a,
    the uncorrected shear peak against EN 13906-1's solid-length stress, the corrected shear peak
    against the torsional yield and touching coils (over the four axle boxes), and the worst wheel's
    time off the rail against 5 %.  ``coil_contact`` ({spring: {time_fraction, ...}}, the simulated
    coil contact where the ride has it) replaces the uniform-gap estimate of touching coils.
    ``extremes``: the same quantities gathered chunk by chunk (a streamed ride,
    :mod:`metro_exudyn.analysis.ride_stream`): ``wheel_off_fraction`` and per spring what
    :func:`metro_exudyn.analysis.trust.spring_extremes_time` returns."""
    from metro_exudyn.analysis import trust
    from metro_exudyn.parts.materials import load_sn_curve
    sn = load_sn_curve() if sn is None else sn
    v = {"wheel_contact": trust.wheel_contact_guard(res.contact_force) if extremes is None
         else trust.guard(extremes["wheel_off_fraction"], trust.WHEEL_CONTACT_LIMIT)}
    for sp in SPRING_NAMES:
        spring = res.vehicle.spring_set.spring(sp)
        ex = (trust.spring_extremes_time(spring, [res.segment_forces[(a, sp)] for a in range(4)]) if extremes is None
              else dict(extremes[sp]))
        simulated = (coil_contact or {}).get(sp)
        if simulated is not None and simulated.get("time_fraction") is not None:
            ex["coil_contact_fraction"] = float(simulated["time_fraction"])
        g = trust.spring_guards(spring, ex, sn)
        key = f"coil_contact_{sp}"
        if g[key]["ok"] is not None:      # simulated, detected after the stopped run's fallback, or estimated
            g[key]["note"] = trust.coil_contact_note(coil_contact, sp)
        v.update(g)
    return v


def coil_contact_record(res) -> dict:
    """Coils that clash in a chain ride: per spring the largest block-stop (coil contact) force over
    every segment of every axle box [N], the fraction of the analysed time with a segment of any axle
    box at block, the smallest force margin to block over the record (block force less the largest
    elastic segment force, k_e (s_e - x_e) [N]; negative: closed), the axle boxes where coils closed
    and the block force k (L0 - n_t d); ``simulated``: the stops were in the integration
    (solvers/ride.py run_ride), so forces and stresses are those of the spring going solid, not an
    extrapolation of the linear chain.  A ride in which no coil closes needs no stop (its forces
    are zero); one that closes without them (``block_stop="never"``) has ``max_force_N`` None."""
    from metro_exudyn.parts.spring import block_length, static_stiffness
    rec = res.info.get("block_stop")
    if rec is None:
        return None
    out = {"simulated": bool(rec["simulated"]), "penalty_stiffness_ratio": rec["penalty_stiffness_ratio"],
           **({"spectral_radius": rec["spectral_radius"]} if "spectral_radius" in rec else {}),
           **({"stopped_run_failed": rec["stopped_run_failed"]} if "stopped_run_failed" in rec else {})}
    n_t = rec["n_samples"] if "closed_samples" in rec else len(res.t)    # streamed: counts of closed samples
    for name in SPRING_NAMES:
        keys = [k for k in rec["min_margin_N"] if k[1] == name]
        if "closed_samples" in rec:
            fraction = rec["closed_samples"].get(name, 0) / n_t if n_t else 0.0
        else:
            closed = np.zeros(n_t, dtype=bool)
            for k in keys:
                if k in rec["closed"]:
                    closed |= rec["closed"][k]
            fraction = float(np.mean(closed)) if n_t else 0.0
        forces = [float(np.max(res.coil_contact_force[k])) for k in keys if k in res.coil_contact_force]
        s = res.vehicle.spring_set.spring(name)
        shut = any(k in rec["closed"] for k in keys)
        out[name] = {"max_force_N": (max(forces) if forces else 0.0) if rec["simulated"] or not shut else None,
                     "time_fraction": fraction,
                     "min_margin_to_block_N": min(rec["min_margin_N"][k] for k in keys) if keys else None,
                     "axle_boxes": sorted(k[0] + 1 for k in keys if k in rec["closed"]),
                     "block_force_N": static_stiffness(s) * (s.free_length - block_length(s))}
    return out


def roughness_source(res) -> dict:
    """Where the ride's roughness came from: the spectrum file (realised with the seed) or the
    measured profile (no seed)."""
    spec = res.info.get("roughness_spec")
    if spec is not None:
        return {"roughness_source": spec.source, "roughness_kind": "realisation"}
    return {"roughness_source": getattr(res.info.get("profile"), "source", res.info.get("roughness")),
            "roughness_kind": "measured profile"}


def excitation_inputs(res) -> dict:
    """What the ride's inputs add for its excitations: ``excitation`` (wheel out-of-roundness and
    welds, parts/roughness/excitations.py) when the ride had any, ``roughness_depth`` (the
    peak-to-peak depth a 1/3-octave band spectrum stands for, parts/roughness/depth.py) when the
    roughness has bands; neither for an AAR class or a measured profile."""
    from metro_exudyn.parts.roughness.depth import equivalent_depth
    out = {}
    if res.info.get("excitation") is not None:
        out["excitation"] = res.info["excitation"]
    spec = res.info.get("roughness_spec")
    if spec is not None and spec.bands is not None:
        out["roughness_depth"] = equivalent_depth(spec.bands)
    return out


def realisation_seed(res) -> int | None:
    """The seed the roughness was realised with; None for a measured profile (nothing random enters)."""
    return None if res.info.get("roughness_spec") is None else res.settings.seed


def ride_summary(res, streamed: dict | None = None) -> dict:
    """The ride's summary; ``streamed``: the records, coil contact and extremes a streamed ride's
    chunks gave (:func:`metro_exudyn.analysis.ride_stream.streamed_summary`) in place of the histories."""
    s = summarise(res) if streamed is None else streamed["records"]
    n_t = len(res.t) if streamed is None else streamed["n_samples"]
    wall = res.wall_time_s
    out = {"inputs": run_record(seed=realisation_seed(res), settings=res.settings, vehicle=res.vehicle,
                                 track=res.info["track"], roughness=res.info["roughness"],
                                 roughness_band_m=res.info["roughness_band_m"],
                                 damping=res.info.get("maxwell", res.info.get("damping")),
                                 **roughness_source(res), **excitation_inputs(res)),
            "simulated_time_s": res.simulated_time_s, "wall_time_s": wall,
            "analysed_s": n_t / res.fs, "analysed_km": res.settings.speed * n_t / res.fs / 1e3,
            "sim_seconds_per_wall_second": res.simulated_time_s / wall,
            **({"moving": res.info["moving"]} if "moving" in res.info else {}),   # ride_moving.moving_info
            **{k: res.info[k] for k in ("newton_iterations_per_step", "jacobian_updates") if k in res.info},
            **{k: s[k] for k in ("stress_locations", "contact", "stress_along_spring")},
            **({"coil_contact": cc} if (cc := coil_contact_record(res)) is not None else {}),
            **spring_model_block(res.vehicle.spring_set, res.settings.spring_model),
            "_psd": s["psd"], "welch": s["welch"], "definitions": {"rms_dynamic": RMS_DEFINITION}}
    out["validity"] = ride_validity(res, out.get("coil_contact", s.get("coil_contact")),
                                    extremes=None if streamed is None else streamed["extremes"])
    return out
