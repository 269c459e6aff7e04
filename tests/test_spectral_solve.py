"""The eigen-decomposed vehicle solve against one LU per frequency (solvers/spectral_solve)."""
from __future__ import annotations

import numpy as np
import pytest

from metro_exudyn.solvers.frequency import FrequencyModel, _VehicleOperator
from metro_exudyn.solvers.spectral_solve import SpectralOutputs, direct_outputs, spectral_outputs
from metro_exudyn.solvers.vehicle_response import linear_vehicle
from metro_exudyn.studies.uncertainty.space import nominal_vehicle


@pytest.fixture(scope="module")
def lv():
    return linear_vehicle(nominal_vehicle())


@pytest.mark.parametrize("damping", ["hysteretic", "viscous"])
def test_vehicle_outputs_equal_direct_solves(lv, damping):
    """consistency: one eigen-decomposition and one LU per frequency solve the same linear system:
    equal to 1e-9 of the largest output (the decomposition's own acceptance check is 1e-8,
    CHECK_TOLERANCE); the operator takes the decomposition, not its direct-solve fallback."""
    op = _VehicleOperator.build(lv, damping)
    O = np.vstack([op.O_wheel, op.O_seg])
    w = 2 * np.pi * np.arange(0.2, 300.0, 0.7)
    s = SpectralOutputs(op.M, op.D, op.K, op.B, O)
    assert s.rigid_modes == 4 and s.decoupled             # the free vehicle: rigid bounce and pitch of its bodies
    ref = direct_outputs(op.M, op.D, op.K, op.B, O, w)
    err = np.abs(s.outputs(w) - ref).max(axis=(1, 2)) / np.abs(ref).max(axis=(1, 2))
    assert err.max() < 1e-9
    # the operator uses it, and gives the same wheel receptance as before
    Hv, C = op.respond(w / (2 * np.pi))
    assert op._spectral_cache is not None
    for got, want in ((Hv, ref[:, :4]), (C, ref[:, 4:])):
        assert (np.abs(got - want).max(axis=(1, 2)) / np.abs(want).max(axis=(1, 2))).max() < 1e-9


def test_singular_mass_falls_back_to_direct_solves():
    M = np.diag([1.0, 0.0])                  # a massless coordinate: no first-order form with M^-1
    K = np.array([[2.0, -1.0], [-1.0, 1.0]])
    D = 0.01 * K
    B = np.array([[1.0], [0.0]])
    assert spectral_outputs(M, D, K, B, np.eye(2), np.array([1.0, 10.0])) is None


def test_shared_vehicle_on_another_track_gives_the_same_response(lv):
    """consistency: a model moved to another track reuses the vehicle's decomposition and gives
    what a model built on that track gives (1e-12: the same arithmetic)."""
    from metro_exudyn.parts.track import load_track
    from metro_exudyn.solvers.vehicle_response import static_loads
    v = lv.vehicle
    f = np.arange(1.0, 120.0, 0.5)
    base = FrequencyModel(v, load_track("slab60"), lv, static_loads(v).wheel_load_N)
    shared = base.on_track(load_track("booted")).respond(f, 25.0)
    alone = FrequencyModel(v, load_track("booted"), lv, base.wheel_loads).respond(f, 25.0)
    assert np.allclose(shared.contact_force, alone.contact_force, rtol=1e-12, atol=0)


def test_asked_spring_sets_only_give_the_same_segment_forces(lv):
    """consistency: asking for fewer spring sets changes what is computed, not its values."""
    from metro_exudyn.parts.track import load_track
    from metro_exudyn.solvers.vehicle_response import static_loads
    v = lv.vehicle
    f = np.arange(1.0, 120.0, 0.5)
    loads = static_loads(v).wheel_load_N
    asked = ((0, "inner"), (0, "outer"))
    full = FrequencyModel(v, load_track("slab60"), lv, loads).respond(f, 25.0)
    part = FrequencyModel(v, load_track("slab60"), lv, loads, springs=asked).on_track(load_track("slab60")).respond(f, 25.0)
    assert set(part.segment_force) == set(asked) and len(full.segment_force) > len(asked)
    assert np.allclose(part.contact_force, full.contact_force, rtol=1e-12, atol=0)
    for key in asked:
        assert np.allclose(part.segment_force[key], full.segment_force[key], rtol=1e-10, atol=0)
    with pytest.raises(ValueError, match=r"unknown spring sets \[\(4, 'inner'\)\]"):
        FrequencyModel(v, load_track("slab60"), lv, loads, springs=((4, "inner"),)).respond(f, 25.0)
