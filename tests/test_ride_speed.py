"""Integration cost of the ride (README Performance): what makes it fast, and that the fast
Newton setting gives the numbers of a tight one.

The default relative Newton tolerance accepts a step after one modified-Newton iteration under
AAR5 roughness (the first iteration already cuts the residual by ~1e-3).  A tolerance of 1e-6
(several iterations per step) is the converged reference; the limits are those the project sets for
numerical settings: rms and contact force within 1 %.
"""
import dataclasses

import numpy as np
import pytest

from metro_exudyn.analysis.ride_summary import sensor_stress
from metro_exudyn.assembly.track_modal import ModalTrack
from metro_exudyn.parts.track import load_track
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.solvers.ride import RideSettings, roughness_profile, run_ride

SHORT = RideSettings(duration=1.2, run_in=0.4)
TIGHT = 1e-6


@pytest.fixture(scope="module")
def models():
    return load_vehicle(), ModalTrack.from_track(load_track("slab60"))


def _ride(models, roughness, settings):
    v, mt = models
    prof, _, _ = roughness_profile(roughness, v, settings)
    return run_ride(v, mt, prof, settings)


def _dynamic_stress(res, spring):
    total, static = sensor_stress(res, 0, spring, "bottom")
    return total - static


@pytest.fixture(scope="module")
def aar5_pair(models):
    return (_ride(models, "aar5", SHORT),
            _ride(models, "aar5", dataclasses.replace(SHORT, newton_relative_tolerance=TIGHT)))


def test_default_ride_takes_one_newton_iteration_per_step_and_one_jacobian(aar5_pair):
    fast, tight = aar5_pair
    assert fast.info["time_steps"] == round(SHORT.duration / SHORT.dt)
    assert fast.info["newton_iterations_per_step"] < 1.05, fast.info
    assert fast.info["jacobian_updates"] <= 2, fast.info
    assert tight.info["newton_iterations_per_step"] > 2.5, tight.info   # the reference really iterates
    assert 0 < fast.info["integration_cpu_time_s"]


def test_default_tolerance_matches_tight_tolerance_under_aar5(aar5_pair):
    fast, tight = aar5_pair
    for spring in ("inner", "outer"):
        a, b = _dynamic_stress(fast, spring), _dynamic_stress(tight, spring)
        assert abs(np.std(a) / np.std(b) - 1) < 1e-3, spring       # 1 % is the limit; measured ~1e-5
        assert np.max(np.abs(a - b)) < 0.01 * np.std(b), spring      # the histories, not only the rms
    P_fast = fast.contact_force - fast.static_contact_force
    P_tight = tight.contact_force - tight.static_contact_force
    assert np.all(np.abs(np.std(P_fast, axis=0) / np.std(P_tight, axis=0) - 1) < 1e-3)


@pytest.mark.slow
def test_default_tolerance_keeps_the_rms_of_a_ride_with_contact_loss(models):
    """Corrugation unloads the wheels (contact loss): there the stale Jacobian converges slower
    and the tolerance matters most; rms stress and contact force stay within 1 % of the tight run."""
    settings = RideSettings(duration=3.0, run_in=1.0)
    fast = _ride(models, "corrugation", settings)
    tight = _ride(models, "corrugation", dataclasses.replace(settings, newton_relative_tolerance=TIGHT))
    lost = np.mean(fast.contact_force <= 0.0)
    assert lost > 0.05, lost                                  # the case this test is about
    for spring in ("inner", "outer"):
        a, b = _dynamic_stress(fast, spring), _dynamic_stress(tight, spring)
        assert abs(np.std(a) / np.std(b) - 1) < 0.01, spring
    P_fast = fast.contact_force - fast.static_contact_force
    P_tight = tight.contact_force - tight.static_contact_force
    assert np.all(np.abs(np.std(P_fast, axis=0) / np.std(P_tight, axis=0) - 1) < 0.01)
