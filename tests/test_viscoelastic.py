"""The time-domain loss-factor element (parts.viscoelastic: generalized Maxwell series) against
closed forms, the hysteretic model it stands for, and in Exudyn (track, vehicle)."""
import dataclasses

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest

from metro_exudyn.assembly.linearise import linearize, quiet_settings
from metro_exudyn.assembly.maxwell_links import MaxwellBranches
from metro_exudyn.assembly.track_modal import ModalTrack, add_to_exudyn
from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.track import load_track, receptance
from metro_exudyn.parts.viscoelastic import (
    ANCHOR_OMEGA,
    MaxwellSeries,
    constant_loss_storage_rise,
    default_maxwell_settings,
    fit_errors,
    fit_maxwell,
    load_maxwell_settings,
)

NAMES = ("slab60", "slab20", "booted")
WHEELS = (0.0, 2.2, 12.6, 14.8)
BAND = (5.0, 300.0)


def _db(a, b):
    return 20 * np.log10(np.abs(a) / np.abs(b))


@pytest.fixture(scope="module")
def cbs():
    out = {}
    for n in NAMES:
        m = ModalTrack.from_track(load_track(n))
        out[n] = m.craig_bampton(m.centred(WHEELS))
    return out


# --- the series and its fit -----------------------------------------------------------------

def test_one_branch_closed_form():
    """K/k = r0 + r i w tau / (1 + i w tau): at w tau = 1 storage r0 + r/2, loss modulus r/2.
    The integrated branch carries the 0.01 Hz static anchor: exactly r tau p^2 / (tau p^2 + p +
    tau w_a^2), within 1e-4 of the plain Maxwell branch above 1 Hz."""
    s = MaxwellSeries(0.1, 0.7, (0.4,), (50.0,))
    tau, p = 1 / (2 * np.pi * 50.0), 2j * np.pi * 50.0
    assert s.factor(50.0) == pytest.approx(0.7 + 0.4 * tau * p**2 / (tau * p**2 + p + tau * ANCHOR_OMEGA**2), rel=1e-12)
    assert abs(s.factor(50.0) - (0.7 + 0.2 + 0.2j)) < 1e-7
    for f in (1.0, 5.0, 300.0):
        plain = 0.7 + 0.4 * 1j * f / 50.0 / (1 + 1j * f / 50.0)
        assert abs(s.factor(f) / plain - 1) < 1e-4
    assert s.factor(0.0) == pytest.approx(0.7)
    assert s.factor(1e9) == pytest.approx(1.1, rel=1e-6)
    k0, kj, cj = s.spring_and_dashpot(1e6)
    assert (k0, kj[0], cj[0]) == pytest.approx((7e5, 4e5, 4e5 / (2 * np.pi * 50.0)))


@pytest.mark.parametrize("eta", [0.01, 0.001])
def test_small_loss_factors_fit_within_5_percent(eta):
    """Issue 18: storage and loss factor within 5 % of k (1 + i eta) over 5-300 Hz (rail, steel)."""
    e = fit_errors(fit_maxwell(eta, BAND, 3))
    assert e["storage_error_max"] < 0.05 and e["loss_factor_error_max"] < 0.05


def test_large_loss_factor_meets_the_kramers_kronig_limit():
    """eta = 0.25 (pads): a causal element cannot keep storage and loss factor both within 5 %
    over 5-300 Hz.  The constant-loss causal element's storage rises 1.89x over the band (closed
    form (f2/f1)^((2/pi) atan eta)), i.e. +-31 % about its mean; the minimax fit shares the error:
    both errors equal (minimax) at 26 %, and more branches do not lower it (the limit, not the
    branch count, sets it)."""
    assert constant_loss_storage_rise(0.25, BAND) == pytest.approx(60 ** (2 / np.pi * np.arctan(0.25)))
    assert constant_loss_storage_rise(0.25, BAND) > 1.8
    e3 = fit_errors(fit_maxwell(0.25, BAND, 3))
    e6 = fit_errors(fit_maxwell(0.25, BAND, 6))
    assert 0.20 < e3["storage_error_max"] < 0.27
    assert e3["loss_factor_error_max"] == pytest.approx(e3["storage_error_max"], abs=0.01)
    assert e6["storage_error_max"] > e3["storage_error_max"] - 0.01


def test_zero_loss_is_a_plain_spring():
    s = fit_maxwell(0.0, BAND, 3)
    assert s.n_branches == 0 and s.factor(60.0) == 1.0


def test_settings_file_and_bad_input(tmp_path):
    s = default_maxwell_settings()
    assert s.n_branches == 3 and s.fit_band_Hz == BAND and s.track_mode_cutoff_Hz > 300
    bad = tmp_path / "m.toml"
    bad.write_text('n_branches = { value = 0, unit = "1", provenance = "numerical: x" }\n'
                   'fit_band = { values = [5.0, 300.0], unit = "Hz", provenance = "numerical: x" }\n'
                   'track_mode_cutoff = { value = 800.0, unit = "Hz", provenance = "numerical: x" }\n')
    with pytest.raises(ModelError, match="n_branches.*allowed"):
        load_maxwell_settings(bad)


# --- modal track ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_track_internal_coordinates_equal_the_condensed_series(cbs, name):
    """Eliminating the internal coordinates gives K_l K(w)/k exactly (all coordinates Maxwell)."""
    cb = cbs[name]
    everything = dataclasses.replace(default_maxwell_settings(), track_mode_cutoff_Hz=np.inf)
    f = np.array([10.0, 60.0, 205.0])
    h = cb.wheel_receptance(f, "maxwell")
    assert np.abs(cb.maxwell_system(everything).wheel_receptance(f) - h).max() < 1e-9 * np.abs(h).max()


@pytest.mark.parametrize("name, limit_dB", [("slab60", 0.01), ("slab20", 0.01), ("booted", 0.05)])
def test_track_mode_cutoff_costs_little(cbs, name, limit_dB):
    """With an 800 Hz cut-off (the file's default keeps every coordinate Maxwell) the coordinates
    above it keep the layer's Schur complement as spring and dashpot: the
    wheel receptance moves by less than the stated amount (models/damping/maxwell.toml; measured
    0.004 / 0.0015 / 0.027 dB, 0.12 / 0.12 / 0.7 dB with the earlier indefinite split) against
    all-Maxwell over 10-300 Hz."""
    cb = cbs[name]
    f = np.geomspace(10, 300, 120)
    split = dataclasses.replace(default_maxwell_settings(), track_mode_cutoff_Hz=800.0)
    d = _db(cb.maxwell_system(split).wheel_receptance(f)[:, 0, 0], cb.wheel_receptance(f, "maxwell")[:, 0, 0])
    assert np.abs(d).max() < limit_dB


def test_rail_damping_form_does_not_matter():
    """The rail's eta_r = 0.01 stays a dashpot under "maxwell": hysteretic and viscous rail (pads
    hysteretic in both) differ by <= 0.02 dB over 10-300 Hz."""
    import metro_exudyn.parts.track as track_module
    f = np.geomspace(10, 300, 200)
    for n in NAMES:
        t = load_track(n)
        ref = receptance(t, f, 0.0, "hysteretic")
        orig = track_module.rail_damping
        try:
            track_module.rail_damping = lambda damping: "viscous" if damping in ("maxwell", "hysteretic") else damping
            viscous_rail = receptance(t, f, 0.0, "hysteretic")
        finally:
            track_module.rail_damping = orig
        assert np.abs(_db(viscous_rail, ref)).max() < 0.02


@pytest.mark.parametrize("name, limit_dB", [("slab60", 2.9), ("slab20", 1.8), ("booted", 2.6)])
def test_track_against_hysteretic_model(cbs, name, limit_dB):
    """Issue 18 Must-show 1, measured: the ride's modal track (Maxwell layers) against the paper's
    hysteretic infinite rail, 10-300 Hz.  Not the 1 dB asked for (the Kramers-Kronig limit of
    any causal pad, see test above), but a smaller largest and rms error than the viscous
    dashpots' (measured with the vehicle's wheels, scripts/fit_damping.py: 2.77 / 1.61 / 2.50 dB
    against 7.57 / 4.13 / 4.08 dB; booted 3.17 dB with the earlier indefinite cut-off split)."""
    t, cb = load_track(name), cbs[name]
    f = np.geomspace(10, 300, 300)
    hyst = receptance(t, f, 0.0, "hysteretic")
    mx = _db(cb.maxwell_system().wheel_receptance(f)[:, 0, 0], hyst)
    visc = _db(cb.wheel_receptance(f, "viscous")[:, 0, 0], hyst)
    assert np.abs(mx).max() < limit_dB
    assert np.abs(mx).max() < np.abs(visc).max()
    assert np.sqrt(np.mean(mx**2)) < np.sqrt(np.mean(visc**2))


@pytest.mark.parametrize("name", NAMES)
def test_maxwell_track_is_stable(cbs, name):
    """Every eigenvalue of the Maxwell track decays, with an 800 Hz cut-off split and with the
    default (every coordinate Maxwell).  Before the
    positive (Schur) split, booted had real eigenvalues of +36..+43 1/s: the internal
    coordinates grew x8 every 0.05 s in the ride until Newton stalled."""
    split = dataclasses.replace(default_maxwell_settings(), track_mode_cutoff_Hz=800.0)
    for settings in (split, default_maxwell_settings()):
        mx = cbs[name].maxwell_system(settings)
        m, d, k = (a.toarray() for a in (mx.mass, mx.damping, mx.stiffness))
        n = m.shape[0]
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, d)]])
        assert np.linalg.eigvals(a).real.max() < 0.0


def test_exudyn_integrates_the_internal_coordinates(cbs):
    """Harmonic force on the slab60 Maxwell track in Exudyn (generalised-alpha, dt 2e-4 s): the
    steady amplitude under the wheel equals |H(f)| of the same matrices within 0.3 %."""
    mx = cbs["slab60"].maxwell_system()
    for f0 in (20.0, 120.0):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        node, markers = add_to_exudyn(mbs, mx)
        mbs.AddLoad(eii.LoadCoordinate(markerNumber=markers[0], load=0.0,
                                       loadUserFunction=lambda mbs, t, load: 1e3 * np.sin(2 * np.pi * f0 * t)))
        mbs.Assemble()
        ss = quiet_settings()
        ss.timeIntegration.automaticStepSize = False
        ss.timeIntegration.endTime = 0.6
        ss.timeIntegration.numberOfSteps = 3000
        ss.timeIntegration.newton.useModifiedNewton = True
        ss.timeIntegration.generalizedAlpha.spectralRadius = 0.9
        ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
        rec = []
        mbs.SetPreStepUserFunction(lambda m, t: rec.append((t, m.systemData.GetODE2Coordinates()[0])) or True)
        mbs.SolveDynamic(ss)
        t, u = np.array(rec).T
        keep = t > 0.3
        basis = np.column_stack([np.sin(2 * np.pi * f0 * t[keep]), np.cos(2 * np.pi * f0 * t[keep])])
        amp = np.hypot(*np.linalg.lstsq(basis, u[keep], rcond=None)[0])
        assert amp / (1e3 * abs(mx.wheel_receptance([f0])[0, 0, 0])) == pytest.approx(1.0, abs=3e-3)


# --- vehicle-side branches -----------------------------------------------------------------

def test_vehicle_branches_linearise_to_the_series():
    """A 50 kg mass on ground through a Maxwell link (equilibrium spring + one-object branches):
    Exudyn's linearisation gives 1 / (k K(w)/k - w^2 m) (closed form) within 1e-9."""
    series = fit_maxwell(0.25, BAND, 3)
    k, m = 7e6, 50.0
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddNode(eii.NodePointGround())
    mass_node = mbs.AddNode(eii.Node1D(referenceCoordinates=[0.0]))
    mbs.AddObject(eii.ObjectMass1D(nodeNumber=mass_node, mass=m))
    g = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    q = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=mass_node, coordinate=0))
    mbs.AddObject(eii.CoordinateSpringDamper(markerNumbers=[g, q], stiffness=series.equilibrium_ratio * k))
    branches = MaxwellBranches()
    branches.add(((mass_node, 0, 1.0),), (), k, series)   # upper: the mass, lower: ground
    branches.add_to_exudyn(mbs, {mass_node: 1})
    mbs.Assemble()
    lin = linearize(mbs)
    i = mbs.GetNodeODE2Index(mass_node)
    f = np.array([5.0, 40.0, 58.0, 150.0])
    e = np.zeros((lin.n_full, 1))
    e[i] = 1.0
    h = lin.frf(f, e, e.T)[:, 0, 0]
    w = 2 * np.pi * f
    assert np.allclose(h, 1.0 / (k * series.factor(f) - w**2 * m), rtol=1e-9)
