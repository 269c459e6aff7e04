"""Coils that clash: the chains' block stops (assembly/spring_chain.py) and their record in the ride.

- statics: a chain compressed beyond its block travel L0 - n_t d carries the stop force
  k_c (delta - T) on every segment (all segments close together under a uniform force) and its
  tangent stiffness jumps from k to (1 + ratio) k;
- the default ride: no coil closes (time fraction 0, positive margin), the ride is the linear chain's;
- a short corrugation ride under crush load: what happens is recorded, coil_contact reports it and
  the ride's validity guard takes the simulated fraction;
- the guard's time fraction comes from the simulated contact where a ride has it.
"""
from __future__ import annotations

import dataclasses

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import CoordinateConstraint, MarkerBodyPosition, MarkerNodeCoordinate, NodePointGround, ObjectGround

from metro_exudyn.analysis import trust
from metro_exudyn.assembly.spring_chain import (
    BLOCK_STOP_STIFFNESS_RATIO,
    add_chain,
    add_mass_1d,
    arm_chain_stops,
    stop_margin,
)
from metro_exudyn.parts.spring import block_length, chain_layout, gap_per_active_coil, static_stiffness
from metro_exudyn.parts.vehicle import load_vehicle

CRUSH_CAR_BODY_KG = 21913.0   # car body + the crush payload of 9300 kg (the example line's crush case)


def _compressed_chain(spring, delta: float):
    """A chain between a fixed top and a bottom point pushed up by ``delta`` [m], its stops armed
    at the unstressed reference; returns (reaction force [N], stop forces [N], smallest margin [m])."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    top = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.5, 0.0]))
    node, body = add_mass_1d(mbs, 1.0, 0.0, 0.0)
    bottom = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    bottom_coord = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    chain = add_chain(mbs, spring, top, bottom, 0.5, 0.0, 0.0, 58.0, block_stop=True, bottom_coordinate=bottom_coord)
    g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    push = mbs.AddObject(CoordinateConstraint(markerNumbers=[g, bottom_coord], offset=delta))
    mbs.Assemble()
    arm_chain_stops(mbs, chain.segment_objects, chain.stop_objects, chain.block_travel)
    ss = exu.SimulationSettings()
    ss.staticSolver.newton.relativeTolerance = 1e-8
    printing = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        mbs.SolveStatic(ss)
    finally:
        exu.config.printToConsole = printing
    reaction = abs(float(np.ravel(mbs.GetObjectOutput(push, exu.OutputVariableType.Force))[0]))
    stop = []
    for o in chain.stop_objects:
        f = np.ravel(mbs.GetObjectOutput(o, exu.OutputVariableType.Force))
        stop.append(abs(float(f[1] if f.size == 3 else f[0])))
    return reaction, np.array(stop), min(stop_margin(mbs, o) for o in chain.stop_objects)


@pytest.mark.parametrize("name", ["inner", "outer"])
def test_static_compression_beyond_block_gives_contact_force_and_stiffness_jump(name):
    spring = load_vehicle("metro_b").spring_set.spring(name)
    k = static_stiffness(spring)
    travel = spring.free_length - block_length(spring)        # the whole spring's block travel
    lay = chain_layout(spring)
    assert np.allclose(lay.segment_coils * gap_per_active_coil(spring), lay.segment_coils / spring.active_coils * travel)
    below = [_compressed_chain(spring, d) for d in (travel - 4e-3, travel - 2e-3)]
    above = [_compressed_chain(spring, d) for d in (travel + 1e-3, travel + 2e-3)]
    for F, stops, margin in below:                 # open: no contact, the linear chain k delta
        assert np.all(stops == 0.0) and margin > 0
    assert below[0][0] == pytest.approx(k * (travel - 4e-3), rel=1e-6)
    k_open = (below[1][0] - below[0][0]) / 2e-3
    k_closed = (above[1][0] - above[0][0]) / 1e-3
    assert k_open == pytest.approx(k, rel=1e-6)
    assert k_closed == pytest.approx((1 + BLOCK_STOP_STIFFNESS_RATIO) * k, rel=1e-3)
    for (F, stops, margin), d in zip(above, (1e-3, 2e-3)):
        assert margin < 0
        # every segment at block: each stop carries ratio k (delta - T), the reaction k delta + that
        assert stops == pytest.approx(np.full(len(stops), BLOCK_STOP_STIFFNESS_RATIO * k * d), rel=1e-3)
        assert F == pytest.approx(k * (travel + d) + BLOCK_STOP_STIFFNESS_RATIO * k * d, rel=1e-3)


def test_guard_takes_the_simulated_contact_where_a_ride_has_it():
    spring = load_vehicle("metro_b").spring_set.spring("outer")
    lay = chain_layout(spring)
    block = lay.segment_stiffnesses * lay.segment_coils * gap_per_active_coil(spring)
    F = np.tile(0.5 * block, (10, 1))
    F[3] = 1.1 * block                       # the uniform-gap estimate: closed at sample 3 only
    estimate = trust.spring_extremes_time(spring, [F])
    assert estimate["coil_contact_fraction"] == pytest.approx(0.1)
    closed = np.zeros(10, dtype=bool)
    closed[[3, 4]] = True                    # the simulation's own record says: samples 3 and 4
    simulated = trust.spring_extremes_time(spring, [F, F], [closed, None])
    assert simulated["coil_contact_fraction"] == pytest.approx(0.2)
    assert trust.spring_extremes_time(spring, [F], [None])["coil_contact_fraction"] == 0.0


def _ride(roughness: str, duration: float, vehicle=None, block_stop: str = "auto"):
    from metro_exudyn.analysis.ride_summary import ride_summary
    from metro_exudyn.solvers.ride import RideSettings, simulate
    res = simulate(roughness=roughness, vehicle=vehicle or "metro_b", settings=RideSettings(duration=duration))
    return res, ride_summary(res)


def test_default_ride_has_no_coil_contact():
    res, s = _ride("aar5", 3.0)
    cc = s["coil_contact"]
    assert cc["simulated"] is False and res.coil_contact_force == {}
    for name in ("inner", "outer"):
        assert cc[name]["time_fraction"] == 0.0 and cc[name]["max_force_N"] == 0.0
        assert cc[name]["axle_boxes"] == []
        assert 0 < cc[name]["min_margin_to_block_N"] < cc[name]["block_force_N"]
        assert s["validity"][f"coil_contact_{name}"]["value"] == 0.0
    assert "first_run_without_stops" not in res.info["block_stop"]


@pytest.mark.slow
def test_corrugation_under_crush_load_reports_coil_contact():
    """4 s, seed 1 (2 s analysed): the ride in which the stopped run at rho_inf 0.9 went 192-268 % of
    the block force past block (and was not kept); at BLOCK_STOP_SPECTRAL_RADIUS it is kept, a few per
    cent past block, and Exudyn's rejected steps leave every record on the record grid."""
    from metro_exudyn.solvers.ride import BLOCK_STOP_SPECTRAL_RADIUS
    v = dataclasses.replace(load_vehicle("metro_b"), car_body_mass=CRUSH_CAR_BODY_KG)
    res, s = _ride("corrugation", 4.0, v)
    cc = s["coil_contact"]
    assert "stopped_run_failed" not in cc, cc.get("stopped_run_failed")
    assert cc["simulated"] is True and cc["penalty_stiffness_ratio"] == BLOCK_STOP_STIFFNESS_RATIO
    assert cc["spectral_radius"] == BLOCK_STOP_SPECTRAL_RADIUS
    assert np.all(np.isfinite(res.contact_force)) and np.allclose(np.diff(res.t), 1.0 / res.fs)
    assert res.info["block_stop"]["first_run_without_stops"]["springs_reaching_block"]
    from metro_exudyn.solvers.ride import STOP_OVERSHOOT_LIMIT, stop_overshoot
    assert stop_overshoot(res) < STOP_OVERSHOOT_LIMIT
    closed = [n for n in ("inner", "outer") if cc[n]["time_fraction"] > 0]
    assert closed, "the first run reached block, the stopped run must close somewhere"
    for n in closed:
        assert cc[n]["max_force_N"] > 0 and cc[n]["min_margin_to_block_N"] < 0 and cc[n]["axle_boxes"]
        g = s["validity"][f"coil_contact_{n}"]
        assert g["value"] == pytest.approx(cc[n]["time_fraction"]) and g["ok"] is False
        # a solid spring: the wire's force stays at the block force plus the stop's small elastic
        # overshoot (measured 0.5 % inner, 1.9 % outer), the contact carries the rest
        overshoot = -cc[n]["min_margin_to_block_N"]
        assert overshoot < 0.05 * cc[n]["block_force_N"]
        wire_peak = max(float(res.segment_forces[(a, n)].max()) for a in range(4))
        assert wire_peak <= 1.01 * (cc[n]["block_force_N"] + overshoot)


def test_helix_contact_nodes_are_physical_interface_coordinates():
    """The helix's candidate coil-contact points kept as interface coordinates of its Craig-Bampton
    reduction (the building block for coil-to-coil contact in the helix ride, not yet in the ride):
    those coordinates are the wire points' axial displacements, and the plates' dynamic stiffness
    still matches the full model (measured with these two pairs: k12 within 0.41 dB at a 3 kHz
    cut-off; one contact node: 1.0 dB at the plain model's 1 kHz, 0.08 dB at 3 kHz; the plates alone:
    0.011 dB at 1 kHz: point interfaces need the higher cut-off)."""
    from metro_exudyn.assembly.helix_reduced import craig_bampton, dynamic_stiffness
    from metro_exudyn.assembly.helix_set import contact_candidates
    from metro_exudyn.parts.helix_modes import helix_model
    from metro_exudyn.parts.spring import preload_share
    from metro_exudyn.parts.spring_file import load_spring_set
    ss = load_spring_set()
    model = helix_model(ss.outer, preload_share(ss, "outer"))
    pairs = contact_candidates(model, 2)
    geom = model.geometry
    for lower, upper, gap in pairs:
        assert upper - lower == geom.elements_per_coil and gap > 0
        x = geom.coils_from_bottom[[lower, upper]]
        assert x[0] > geom.dead_coils_per_end and x[1] < geom.total_coils - geom.dead_coils_per_end
    nodes = sorted({n for p in pairs for n in p[:2]})
    red = craig_bampton(model, cutoff_Hz=3000.0, contact_nodes=nodes)
    assert red.n_interface == 2 + len(nodes)
    R = red.recovery.tocsr()
    for j, node in enumerate(nodes):
        row = R.getrow(6 * node + 2).toarray().ravel()
        assert row[2 + j] == pytest.approx(1.0, abs=1e-12)
        assert np.abs(np.delete(row, 2 + j)).max() < 1e-12
    f = np.arange(0.0, 200.1, 4.0)
    full, cb = dynamic_stiffness(model, f, 0.001), dynamic_stiffness(red, f, 0.001)
    assert np.abs(20 * np.log10(np.abs(cb.k12) / np.abs(full.k12))).max() < 0.5
    with pytest.raises(ValueError):
        craig_bampton(model, contact_nodes=[0])      # a dead-coil node moves with its plate


def test_stop_overshoot_is_the_worst_penetration_over_the_block_force(monkeypatch):
    """A stopped run past block by more than STOP_OVERSHOOT_LIMIT of the block force is not kept:
    run_ride returns the linear run, its contact detected, and says why."""
    from types import SimpleNamespace

    import metro_exudyn.solvers.ride as ride
    v = load_vehicle("metro_b")
    s = v.spring_set.spring("inner")
    block = static_stiffness(s) * (s.free_length - block_length(s))
    fake = SimpleNamespace(vehicle=v, info={"block_stop": {"min_margin_N": {(0, "inner"): -0.3 * block,
                                                                            (1, "outer"): 5.0}}})
    assert ride.stop_overshoot(fake) == pytest.approx(0.3)

    def run_once(vehicle, track, profile, settings, progress, block_stop, records="memory"):
        margin = -0.3 * block if block_stop else -1.0
        return SimpleNamespace(vehicle=v, wall_time_s=1.0, coil_contact_force={},
                               info={"integration_cpu_time_s": 1.0, "block_stop": {
                                   "simulated": block_stop, "min_margin_N": {(0, "inner"): margin}, "closed": {}}})
    monkeypatch.setattr(ride, "_run_once", run_once)
    res = ride.run_ride(v, None, None, ride.RideSettings())
    assert res.info["block_stop"]["simulated"] is False
    assert "30 % of the block force past block" in res.info["block_stop"]["stopped_run_failed"]
