"""Spectral post-processing: Welch PSDs, 1/3-octave bands, confidence intervals (metro_exudyn.analysis.spectra)."""
import math

import numpy as np
import pytest

from metro_exudyn.analysis import spectra as sp


def test_third_octave_centres_are_exact_base_ten_and_bands_touch():
    c = sp.third_octave_centers(20.0, 200.0)
    # IEC 61260-1 base ten: f_c = 10^(n/10), n = 13..23 between 20 and 200 Hz
    assert np.allclose(c, 10.0 ** (np.arange(13, 24) / 10.0), rtol=1e-12)
    assert [sp.nominal_center(x) for x in c] == [20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200]
    lo, hi = sp.third_octave_edges(c)
    assert np.allclose(hi[:-1], lo[1:], rtol=1e-12)          # contiguous, no gap or overlap
    assert np.allclose(hi / lo, 10 ** 0.1, rtol=1e-12)       # one third of a decade-based octave


def test_integrate_psd_counts_partial_bins():
    f = np.arange(0.0, 101.0)              # 1 Hz bins
    S = np.ones_like(f)                    # flat 1 unit^2/Hz
    # closed form: mean square = width of the interval, edges inside bins counted in part
    assert sp.integrate_psd(f, S, 10.3, 20.7) == pytest.approx(10.4, rel=1e-12)
    assert sp.integrate_psd(f, S, 50.0, 50.25) == pytest.approx(0.25, rel=1e-12)
    two = np.vstack([S, 3 * S])            # channels along leading axes
    assert np.allclose(sp.integrate_psd(f, two, 10.0, 12.0), [2.0, 6.0])


def test_white_noise_band_power_and_parseval():
    rng = np.random.default_rng(3)
    fs, sigma = 1000.0, 2.0
    x = sigma * rng.standard_normal(60_000)
    p = sp.psd(x, fs, segment_s=1.0)
    # Parseval: the one-sided PSD integrates to the variance (Welch estimate: within 1 %)
    assert sp.integrate_psd(p.f, p.S, 0.0, fs / 2) == pytest.approx(np.var(x), rel=1e-2)
    c = sp.third_octave_centers(20.0, 200.0)
    lo, hi = sp.third_octave_edges(c)
    expected = sigma**2 * (hi - lo) / (fs / 2)      # white noise: S = 2 sigma^2 / fs, one-sided
    ms = sp.band_power(p.f, p.S, c)
    bl = sp.third_octave_levels(p, c, ref=1.0, confidence=0.999)   # 11 bands: no chance misses
    err = sp.to_dB(ms, 1.0) - sp.to_dB(expected, 1.0)
    assert np.all(err > bl.ci_low_dB) and np.all(err < bl.ci_high_dB)
    assert np.max(np.abs(err)) < 0.6
    assert np.allclose(sp.band_rms(p.f, p.S, c) ** 2, ms)


def test_welch_equivalent_averages_hann_half_overlap():
    # Hann at 50 % overlap: rho(1) = sum w(n) w(n + N/2) / sum w^2 = (N/16) / (3N/8) = 1/6
    # (Harris 1978, Table I: 16.7 %); K_eq = K / (1 + 2 (1 - 1/K) rho^2)
    k = 100
    expected = k / (1 + 2 * (1 - 1 / k) / 36)
    assert sp.welch_equivalent_averages(k, 1024, 512) == pytest.approx(expected, rel=2e-3)
    p = sp.psd(np.random.default_rng(0).standard_normal(10_240), 1000.0, nperseg=1024)
    assert p.n_segments == 19 and p.n_avg_equivalent == pytest.approx(
        19 / (1 + 2 * (1 - 1 / 19) / 36), rel=2e-3)


def test_independent_bins_hann():
    # Hann DFT correlation of white noise: |rho_1|^2 = (2/3)^2, |rho_2|^2 = (1/6)^2
    b = 200.0
    expected = b / (1 + 2 * ((1 - 1 / b) * 4 / 9 + (1 - 2 / b) / 36))
    assert sp.independent_bins(b) == pytest.approx(expected, rel=1e-6)
    assert sp.independent_bins(0.3) == 1.0


def test_band_ci_covers_the_true_level_at_the_stated_confidence():
    rng = np.random.default_rng(11)
    fs, trials = 1000.0, 400
    x = rng.standard_normal((trials, 4000))
    p = sp.psd(x, fs, nperseg=256)
    c = np.array([10.0 ** 2.0])                       # the 100 Hz band
    lo, hi = sp.third_octave_edges(c)
    true_dB = sp.to_dB((hi - lo) / (fs / 2), 1.0)     # unit white noise
    est = sp.to_dB(sp.band_power(p.f, p.S, c), 1.0)[:, 0]
    bins = (hi - lo)[0] / (fs / p.nperseg)
    ci_lo, ci_hi = sp.band_ci_dB(p.n_avg_equivalent, bins, 0.95)
    covered = np.mean((true_dB >= est + ci_lo) & (true_dB <= est + ci_hi))
    assert 0.91 <= covered <= 0.985, covered   # binomial sd at 400 trials: 0.011


def test_third_octave_of_a_sine():
    fs, amp = 1024.0, 2.0
    f0 = 10.0 ** 1.8                       # the 63 Hz band centre, not on a bin
    t = np.arange(int(16 * fs)) / fs
    p = sp.psd(amp * np.sin(2 * np.pi * f0 * t), fs, segment_s=4.0)
    c = sp.third_octave_centers(40.0, 100.0)
    ms = sp.band_power(p.f, p.S, c)
    i = int(np.argmin(np.abs(c - f0)))
    assert ms[i] == pytest.approx(amp**2 / 2, rel=0.01)             # closed form: A^2 / 2
    assert np.all(sp.to_dB(np.delete(ms, i), 1) < sp.to_dB(ms[i], 1) - 30)
    assert sp.peak_frequency(p.f, p.S, 40, 100) == pytest.approx(f0, abs=0.05)
    assert sp.rms_from_psd(p.f, p.S, 50, 80) == pytest.approx(amp / math.sqrt(2), rel=0.01)


def test_peak_frequency_interpolates_gaussian_peak_exactly():
    f = np.arange(0.0, 100.0, 1.0)
    S = 10.0 ** (-(f - 41.3) ** 2 / 50.0)                # Gaussian in dB: a parabola
    assert sp.peak_frequency(f, S, 20, 60) == pytest.approx(41.3, abs=1e-9)
    assert sp.peak_frequency(f, S, 20, 60, interpolate=False) == 41.0


def test_dB_conversions():
    assert sp.to_dB(1e-12, sp.ROUGHNESS_REF_M) == pytest.approx(0.0)
    assert sp.to_dB(1e-10, 1e-6) == pytest.approx(20.0)          # 10 um rms -> 20 dB re 1 um
    assert sp.from_dB(20.0, 1e-6) == pytest.approx(1e-10)


def test_profile_third_octave_of_a_sinusoidal_profile():
    v, amp = 25.0, 50e-6                                  # 90 km/h, 50 um amplitude
    f0 = 10.0 ** 1.7                                      # 50 Hz band centre -> wavelength v / f0
    x = np.arange(0.0, 250.0, 0.005)
    bl = sp.profile_third_octave(x, amp * np.sin(2 * np.pi * f0 / v * x), v, 10.0, 200.0)
    i = int(np.argmin(np.abs(bl.center_Hz - f0)))
    # closed form: 10 log10((A^2 / 2) / (1 um)^2) = 30.97 dB
    assert bl.level_dB[i] == pytest.approx(10 * np.log10(amp**2 / 2 / 1e-12), abs=0.05)
    with pytest.raises(ValueError, match="too coarse"):
        sp.profile_third_octave(x[::40], np.zeros(x[::40].size), v, 10.0, 200.0)


# --- one Welch estimator: the fatigue route and the contact transfer give the numbers they gave ----
# before they were folded into spectra.psd (their own scipy.signal.welch / csd calls, kept here as
# the reference): Hann, constant detrend, scipy's default 50 % overlap (nperseg // 2).

def _ride_like_history(n=25_000, fs=2500.0, seed=4):
    """10 s of 'stress' [Pa] at the ride's output rate: a preload, a 58 Hz resonance and noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    return 337e6 + 14e6 * np.sin(2 * np.pi * 57.6 * t + 0.3) + 5e6 * rng.standard_normal(n), fs


def test_fatigue_stress_psd_is_the_former_welch_psd():
    from scipy import signal

    from metro_exudyn.analysis import fatigue as fa
    x, fs = _ride_like_history()
    for segment_s in (2.0, 4.0):                  # the ride's 2 s and the comparison's 4 s segments
        f_ref, p_ref = signal.welch(x, fs=fs, window="hann", nperseg=int(round(segment_s * fs)),
                                    detrend="constant", scaling="density", return_onesided=True)
        f, p = fa.stress_psd(x, fs, segment_s)
        assert np.array_equal(f, f_ref)
        assert np.allclose(p, p_ref, rtol=1e-12, atol=0.0)
    # a record shorter than a segment: one segment of the whole record, as before
    f_ref, p_ref = signal.welch(x[:3000], fs=fs, window="hann", nperseg=3000, detrend="constant")
    assert np.allclose(fa.stress_psd(x[:3000], fs, 2.0)[1], p_ref, rtol=1e-12, atol=0.0)


def test_contact_transfer_is_the_former_csd_over_welch():
    from types import SimpleNamespace

    from scipy import signal

    from metro_exudyn.analysis.ride_summary import contact_transfer
    rng = np.random.default_rng(7)
    fs, n = 2500.0, 30_000
    r = rng.standard_normal((n, 4)) * 1e-4                               # roughness at the wheels [m]
    P = 49.8e3 + 3e8 * np.roll(r, 3, axis=0) + 2e3 * rng.standard_normal((n, 4))   # contact force [N]
    res = SimpleNamespace(fs=fs, t=np.arange(n) / fs, roughness_at_wheels=r, contact_force=P)
    nper = int(round(2.0 * fs))
    _, s_rp = signal.csd(r[:, 1], P[:, 1], fs=fs, nperseg=nper, window="hann", detrend="constant")
    _, s_rr = signal.welch(r[:, 1], fs=fs, nperseg=nper, window="hann", detrend="constant")
    h = contact_transfer(res, 1)
    assert np.allclose(h, s_rp / s_rr, rtol=1e-12, atol=0.0)
    # the H1 estimate finds the 3e8 N/m gain it was built with (delay: phase only)
    assert np.median(np.abs(h[10:-10])) == pytest.approx(3e8, rel=0.05)


def test_cross_psd_of_a_record_with_itself_is_its_psd():
    x, fs = _ride_like_history(n=10_000)
    f, s_xx = sp.cross_psd(x, x, fs, segment_s=2.0)
    p = sp.psd(x, fs, segment_s=2.0)
    assert np.array_equal(f, p.f)
    assert np.allclose(s_xx.real, p.S, rtol=1e-12) and np.allclose(s_xx.imag, 0.0, atol=1e-12 * p.S.max())
    with pytest.raises(ValueError, match="different shapes"):
        sp.cross_psd(x, x[:-1], fs)
