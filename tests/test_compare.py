"""Time vs frequency domain comparison (issue 6): estimators, periodic realisations, the band table,
the track ratio definition, a short like-for-like run, the CLI; the full must-show is slow."""
import json
import subprocess
import sys

import numpy as np
import pytest

from metro_exudyn.analysis.spectra import third_octave_centers
from metro_exudyn.parts.roughness import default_band, grid_spacing, load_roughness
from metro_exudyn.studies.compare import (
    CompareSettings,
    Psd,
    band_comparison,
    band_containing,
    compare,
    period_line_psd,
    periodic_realisation,
    track_ratios_at_peak,
)


def test_period_line_psd_gives_exact_line_powers():
    # a sum of sinusoids with whole numbers of cycles in the record: line power a^2 / 2 exactly
    fs, T = 1000.0, 4.0
    t = np.arange(int(fs * T)) / fs
    amps = {12.5: 3.0, 50.0: 0.5, 63.25: 1.2}
    x = sum(a * np.cos(2 * np.pi * f * t + 0.3 * f) for f, a in amps.items())
    f, S = period_line_psd(x, fs)
    df = f[1] - f[0]
    for fl, a in amps.items():
        k = int(round(fl / df)) - 1
        assert abs(S[k] * df - a * a / 2) < 1e-9
    assert abs(np.sum(S) * df - np.var(x)) < 1e-9                       # Parseval


def test_periodic_realisation_has_a_whole_number_of_samples_and_the_spectrum_variance():
    spec, v = load_roughness("aar5"), 25.0
    band = default_band(v)
    prof, T = periodic_realisation(spec, band, v, 10.0, 2500.0, seed=3)
    assert T >= 10.0 and abs(T * 2500.0 - round(T * 2500.0)) < 1e-6
    assert prof.max_spacing_m <= grid_spacing(band) * (1 + 1e-9)
    x, z = prof.samples()
    # random-phase lines with exact amplitudes (roughness.realise): variance = integral of S over the band
    assert abs(np.var(z) / spec.mean_square(*band.omega_range) - 1) < 1e-6


def test_band_comparison_of_identical_spectra_is_zero():
    f = np.arange(0.0, 300.0, 0.25)
    S = 1.0 / (1.0 + ((f - 60.0) / 3.0) ** 2)
    p = Psd(f, S, 10, 8.0, 1000.0, 4000)
    r = band_comparison(p, f, S, 1.0)
    assert r["max_abs_difference_dB_16_160Hz"] < 1e-9
    assert abs(r["rms_ratio_time_to_frequency"] - 1) < 1e-12
    assert all(b["time_ci_dB"][0] < 0 < b["time_ci_dB"][1] for b in r["bands"])
    assert [round(b["center_Hz"], 1) for b in r["bands"]][:2] == [5.0, 6.3]   # IEC 61260-1 base ten


def test_track_ratio_is_the_band_amplitude_ratio_at_slab60s_peak():
    f = np.arange(0.0, 200.0, 0.1)
    S60 = 1.0 / (1.0 + ((f - 57.0) / 1.5) ** 2)
    r = track_ratios_at_peak({"slab60": (f, S60), "booted": (f, S60 / 4.0), "slab20": (f, S60 / 9.0)})
    assert abs(r["peak_frequency_Hz"] - 57.0) < 0.05
    assert r["band_center_Hz"] == band_containing(57.0) and abs(r["band_center_Hz"] - 63.1) < 0.1
    assert abs(r["slab60_to_booted"] - 2.0) < 1e-12 and abs(r["slab60_to_slab20"] - 3.0) < 1e-12
    assert track_ratios_at_peak({"slab60": (f, S60)}) is None


@pytest.fixture(scope="module")
def short_like_for_like():
    # one seed, 5 s analysed: quick; the exact-period estimate is free of estimation noise.
    # Viscous dashpots in both domains: the time integration alone, as on main
    s = CompareSettings(tracks=("slab60",), duration=6.0, run_in=1.0, seeds=1, segment_s=2.5, workers=1,
                        damping="viscous", frequency_damping="viscous")
    return compare(s)


@pytest.fixture(scope="module")
def short_like_for_like_maxwell():
    # the default ride (Maxwell series) against the linearisation of the same system
    s = CompareSettings(tracks=("slab60",), duration=6.0, run_in=1.0, seeds=1, segment_s=2.5, workers=1,
                        damping="maxwell", frequency_damping="maxwell")
    return compare(s)


def test_short_like_for_like_maxwell_agrees_band_by_band(short_like_for_like_maxwell):
    """The Maxwell ride against its own linearisation (issue 18: the frequency domain's
    linearisation equals what Exudyn integrates).  Measured: exact-period residual 0.69 dB for
    the inner-spring stress, more than the dashpots' 0.45 dB: the fastest branch relaxes in
    tau = 0.53 ms, 2.7 time steps of 2e-4 s (a finer step or a slower top branch would shrink it).
    Those numbers are from the first element (massless first-order rows); the second-order branch
    rows with the positive cut-off split pass the same limits."""
    q = {x["name"]: x for x in short_like_for_like_maxwell.summary["quantities"]}
    stress, contact = q["inner_stress_bottom_axle1"], q["contact_force_wheel1"]
    assert stress["max_abs_exact_period_difference_dB_16_160Hz"] < 0.75
    assert contact["max_abs_exact_period_difference_dB_16_160Hz"] < 0.8
    for x in (stress, contact):
        assert 0.9 <= x["rms_ratio_time_to_frequency"] <= 1.1


def test_short_like_for_like_agrees_band_by_band(short_like_for_like):
    q = {x["name"]: x for x in short_like_for_like.summary["quantities"]}
    stress, contact = q["inner_stress_bottom_axle1"], q["contact_force_wheel1"]
    # measured on main (dt 2e-4, linear profile interpolation): exact-period residual <= 0.45 dB for the
    # stress (time integration at the ~100 Hz trough) and <= 0.65 dB for the contact force (16-160 Hz;
    # interpolation images aliased by the 2500 Hz record); the Welch estimate of 5 s adds noise
    assert stress["max_abs_exact_period_difference_dB_16_160Hz"] < 0.6
    assert contact["max_abs_exact_period_difference_dB_16_160Hz"] < 0.8
    for x in (stress, contact):
        assert 0.9 <= x["rms_ratio_time_to_frequency"] <= 1.1
        for b in x["bands"]:
            if 16 <= b["center_Hz"] <= 170:
                assert b["time_ci_dB"][0] - 0.6 <= b["difference_dB"] <= b["time_ci_dB"][1] + 0.6, b
    # the input itself: exact line powers of the realisation equal the spectrum's band integrals
    assert q["roughness_wheel1"]["max_abs_exact_period_difference_dB_16_160Hz"] < 0.02


def test_compare_json_shape(short_like_for_like):
    s = short_like_for_like.summary
    assert {"settings", "quantities", "tracks"} <= set(s)
    assert s["settings"]["seeds"] == [1] and s["settings"]["welch"]["segment_s"] == 2.5
    q = s["quantities"][0]
    assert {"name", "bands", "max_abs_difference_dB_16_160Hz", "rms_ratio_time_to_frequency"} <= set(q)
    assert {"center_Hz", "time_dB", "frequency_dB", "difference_dB", "time_ci_dB"} <= set(q["bands"][0])
    assert len(q["bands"]) == len(third_octave_centers(5.0, 200.0)) == 17
    d = s["tracks"]["slab60"]["decay"]
    assert 0 < d["decay_time_s"] < s["settings"]["run_in_s"]      # the run-in outlasts the slowest mode


def test_compare_cli_errors_are_one_line():
    for args in (["--seeds", "0"], ["--duration", "3", "--run-in", "2"], ["--track", "slab60,slab60"]):
        p = subprocess.run([sys.executable, "-m", "metro_exudyn.cli", "compare", *args], capture_output=True, text=True)
        assert p.returncode == 2 and p.stderr.count("\n") == 1, (args, p.stderr)


@pytest.mark.slow
def test_must_show_like_for_like_three_tracks():
    """Issue 6 must-show with compare's defaults (3 seeds x 10 s per track, about 1-2 min), the
    frequency model with exactly the ride's damping."""
    ride_damping = CompareSettings().damping
    c = compare(CompareSettings(tracks=("slab60", "slab20", "booted"), frequency_damping=ride_damping))
    for q in c.summary["quantities"]:
        if q["name"] in ("inner_stress_bottom_axle1", "contact_force_wheel1"):
            assert q["max_abs_difference_dB_16_160Hz"] <= 1.5, (q["track"], q["name"])
            assert 0.9 <= q["rms_ratio_time_to_frequency"] <= 1.1, (q["track"], q["name"])
    for dom in ("time_domain", "frequency_domain"):
        r = c.summary["track_ratios_at_peak"][dom]
        assert r["order_largest_first"] == ["slab60", "booted", "slab20"]
        assert 1.1 <= r["slab60_to_booted"] <= 3.0 and 1.4 <= r["slab60_to_slab20"] <= 4.0


@pytest.mark.slow
def test_compare_cli_model_form_writes_files(tmp_path):
    out = tmp_path / "c"
    p = subprocess.run([sys.executable, "-m", "metro_exudyn.cli", "compare", "--model-form", "--seeds", "1",
                        "--json", "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    q = s["quantities"][0]
    dec = q["decomposition_dB"]
    total = np.array([b["difference_dB"] for b in q["bands"]])
    assert np.allclose(sum(np.array(v) for v in dec.values()), total, atol=1e-9)
    for name in ("summary.json", "bands_slab60.csv", "bands_slab60.png", "psd_overlay_slab60.png"):
        assert (out / name).is_file()


def test_like_for_like_frequency_damping_follows_the_ride():
    """Under the viscous ride the frequency model uses the same dashpots; under the Maxwell ride
    the paper's hysteretic damping (issue 18: no viscous switch); --frequency-damping overrides."""
    assert CompareSettings().spec.damping == "viscous"
    assert CompareSettings(damping="maxwell").spec.damping == "hysteretic"
    assert CompareSettings(damping="maxwell", frequency_damping="maxwell").spec.damping == "maxwell"
    assert CompareSettings(damping="viscous", frequency_damping="hysteretic").spec.damping == "hysteretic"
    assert CompareSettings(mode="model-form").spec.damping == "hysteretic"
