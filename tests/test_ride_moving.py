"""Moving-vehicle ride over discrete supports (issue 5, Deliver 2 `--moving`; ride_moving.py)."""
import dataclasses
from argparse import Namespace

import numpy as np
import pytest

from metro_exudyn.analysis.ride_summary import sensor_stress
from metro_exudyn.analysis.spectra import psd
from metro_exudyn.assembly.ring_track import MOVING_CUTOFF_HZ, RingTrack, moving_model
from metro_exudyn.assembly.track_modal import ModalTrack
from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.track import load_track, receptance
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.solvers.ride import RideSettings, roughness_profile, run_ride, simulate
from metro_exudyn.solvers.ride_moving import layout_on, pinned_rail_length
from metro_exudyn.solvers.vehicle_response import static_loads

F = np.arange(10.0, 201.0, 5.0)
SHORT = RideSettings(duration=0.3, run_in=0.1, coupling="moving")


def _db(a, b):
    return 20 * np.log10(np.abs(a) / np.abs(b))


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="module")
def tracks():
    return {n: load_track(n) for n in ("slab60", "slab20", "booted")}


@pytest.mark.parametrize("name", ["slab60", "slab20", "booted"])
def test_ring_receptance_at_mid_bay_matches_analytical(tracks, name):
    """The 60 m ring at 4 kHz against the infinite continuously supported Timoshenko rail
    (track.receptance, same viscous damping): within 0.5 dB over 10-200 Hz at mid-bay (measured
    <= 0.25 dB); the rail above a sleeper is stiffer than at mid-bay; the ring equals the pinned
    sine-mode rail of the same length on the same supports and a 120 m ring to 0.05 dB (measured
    0.01 dB: 45 m between the outer wheels the other way round is enough)."""
    t = tracks[name]
    ring = moving_model(t)
    assert ring.length == 60.0 and ring.n_sleeper == (100 if t.two_layer else 0)
    f = F[::8] if t.two_layer else F    # booted: dense rail-sleeper blocks make each frequency slow
    d = t.sleeper_spacing
    mid, above = 50.5 * d, 50 * d
    h_mid = ring.receptance(f, mid, mid)
    assert np.max(np.abs(_db(h_mid, receptance(t, f, damping="viscous")))) < 0.5
    assert np.all(np.abs(ring.receptance(f, above, above)) < np.abs(h_mid))
    pinned = ModalTrack.from_track(t, rail_length=60.0, cutoff_frequency=MOVING_CUTOFF_HZ, support="discrete")
    assert np.max(np.abs(_db(h_mid, pinned.receptance(f, mid, mid)))) < 0.05
    if not t.two_layer:
        long = RingTrack.from_track(t, 120.0)
        assert np.max(np.abs(_db(h_mid[::4], long.receptance(f[::4], mid + 30.0, mid + 30.0)))) < 0.05


def test_cutoff_resolves_the_stiffness_variation_along_a_bay(tracks):
    """What the sleepers do to a moving wheel is the variation of the rail's point receptance
    along a bay (static: ~5 % on slab60).  Modes below pi / d see a uniform support, so the
    track files' 2 kHz (k_max 7.8 rad/m < 2 pi / d) keeps < 20 % of the variation of a 20 kHz
    reference; the moving model's 4 kHz (k_max 13.6 rad/m) keeps > 85 %."""
    t = tracks["slab60"]
    d = t.sleeper_spacing

    def variation(cutoff):
        r = RingTrack.from_track(t, 60.0, cutoff)
        h = [abs(r.receptance(0.0, x, x)) for x in (50 * d, 50.5 * d)]
        return h[1] / h[0] - 1.0, r.wavenumbers[-1]

    ref, _ = variation(20000.0)
    var4, k4 = variation(MOVING_CUTOFF_HZ)
    var2, k2 = variation(2000.0)
    assert 0.03 < ref < 0.08
    assert k2 < 2 * np.pi / d < k4
    assert var4 > 0.85 * ref and var2 < 0.2 * ref


def _run(vehicle, model, settings, roughness="aar5"):
    prof, _, _ = roughness_profile(roughness, vehicle, settings)
    return run_ride(vehicle, model, prof, settings)


def _sines(s):
    """A smooth deterministic profile: 4.2, 9.3, 22.7 and 59.5 Hz at 90 km/h, 5-40 um."""
    s = np.asarray(s, dtype=float)
    return sum(a * np.sin(2 * np.pi * s / lam + ph) for a, lam, ph in
               ((40e-6, 6.0, 0.3), (20e-6, 2.7, 1.1), (10e-6, 1.1, 2.0), (5e-6, 0.42, 0.7)))


@pytest.mark.parametrize("name, length, cutoff, duration", [("slab60", 60.0, MOVING_CUTOFF_HZ, 0.3),
                                                             ("booted", 45.0, 2000.0, 0.2)])
def test_moving_frame_equals_ground_frame(vehicle, tracks, name, length, cutoff, duration):
    """The travelling coordinates are an exact change of variables of the ring model: over a
    smooth profile they give the contact and spring forces of the mode shapes evaluated at
    X_i(t) (the reference, several times slower) to < 0.1 % of their rms dynamic values
    (measured < 3e-4; over a profile with kinks, e.g. linearly interpolated samples, the
    formulations' different time discretisation of the kinks' high-frequency content shows, ~1 %).
    booted on a shorter ring at 2 kHz and for a shorter time: its reference has a dense
    rail-sleeper block, slow to differentiate.  Both at a Newton tolerance of 1e-4: the compared
    window starts 0.05 s after the wheels start to move, where the default 2e-3 leaves each
    formulation its own Newton error (differences of 1.5 % of the rms contact force on slab60, 8 %
    of the inner spring's on booted, largest at the start; a ride's 2 s run-in discards that)."""
    t = tracks[name]
    settings = dataclasses.replace(SHORT, duration=duration, run_in=0.05, newton_relative_tolerance=1e-4)
    moving = run_ride(vehicle, RingTrack.from_track(t, length, cutoff), _sines, settings)
    ground = run_ride(vehicle, RingTrack.from_track(t, length, cutoff, formulation="ground"), _sines, settings)
    for a, b in ((moving.contact_force, ground.contact_force),
                 (moving.segment_forces[(0, "inner")], ground.segment_forces[(0, "inner")])):
        dyn = np.std(b - b.mean(axis=0))
        assert dyn > 0 and np.max(np.abs(a - b)) < 1e-3 * dyn
    np.testing.assert_allclose(moving.static_contact_force, ground.static_contact_force, rtol=1e-6)


@pytest.fixture(scope="module")
def smooth_runs():
    """Smooth rail (roughness scale 0): slab60 at 90 km/h, booted at 72 km/h; 1 s analysed."""
    base = dataclasses.replace(RideSettings(), duration=1.4, run_in=0.4, coupling="moving", roughness_scale=0.0)
    return {name: simulate(name, "aar5", settings=dataclasses.replace(base, speed=kmh / 3.6))
            for name, kmh in (("slab60", 90.0), ("booted", 72.0))}


@pytest.mark.parametrize("name", ["slab60", "booted"])
def test_sleeper_passing_frequency_in_the_contact_force(smooth_runs, name):
    """A constant-speed vehicle on smooth, discretely supported rail: the contact-force PSD peaks
    within one bin (1 Hz) of v / d (41.7 Hz at 90 km/h, 33.3 Hz at 72 km/h, d = 0.6 m), with a
    second peak at 2 v / d; the static wheel loads are those on rigid supports."""
    res = smooth_runs[name]
    info = res.info["moving"]
    f_s = res.settings.speed / 0.6
    assert info["sleeper_passing_frequency_Hz"] == pytest.approx(f_s)
    P = res.contact_force - res.static_contact_force
    assert np.all(np.isfinite(P)) and res.t[0] == pytest.approx(0.4)
    p = psd(P, res.fs, segment_s=1.0, axis=0)
    df = p.f[1] - p.f[0]
    sel = (p.f >= 5) & (p.f <= 200)
    for w in range(4):
        assert abs(p.f[sel][np.argmax(p.S[sel, w])] - f_s) <= df
        j = np.argmin(np.abs(p.f - 2 * f_s))
        near = p.S[j - 1:j + 2, w].max()
        assert near > p.S[j - 4, w] and near > p.S[j + 4, w]
    rigid = static_loads(load_vehicle("metro_b")).wheel_load_N
    np.testing.assert_allclose(res.static_contact_force, rigid, rtol=2e-3)


def test_sleeper_passing_reaches_the_springs(smooth_runs):
    """The inner spring's dynamic stress on smooth rail has its largest PSD value at v / d."""
    res = smooth_runs["slab60"]
    total, static = sensor_stress(res, 0, "inner", "bottom")
    p = psd(total - static, res.fs, segment_s=1.0)
    sel = (p.f >= 5) & (p.f <= 200)
    assert abs(p.f[sel][np.argmax(p.S[sel])] - res.settings.speed / 0.6) <= p.f[1] - p.f[0]
    assert np.std(total - static) > 1e4     # Pa: a measurable stress, not round-off


def test_bad_input(vehicle, tracks):
    with pytest.raises(ModelError, match="coupling"):
        dataclasses.replace(SHORT, coupling="sliding").validate()
    t = tracks["slab60"]
    need = pinned_rail_length(t, vehicle, 25.0, 2.0)
    assert need == pytest.approx(25.0 * 2.0 + 14.9 + 30.0, abs=0.6)
    short = ModalTrack.from_track(t, rail_length=need - 6.0, support="discrete")
    with pytest.raises(ModelError, match="too short"):
        layout_on(short, vehicle, 25.0, 2.0)
    with pytest.raises(ModelError, match="discretely supported"):
        _run(vehicle, ModalTrack.from_track(t), SHORT)


def test_cli_maps_moving_to_the_moving_coupling():
    from metro_exudyn.cli.commands.ride import settings_from_args
    args = Namespace(speed=90.0, duration=3.0, run_in=1.0, dt=2e-4, output_rate=2500.0, seed=1, contact="hertz",
                     moving=True, damping="viscous")
    assert settings_from_args(args).coupling == "moving"
    assert settings_from_args(Namespace(**{**vars(args), "moving": False})).coupling == "fixed"


def test_sleeper_passing_amplitude_matches_the_equivalent_irregularity(smooth_runs):
    """Quasi-static closed form for the amplitude: the wheel meets the static rail deflection under
    its own load, W alpha(x), as an irregularity along the bay; its first bay harmonic r_1 drives
    the contact force through the summed receptances at v / d, P_1 = r_1 / |a_wheel + a_contact +
    a_track| (a_wheel: the vehicle model's wheel point receptance, a_contact = 1 / k_H, a_track:
    the ring's, bay-averaged).  slab60, 90 km/h: r_1 = 8.1 um, rms P_1 / sqrt 2 = 0.82 kN; the
    simulated rms (0.73 / 0.86 kN on the outer / inner wheels of a bogie: the estimate leaves out
    the neighbouring wheel 2.3 m away) within 20 %."""
    from metro_exudyn.parts.contact import linear_stiffness
    from metro_exudyn.solvers.vehicle_response import linear_vehicle
    res = smooth_runs["slab60"]
    ring, v = moving_model(res.info["track"]), res.vehicle
    d = ring.track.sleeper_spacing
    f = res.settings.speed / d
    x = 50 * d + np.arange(24) * d / 24
    W = res.static_contact_force[0]
    alpha0 = np.array([ring.receptance(0.0, xi, xi).real for xi in x]).ravel()
    r1 = 2 * np.abs(np.fft.rfft(W * alpha0)[1]) / len(x)
    a_w = linear_vehicle(v).receptance(np.array([f]))[0, 0, 0]
    a_t = np.mean([ring.receptance(f, xi, xi)[0] for xi in x])
    p_rms = r1 / abs(a_w + 1 / linear_stiffness(v.hertz_constant, W) + a_t) / np.sqrt(2)
    assert 5e-6 < r1 < 15e-6
    sim = np.std(res.contact_force, axis=0)
    assert np.all(np.abs(sim / p_rms - 1) < 0.2), (sim, p_rms)


@pytest.mark.slow
def test_moving_ride_halving_dt_changes_inner_stress_less_than_2_percent():
    """Issue 5 numerical check for the moving ride (measured: -0.016 %)."""
    from metro_exudyn.analysis.ride_summary import sensor_stress
    from metro_exudyn.solvers.ride import RideSettings, simulate
    rms = []
    for dt in (2e-4, 1e-4):
        res = simulate("slab60", "aar5", settings=RideSettings(duration=2.0, run_in=0.8, dt=dt, coupling="moving"))
        total, static = sensor_stress(res, 0, "inner", "bottom")
        rms.append(float(np.std(total - static)))
    assert abs(rms[1] / rms[0] - 1) < 0.02, rms
