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


def test_damped_modes_of_a_coupled_two_mass_system_match_its_characteristic_roots():
    """Non-proportional damping (a dashpot on one of two coupled masses): the roots of
    det(M s^2 + D s + K) = 0, a quartic solved by numpy's polynomial roots, independent of the
    state-space eigenproblem damped_modes solves."""
    from numpy.polynomial import polynomial as P
    M = np.diag([2.0, 1.0])
    K = np.array([[3000.0, -1000.0], [-1000.0, 1000.0]])
    D = np.array([[0.0, 0.0], [0.0, 3.0]])

    def entry(i, j):                      # M s^2 + D s + K as a polynomial in s, low to high
        return [K[i, j], D[i, j], M[i, j]]
    lam = P.polyroots(P.polysub(P.polymul(entry(0, 0), entry(1, 1)), P.polymul(entry(0, 1), entry(1, 0))))
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    f_n, f_d, zeta, _ = damped_modes(LinearSystem(M, K, D, np.eye(2)))
    assert f_n == pytest.approx(np.abs(lam) / (2 * np.pi), rel=1e-9)
    assert f_d == pytest.approx(lam.imag / (2 * np.pi), rel=1e-9)
    assert zeta == pytest.approx(-lam.real / np.abs(lam), rel=1e-9)
    assert zeta[0] != pytest.approx(zeta[1], rel=0.1)    # not a proportionally damped pair in disguise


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


def test_lightly_damped_spring_surge_lies_near_the_undamped_eigenfrequency(modes):
    """The undamped eigenfrequencies of the same M, K from an independent symmetric eigen-solve
    (scipy.linalg.eigh, no damping): light damping moves a mode's natural frequency by less than
    its damping ratio (measured: inner surge 57.28 Hz against 57.25 Hz undamped, 8e-4 with
    zeta = 0.004; non-proportional damping (pad, bush) shifts it by more than zeta^2 / 2)."""
    import scipy.linalg as sla

    from metro_exudyn.parts.vehicle import load_vehicle
    from metro_exudyn.solvers.vehicle_response import RigidSupportModes
    # the steel's loss factor 0.001 and the pad's 0.25 give a small ratio
    surge = next(m for m in modes if m["name"] == "inner-spring surge")
    assert surge["damping_ratio"] < 0.05
    lin = RigidSupportModes(load_vehicle())._linear_parts(condensed=False)[0]   # M, K as in the modes, dampers off
    undamped_Hz = np.sqrt(np.clip(sla.eigh(lin.K, lin.M, eigvals_only=True), 0.0, None)) / (2 * np.pi)
    nearest = undamped_Hz[np.argmin(np.abs(undamped_Hz - surge["frequency_Hz"]))]
    assert abs(surge["frequency_Hz"] / nearest - 1) < surge["damping_ratio"], (surge, nearest)
    assert abs(surge["damped_frequency_Hz"] / nearest - 1) < surge["damping_ratio"], (surge, nearest)


def test_vehicle_json_has_damping_ratio(capsys):
    from metro_exudyn.cli.main import main
    assert main(["vehicle", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["modes"] and all("damping_ratio" in m for m in out["modes"])
