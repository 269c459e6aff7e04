"""Hydraulic dampers as Maxwell elements (issue 14): dashpot in series with the end-bush stiffness,
the same Exudyn items in both domains."""
import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import MarkerBodyPosition, ObjectGround

from metro_exudyn.assembly.linearise import linearize
from metro_exudyn.assembly.spring_chain import add_mass_1d
from metro_exudyn.assembly.vehicle import add_maxwell_damper

C, K_S, M_ROD, M_BODY = 11.2e3, 5.0e6, 2.0, 500.0


def _mass_on_damper():
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround(referencePosition=[0.0, 1.0, 0.0]))
    top = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    node, body = add_mass_1d(mbs, M_BODY, 0.0, 0.0)
    bottom = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    add_maxwell_damper(mbs, top, bottom, 0.0, 0.5, C, K_S, M_ROD)
    mbs.Assemble()
    return mbs, mbs.GetNodeODE2Index(node)


@pytest.mark.parametrize("f_Hz", [2.0, 58.0, 150.0])
def test_linearised_receptance_equals_the_closed_form_three_element_model(f_Hz):
    # body M on the end bush k_s, bush on the rod end m_r, rod end on the dashpot c to ground:
    # (-w^2 m_r + i w c + k_s) y_r = k_s y_b ;  (-w^2 M + k_s) y_b - k_s y_r = F
    mbs, i = _mass_on_damper()
    lin = linearize(mbs)
    b = np.zeros(lin.n_full)
    b[i] = 1.0
    H = lin.frf([f_Hz], b[:, None], b[None, :], "viscous")[0, 0, 0]
    w = 2 * np.pi * f_Hz
    Z = K_S * (-w * w * M_ROD + 1j * w * C) / (-w * w * M_ROD + 1j * w * C + K_S)
    assert H == pytest.approx(1.0 / (-w * w * M_BODY + Z), rel=1e-9)


def test_force_bounded_by_the_end_bush_at_high_frequency():
    # a pure dashpot's force grows as w c; the Maxwell element's stays below k_s (m_r neglected)
    w = 2 * np.pi * np.array([1.0, 10.0, 58.0, 200.0])
    Z = K_S * 1j * w * C / (K_S + 1j * w * C)
    assert np.all(np.abs(Z) < K_S) and np.all(np.abs(Z) < w * C)
    assert abs(Z[0]) == pytest.approx(w[0] * C, rel=1e-3)        # a dashpot at low frequency


def test_vehicle_dampers_are_maxwell_elements_with_their_model_values():
    from metro_exudyn.parts.vehicle import load_vehicle
    from metro_exudyn.solvers.vehicle_response import _assembled
    v = load_vehicle()
    SC, mbs, items = _assembled(v, wheels_fixed=True)
    assert len(items.damper_nodes) == 6                       # four primary, two secondary
    bushes = items.groups["damper_end_bush"].objects
    assert sorted(mbs.GetObjectParameter(o, "stiffness")[1] for o in bushes) == pytest.approx(
        [v.secondary_damper_series_stiffness] * 2 + [v.primary_damper_series_stiffness] * 4)
    for o in items.groups["primary_damper"].objects + items.groups["secondary_damper"].objects:
        assert mbs.GetObjectParameter(o, "stiffness")[1] == 0.0           # the dashpot carries no static force
