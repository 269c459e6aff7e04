"""The corrugation level reconstructed against the paper's one statement (issue 14): 20 dB more
40-80 Hz inner-spring stress than AAR5 in the paper's linear frequency-domain model (§4.3)."""
import pytest

from metro_exudyn.parts.roughness import load_roughness
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.studies.corrugation_reconstruction import frequency_domain_gain, level_shift_for_gain


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def test_stored_corrugation_gives_the_papers_20dB_in_the_frequency_domain(vehicle):
    assert frequency_domain_gain(vehicle, load_roughness("corrugation")) == pytest.approx(20.0, abs=1.0)


def test_level_shift_is_exact_for_the_linear_model(vehicle):
    # the frequency model is linear in the roughness PSD: the closed-form shift hits any target
    r = level_shift_for_gain(vehicle, load_roughness("corrugation"), 15.0)
    assert r["gain_after_dB"] == pytest.approx(15.0, abs=0.01)
    assert r["shift_dB"] < 0                   # less corrugation for less gain
