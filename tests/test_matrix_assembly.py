"""ride --assembly matrix (assembly/matrix_connectors.py) against the reference assembly: the same
static equilibrium, the same histories on a short ride, the option recorded, a bad value refused."""
from __future__ import annotations

import contextlib
import dataclasses
import io

import exudyn as exu
import numpy as np
import pytest
from cli_json import run_json

from metro_exudyn.assembly.linearise import quiet_settings
from metro_exudyn.assembly.matrix_connectors import to_matrix
from metro_exudyn.assembly.track_modal import ModalTrack
from metro_exudyn.assembly.vehicle import settle_preload
from metro_exudyn.cli.main import main
from metro_exudyn.output.schemas import validate_summary
from metro_exudyn.parts.track import load_track
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.solvers.ride import RideSettings, build_ride, roughness_profile, run_ride
from metro_exudyn.solvers.vehicle_response import static_loads

VEHICLE = load_vehicle()
TRACK = ModalTrack.from_track(load_track("slab60"))
# histories, relative to their range: at the default Newton tolerance measured 3e-8 (0.5-1 s rides:
# the one modified-Newton iteration per step lands where each assembly's Jacobian takes it), at
# 1e-10 measured 1.4e-11 (the matrix form itself is exact)
HISTORY_REL = {RideSettings.newton_relative_tolerance: 1e-7, 1e-10: 1e-9}


def _settled():
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = build_ride(mbs, VEHICLE, TRACK, RideSettings(), static_loads(VEHICLE).wheel_load_N)
    ss = quiet_settings()
    ss.staticSolver.newton.relativeTolerance = 1e-10
    settle_preload(mbs, h.items, ss)
    return SC, mbs, h, ss


def _rhs(mbs, ss, dq=None):
    """Exudyn's ODE2 right-hand side (all forces) at the current state plus dq."""
    sol = exu.MainSolverImplicitSecondOrder()
    sol.InitializeSolver(mbs, ss)
    q = np.asarray(mbs.systemData.GetODE2Coordinates())
    if dq is not None:
        mbs.systemData.SetODE2Coordinates(q + dq)
    sol.ComputeODE2RHS(mbs)
    r = np.asarray(sol.GetSystemResidual())[:len(q)].copy()
    mbs.systemData.SetODE2Coordinates(q)
    return r


def _perturbation(mbs, h, scale):
    """A seeded displacement of every coordinate but the rigid bodies' x (held by constraints in
    the reference, by a spring in the matrix form: both carry no force there)."""
    n = mbs.systemData.ODE2Size()
    dq = scale * np.random.default_rng(3).standard_normal(n)
    for nd in [h.items.car_body_node, *h.items.frame_nodes, *h.items.arm_nodes]:
        dq[mbs.GetNodeODE2Index(nd)] = 0.0
    return dq


@pytest.mark.parametrize("rigid_points", [False, True])
def test_same_static_equilibrium_and_forces(rigid_points):
    """The matrix object replaces the connectors' and weights' forces exactly at the settled state,
    and (linear connectors only) about it; with the rigid-body points linearised as well only to
    first order (why those stay separate items)."""
    _, mbs, h, ss = _settled()
    q0 = np.asarray(mbs.systemData.GetODE2Coordinates()).copy()
    dq = _perturbation(mbs, h, 1e-4)
    r0, r1 = _rhs(mbs, ss), _rhs(mbs, ss, dq)
    replaced = to_matrix(mbs, rigid_points=rigid_points)
    assert np.array_equal(np.asarray(mbs.systemData.GetODE2Coordinates()), q0)   # state kept
    s0, s1 = _rhs(mbs, ss), _rhs(mbs, ss, dq)
    scale = np.abs(r1 - r0).max()     # the force change of the perturbation, ~1e7 N
    assert scale > 1e5
    assert np.abs(s0).max() < 1e-9 * scale and np.abs(r0).max() < 1e-9 * scale   # both in equilibrium
    assert np.abs(s0 - r0).max() < 1e-9 * scale
    rel = np.abs((s1 - s0) - (r1 - r0)).max() / scale
    if rigid_points:
        assert replaced.record()["connectors"] == 82 and 1e-9 < rel < 1e-3   # second order in the rotations
    else:
        assert replaced.record() == {"connectors": 52, "constraints": 7, "loads": 65, "nodes": 65,
                                     "nonzeros": 331, "kept": replaced.kept}
        assert replaced.kept["ConnectorCartesianSpringDamper"] == 30   # the ones at rigid-body points
        assert rel < 1e-9


@pytest.mark.parametrize("tolerance", sorted(HISTORY_REL))
def test_same_histories_on_a_short_ride(tolerance):
    s = RideSettings(duration=0.5, run_in=0.2, newton_relative_tolerance=tolerance)
    rel = HISTORY_REL[tolerance]
    prof, _, _ = roughness_profile("aar5", VEHICLE, s)
    ref = run_ride(VEHICLE, TRACK, prof, dataclasses.replace(s, assembly="reference"))
    mat = run_ride(VEHICLE, TRACK, prof, dataclasses.replace(s, assembly="matrix"))
    assert ref.info["assembly"] == {"kind": "reference"} and mat.info["assembly"]["kind"] == "matrix"
    for k in ref.segment_forces:
        assert np.array_equal(ref.static_segment_forces[k], mat.static_segment_forces[k])
        dyn = ref.segment_forces[k] - ref.static_segment_forces[k]
        assert np.abs(mat.segment_forces[k] - ref.segment_forces[k]).max() <= rel * np.abs(dyn).max()
    for name in ("contact_force", "wheel_displacement", "frame_displacement", "arm_rotation"):
        a, b = getattr(ref, name), getattr(mat, name)
        if name == "contact_force":
            a, b = a - ref.static_contact_force, b - mat.static_contact_force
        assert np.abs(b - a).max() <= rel * np.abs(a).max(), name
    # and a change that is not one (a sign slip of one connector) would show: the ride moves
    assert np.abs(ref.arm_rotation).max() > 1e-4


def test_option_recorded_in_the_run_record():
    summary = run_json("ride", "--duration", "0.6", "--run-in", "0.2", "--no-progress", "--assembly", "reference")
    assert summary["inputs"]["model"]["settings"]["assembly"] == "reference"
    validate_summary("ride", summary)
    # the matrix is the default (MC-011); the record says which assembly a ride ran
    assert RideSettings().assembly == "matrix"
    assert run_json("ride", "--duration", "0.6", "--run-in", "0.2",
                    "--no-progress")["inputs"]["model"]["settings"]["assembly"] == "matrix"


def test_bad_assembly_is_one_line_exit_2():
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["ride", "--assembly", "sparse", "--json"])
    assert code == 2
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1 and "--assembly sparse" in lines[0] and "allowed: reference, matrix" in lines[0]


@pytest.mark.parametrize("argv, message", [
    (["assess", "--quick", "--assembly", "sparse"], "--assembly sparse"),
    (["assess", "--domain", "frequency", "--assembly", "matrix"], "--assembly: only for --domain time"),
    (["sweep", "--domain", "frequency", "--assembly", "reference"], "--assembly: only for --domain time"),
])
def test_assembly_option_of_the_studies_is_one_line_exit_2(argv, message):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    lines = err.getvalue().strip().splitlines()
    assert code == 2 and len(lines) == 1 and message in lines[0], lines


def test_assembly_enters_a_time_domain_case_id_so_stores_never_mix():
    """A store's reference rides (every case stored before MC-011) keep their ids; the matrix rides,
    today's default, get others, so an old store is not resumed as matrix rides; the frequency
    domain has no assembly."""
    from metro_exudyn.studies.sweep.grid import Case, SweepSettings
    params = (("speed", 90.0),)
    ids = {a: Case(params, SweepSettings(assembly=a)).case_id for a in ("reference", "matrix")}
    assert ids["reference"] != ids["matrix"] and Case(params, SweepSettings()).case_id == ids["matrix"]
    assert "assembly" not in SweepSettings(assembly="reference").spec()
    assert SweepSettings(assembly="matrix").spec()["assembly"] == "matrix"
    assert SweepSettings(assembly="reference").ride_settings(25.0, 1).assembly == "reference"
    freq = {Case(params, SweepSettings(domain="frequency", assembly=a)).case_id for a in ("reference", "matrix")}
    assert len(freq) == 1
