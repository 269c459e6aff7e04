"""Damped modes of the vehicle on rigid supports (issue 14): frequencies and damping ratios."""
import json

import numpy as np
import pytest

from metro_exudyn.assembly.linearise import LinearSystem
from metro_exudyn.solvers.vehicle_response import damped_modes


def _sdof_pair(f1, z1, f2, z2):
    w = 2 * np.pi * np.array([f1, f2])
    M = np.eye(2)
    K = np.diag(w**2)
    D = np.diag(2 * np.array([z1, z2]) * w)
    return LinearSystem(M, K, D, np.eye(2))


def test_damped_modes_of_two_oscillators_match_closed_form():
    # closed form: lambda = -zeta w +- i w sqrt(1 - zeta^2); overdamped: two real roots, w = sqrt(l1 l2)
    f_n, f_d, zeta, shapes = damped_modes(_sdof_pair(5.0, 0.2, 7.0, 2.0))
    assert f_n == pytest.approx([5.0, 7.0], rel=1e-9)
    assert zeta == pytest.approx([0.2, 2.0], rel=1e-9)
    assert f_d == pytest.approx([5.0 * np.sqrt(1 - 0.2**2), 0.0], abs=1e-9)
    assert abs(shapes[0, 0]) > 0.99 * np.abs(shapes[:, 0]).max() and abs(shapes[1, 1]) > 0.99 * np.abs(shapes[:, 1]).max()


def test_f_max_cuts_modes():
    f_n, *_ = damped_modes(_sdof_pair(5.0, 0.1, 70.0, 0.1), f_max=20.0)
    assert f_n == pytest.approx([5.0])


@pytest.fixture(scope="module")
def modes():
    from metro_exudyn.parts.vehicle import load_vehicle
    from metro_exudyn.solvers.vehicle_response import vehicle_modes
    return vehicle_modes(load_vehicle())


def test_every_vehicle_mode_has_a_damping_ratio(modes):
    assert modes and all(m["damping_ratio"] > 0 for m in modes)
    names = {m["name"] for m in modes}
    assert {"car-body bounce", "car-body pitch", "bogie bounce", "inner-spring surge"} <= names
    assert any("pitch" in n and "bogie" in n for n in names)


def test_lightly_damped_spring_surge_and_undamped_frequency_close(modes):
    # the steel's loss factor 0.001 and the pad's 0.25 give a small ratio; the natural frequency of a
    # lightly damped mode is the undamped one (within zeta^2 / 2)
    surge = next(m for m in modes if m["name"] == "inner-spring surge")
    assert surge["damping_ratio"] < 0.05
    assert surge["damped_frequency_Hz"] == pytest.approx(surge["frequency_Hz"] * np.sqrt(1 - surge["damping_ratio"] ** 2),
                                                         rel=1e-9)


def test_vehicle_json_has_damping_ratio(capsys):
    from metro_exudyn.cli.main import main
    assert main(["vehicle", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["modes"] and all("damping_ratio" in m for m in out["modes"])
