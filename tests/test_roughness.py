"""Roughness spectra, corrugation reconstruction, realisations and CSV input (metro_exudyn.parts.roughness)."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from metro_exudyn.analysis import spectra as sp
from metro_exudyn.model.config import ModelError, resolve_model_file
from metro_exudyn.parts import roughness as rg

V = 25.0                                   # 90 km/h, the paper's speed (§4.1)
# DESIGN.md §2.5: A_v in cm^2 rad/m for classes 1-6, k = 0.25, Omega_c = 0.8245 rad/m
A_V_CM2 = (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339)
K, OMEGA_C = 0.25, 0.8245


@pytest.fixture(scope="module")
def aar5():
    return rg.load_roughness("aar5")


@pytest.fixture(scope="module")
def corr():
    return rg.load_roughness("corrugation")


def aar_cm2(omega, a_v_cm2):
    """The DESIGN.md §2.5 formula in its literature units, cm^2/(rad/m)."""
    return K * a_v_cm2 * OMEGA_C**2 / (omega**2 * (omega**2 + OMEGA_C**2))


# --- spectra and conventions ----------------------------------------------------------------

def test_model_names_resolve():
    assert resolve_model_file("aar5", "roughness").name == "aar5.toml"
    assert resolve_model_file("corrugation", "roughness").name == "corrugation.toml"
    with pytest.raises(ModelError, match="unknown roughness model 'aar7'.*aar1.*corrugation"):
        rg.load_roughness("aar7")


@pytest.mark.parametrize("cls", range(1, 7))
def test_aar_psd_closed_form_in_si(cls):
    s = rg.load_roughness(f"aar{cls}")
    a = A_V_CM2[cls - 1]
    om = np.array([0.1, OMEGA_C, 1.0, 15.7])
    # cm^2 -> m^2: x 1e-4
    assert np.allclose(s.psd_wavenumber(om), 1e-4 * aar_cm2(om, a), rtol=1e-12)
    # at Omega = Omega_c the formula reduces to k A_v / (2 Omega_c^2)
    assert s.psd_wavenumber(OMEGA_C) == pytest.approx(1e-4 * K * a / (2 * OMEGA_C**2), rel=1e-12)


def test_mean_square_closed_form_matches_quadrature(aar5):
    for lo, hi in [(0.05, 0.3), (0.3, 2.0), (50.0, 60.0), (1000.0, 1001.0)]:
        num, _ = quad(lambda o: float(aar5.psd_wavenumber(o)), lo, hi, epsrel=1e-12)
        assert float(aar5.mean_square(lo, hi)) == pytest.approx(num, rel=1e-8)


def test_temporal_and_spatial_conventions(aar5):
    f = np.array([5.0, 58.0, 150.0])
    om = 2 * np.pi * f / V
    # one-sided temporal PSD: S_f = 2 pi / v S(Omega), f = v Omega / 2 pi
    assert np.allclose(aar5.psd_frequency(f, V), 2 * np.pi / V * aar5.psd_wavenumber(om), rtol=1e-12)
    f1, f2 = 40.0, 80.0
    num, _ = quad(lambda x: float(aar5.psd_frequency(x, V)), f1, f2, epsrel=1e-11)
    assert num == pytest.approx(float(aar5.mean_square(2 * np.pi * f1 / V, 2 * np.pi * f2 / V)), rel=1e-8)
    # spatial frequency n = 1/lambda: S_n = 2 pi S(2 pi n), same variance
    n1, n2 = 1.0, 3.0
    num, _ = quad(lambda n: float(aar5.psd_spatial(n)), n1, n2, epsrel=1e-11)
    assert num == pytest.approx(float(aar5.mean_square(2 * np.pi * n1, 2 * np.pi * n2)), rel=1e-8)
    band = rg.default_band(V)
    assert aar5.psd_frequency(300.0, V, band) == 0.0 and aar5.psd_frequency(100.0, V, band) > 0


def test_default_band_and_aar5_rms(aar5):
    b = rg.default_band(V)
    assert (b.min_m, b.max_m) == pytest.approx((V / 250.0, V / 2.0))       # 2-250 Hz
    assert b.frequency_range(V) == pytest.approx((2.0, 250.0))
    num, _ = quad(lambda o: float(aar5.psd_wavenumber(o)), *b.omega_range, epsrel=1e-12, limit=200)
    assert aar5.rms(b) == pytest.approx(math.sqrt(num), rel=1e-8)
    assert rg.grid_spacing(b) == pytest.approx(V / (10 * 250.0))
    with pytest.raises(ModelError, match=r"speed .* \(allowed: > 0\)"):
        rg.default_band(0.0)
    with pytest.raises(ModelError, match="f_min < f_max"):
        rg.default_band(V, 300.0, 250.0)


def test_band_levels_psd_round_trip():
    lam = 10.0 ** (-np.arange(0, 8) / 10.0)          # 1 m .. 0.2 m, exact 1/3-octave
    lev = np.array([30.0, 35.0, 40.0, 38.0, 33.0, 25.0, 20.0, 15.0])
    bp = rg.BandPsd.from_levels(lam, lev)
    e = np.array(bp.omega_edges)
    # PSD in a band = mean square / wavenumber bandwidth; integrating it back gives the level
    assert np.allclose(sp.to_dB(bp.mean_square(e[:-1], e[1:]), 1e-6), lev, atol=1e-10)
    om_mid = np.sqrt(e[:-1] * e[1:])
    assert np.allclose(bp.psd(om_mid) * np.diff(e), sp.from_dB(lev, 1e-6), rtol=1e-12)
    assert bp.psd(e[0] * 0.99) == 0.0 and bp.psd(e[-1] * 1.01) == 0.0
    # at v = 1 m/s, f = 1/lambda: the wavelength bands are the exact frequency bands
    spec = rg.RoughnessSpec("t", "", "", bands=bp)
    assert np.allclose(sp.spec_third_octave(spec, 1.0, 1.0 / lam), lev, atol=1e-9)


# --- corrugation --------------------------------------------------------------------------

def test_corrugation_levels_reproduce_their_reconstruction(corr, aar5):
    r = corr.reconstruction
    assert r["speed_m_s"] == V
    # the shape from the offsets, the level shifted once against the paper's 20 dB stress gain
    lev = rg.corrugation_levels(aar5.aar, corr.bands.wavelength_m, r["total_over_background_dB"]) + r["level_shift_dB"]
    assert np.allclose(lev, corr.bands.level_dB, atol=0.006)        # stored rounded to 0.01 dB
    assert corr.aar == aar5.aar                                      # AAR5 background


def test_corrugation_band_content_vs_aar5_at_90kmh(corr, aar5):
    c = sp.third_octave_centers(20.0, 200.0)
    off = sp.spec_third_octave(corr, V, c) - sp.spec_third_octave(aar5, V, c)
    # paper: "considerably larger, especially above 20 Hz": the corrugation exceeds the background in
    # every band (total > 3 dB above AAR5) and by far near the peak (the level itself is fitted to the
    # 20 dB stress gain, tests/test_corrugation_reconstruction.py; the shape's offsets were chosen
    # >= 7 dB before that fit, 5.4 dB after it in the 20 Hz band)
    assert np.all(off > 3.0)
    assert np.all(off[(c >= 45) & (c <= 71)] >= 15.0)
    # paper: peak near 60 Hz (wavelength ~0.42 m at 90 km/h): the highest band above 30 Hz is 63 Hz
    tot, above = sp.spec_third_octave(corr, V, c), c > 30
    assert sp.nominal_center(c[above][np.argmax(tot[above])]) == 63


def test_corrugation_realisation_40_80_hz_above_aar5(corr, aar5):
    b = rg.default_band(V)
    out = {}
    for name, s in (("aar5", aar5), ("corr", corr)):
        x, z = rg.realise(s, 500.0, 4, b)
        p = sp.psd(z, V / x[1], segment_s=1.0)
        out[name] = float(sp.integrate_psd(p.f, p.S, 40.0, 80.0))
    ms = lambda s: float(s.mean_square(2 * np.pi * 40 / V, 2 * np.pi * 80 / V))
    # the realisation carries the spectrum's 40-80 Hz excess over AAR5 (18.1 dB in roughness)
    assert 10 * np.log10(out["corr"] / out["aar5"]) == pytest.approx(10 * np.log10(ms(corr) / ms(aar5)), abs=0.5)


# --- realisations -------------------------------------------------------------------------

def test_realisation_variance_equals_integrated_psd(aar5, corr):
    b = rg.default_band(V)
    for s in (aar5, corr):
        x, z = rg.realise(s, 600.0, 1, b)
        assert x[1] == pytest.approx(rg.grid_spacing(b))
        assert x[-1] + x[1] >= 600.0
        # exact amplitudes: the variance over the period is the band integral of S
        assert np.var(z) == pytest.approx(float(s.mean_square(*b.omega_range)), rel=1e-9)


def test_realisation_spectrum_matches_analytical_bands(corr):
    b = rg.default_band(V)
    x, z = rg.realise(corr, 1000.0, 2, b)
    bl = sp.profile_third_octave(x, z, V, 5.0, 200.0)
    ana = sp.spec_third_octave(corr, V, bl.center_Hz, band=b)
    err = bl.level_dB - ana
    assert np.all(err > bl.ci_low_dB - 0.2) and np.all(err < bl.ci_high_dB + 0.2)
    assert np.max(np.abs(err[bl.center_Hz > 20])) < 0.4


def test_realisation_is_gaussian_and_seeded(aar5):
    b = rg.default_band(V, 10.0, 250.0)
    x1, z1 = rg.realise(aar5, 1000.0, 7, b)
    _, z1b = rg.realise(aar5, 1000.0, 7, b)
    _, z2 = rg.realise(aar5, 1000.0, 8, b)
    assert np.array_equal(z1, z1b)                      # same seed, same realisation
    assert abs(np.corrcoef(z1, z2)[0, 1]) < 0.1         # another seed, another realisation
    # Gaussian: kurtosis 3.  One realisation scatters (+-0.12 for this band, measured over
    # seeds 0-7), so the mean over 8 seeds is tested: within 0.15 of 3.
    kurt = [np.mean(z**4) / np.var(z) ** 2 for z in (rg.realise(aar5, 1000.0, s, b)[1] for s in range(8))]
    assert np.mean(kurt) == pytest.approx(3.0, abs=0.15)


def test_realise_rejects_bad_arguments(aar5):
    b = rg.default_band(V)
    with pytest.raises(ModelError, match=r"grid spacing 0.02 m .*<= 0.01 m"):
        rg.realise(aar5, 100.0, 1, b, dx=0.02)
    with pytest.raises(ModelError, match=r"length 10 m .*>= longest wavelength 12.5 m"):
        rg.realise(aar5, 10.0, 1, b)
    with pytest.raises(ModelError, match="seed"):
        rg.realise(aar5, 100.0, -1, b)


def test_profile_interpolation_and_wrap(aar5):
    b = rg.default_band(V)
    p = rg.realise_profile(aar5, 200.0, 3, b)
    xs, zs = p.samples()
    assert np.allclose(p(xs[:50]), zs[:50])
    q = np.array([0.123, 17.5, 150.0])
    assert np.allclose(p(q + p.period_m), p(q)) and np.allclose(p(q - 3 * p.period_m), p(q))
    # 10 points per shortest wavelength: linear interpolation of that sine loses <= 5 %,
    # cubic < 0.5 % (closed form: mid-point value cos(pi/10) = 0.951 for linear)
    lam = b.min_m
    x = np.arange(0.0, 20 * lam + 1e-12, rg.grid_spacing(b))
    for kind, tol in (("linear", 0.05), ("cubic", 0.005)):
        prof = rg.RoughnessProfile(x, np.sin(2 * np.pi * x / lam), periodic=False, kind=kind)
        xq = np.linspace(lam, 19 * lam, 2001)
        assert np.max(np.abs(prof(xq) - np.sin(2 * np.pi * xq / lam))) < tol
    with pytest.raises(ValueError, match="outside the profile"):
        rg.RoughnessProfile(x, x, periodic=False)(x[-1] + 1.0)


# --- CSV input ----------------------------------------------------------------------------

def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_profile_csv_good(tmp_path):
    x = np.arange(0.0, 30.0, 0.005)
    body = "# measured on track X\nx_m,z_m\n" + "\n".join(f"{a:.4f},{1e-4 * np.sin(a):.6e}" for a in x)
    prof = rg.load_profile_csv(write(tmp_path, "profile.csv", body), speed_m_s=V)
    assert prof(np.pi / 2) == pytest.approx(1e-4, rel=1e-3) and not prof.periodic
    assert isinstance(rg.open_roughness(tmp_path / "profile.csv"), rg.RoughnessProfile)


@pytest.mark.parametrize("body, message", [
    ("x_m,z_m\n0,0\n0.01,nan\n", r"profile.csv: line 3, z_m: NaN not allowed"),
    ("x_m,z_m\n0,0\n0.01,inf\n", r"profile.csv: line 3, z_m: infinite value not allowed"),
    ("x_m,z_m\n0,0\n0.01,0\n0.005,0\n", r"profile.csv: line 4, x_m: 0.005 not greater than previous 0.01 \(allowed: strictly increasing\)"),
    ("x_m,z_m\n0,0\n0,0\n", r"line 3, x_m: 0 not greater than previous 0"),
    ("x_m,z_m\n0,0\n0.01,abc\n", r"line 3, z_m: 'abc' is not a number"),
    ("x,z\n0,0\n", r"profile.csv: line 1: header x,z \(allowed: exactly x_m,z_m\)"),
    ("x_m,z_m\n0,0\n", r"1 data row \(allowed: at least 2\)"),
    ("x_m,z_m\n0,0,1\n", r"line 2: 3 fields \(allowed: 2"),
    ("", r"empty file"),
    ("x_m,z_m\n0,0\n0.01,0\n0.05,0\n", r"line 4, x_m: spacing 0.04 m too coarse for 250 Hz at 25 m/s \(allowed: <= 0.01 m"),
])
def test_profile_csv_bad(tmp_path, body, message):
    p = write(tmp_path, "profile.csv", body)
    with pytest.raises(ModelError, match=message):
        rg.load_profile_csv(p, speed_m_s=V)


def test_spectrum_csv_good(tmp_path, aar5):
    lam = 10.0 ** (-np.arange(2, 8) / 10.0)
    lev = [40.0, 42.0, 45.0, 41.0, 35.0, 30.0]
    body = "wavelength_m,level_dB_re_1um\n" + "\n".join(f"{a},{b}" for a, b in zip(lam, lev))
    s = rg.load_spectrum_csv(write(tmp_path, "spec.csv", body))
    assert np.allclose(s.bands.level_dB, lev) and s.aar is None
    assert rg.load_spectrum_csv(tmp_path / "spec.csv", background="aar5").aar == aar5.aar
    assert isinstance(rg.open_roughness(tmp_path / "spec.csv"), rg.RoughnessSpec)
    # nominal labels (0.63, 0.5, 0.4 m) are accepted as 1/3 octave
    s2 = rg.load_roughness(write(tmp_path, "nom.csv", "wavelength_m,level_dB_re_1um\n0.63,1\n0.5,2\n0.4,3\n"))
    assert len(s2.bands.psd_values) == 3


@pytest.mark.parametrize("body, message", [
    ("wavelength_m,level_dB_re_1um\n0.5,10\n-0.4,12\n", r"spec.csv: line 3, wavelength_m: -0.4 out of range \(allowed: > 0\)"),
    ("wavelength_m,level_dB_re_1um\n0.5,10\n0.4,nan\n", r"spec.csv: line 3, level_dB_re_1um: NaN not allowed"),
    ("wavelength_m,level_dB_re_1um\n0.5,10\n0.25,12\n", r"line 3, wavelength_m: 0.25 is not 1/3 octave from 0.5 \(allowed ratio 1.199..1.322\)"),
    ("wavelength_m,level_dB_re_1um\n0.5,10\n0.4,12\n0.5,3\n", r"line 4, wavelength_m: 0.5 breaks the order"),
    ("wavelength,level\n0.5,10\n", r"header wavelength,level \(allowed: exactly wavelength_m,level_dB_re_1um\)"),
])
def test_spectrum_csv_bad(tmp_path, body, message):
    p = write(tmp_path, "spec.csv", body)
    with pytest.raises(ModelError, match=message):
        rg.load_spectrum_csv(p)


def test_band_toml_without_background(tmp_path):
    text = resolve_model_file("corrugation", "roughness").read_text().replace('background = "aar5"\n', "")
    s = rg.load_roughness(write(tmp_path, "bands_only.toml", text))
    assert s.aar is None and len(s.bands.level_dB) == 17
    assert s.psd_wavenumber(2 * np.pi / 20.0) == 0.0          # 20 m: outside the bands, no background


def test_bad_roughness_toml(tmp_path):
    good = (resolve_model_file("corrugation", "roughness")).read_text()
    bad = good.replace('background = "aar5"', 'background = "corrugation"')
    with pytest.raises(ModelError, match="background.*cannot itself have a background|not an AAR"):
        rg.load_roughness(write(tmp_path, "c1.toml", bad))
    bad = good.replace('unit = "dB re 1e-6 m"', 'unit = "dB"')
    with pytest.raises(ModelError, match=r"c2.toml: bands.level: unit must be \"dB re 1e-6 m\""):
        rg.load_roughness(write(tmp_path, "c2.toml", bad))
    aar = resolve_model_file("aar5", "roughness").read_text().replace("0.2095e-4", "-1")
    with pytest.raises(ModelError, match=r"a3.toml: aar.A_v: value -1 m\^2\*rad/m out of range \(allowed: > 0\)"):
        rg.load_roughness(write(tmp_path, "a3.toml", aar))


def test_fig11_plot_writes_a_png(tmp_path, aar5, corr):
    from metro_exudyn.output.figures.roughness import RoughnessCurve, third_octave_roughness
    b = rg.default_band(V)
    c = sp.third_octave_centers(2.5, 200.0)
    x, z = rg.realise(corr, 200.0, 1, b)
    bl = sp.profile_third_octave(x, z, V, 2.5, 200.0)
    curves = [RoughnessCurve("AAR5 (analytical)", c, sp.spec_third_octave(aar5, V, c, band=b)),
              RoughnessCurve("corrugation (realisation)", bl.center_Hz, bl.level_dB, False,
                             bl.ci_low_dB, bl.ci_high_dB)]
    out = tmp_path / "fig11.png"
    third_octave_roughness(out, curves, V, note="test")
    assert out.stat().st_size > 10_000


def test_split_package_keeps_every_public_name_and_each_module_has_one_job():
    """parts/roughness is a package (spectra, realisations, file input): the names the rest of the code
    imports from ``metro_exudyn.parts.roughness`` are all still there, each from its own module."""
    import importlib
    from pathlib import Path
    public = {"DEFAULT_F_MIN_HZ", "DEFAULT_F_MAX_HZ", "POINTS_PER_WAVELENGTH", "LEVEL_UNIT", "REALISATIONS", "AarPsd",
              "BandPsd", "WavelengthBand", "default_band", "grid_spacing", "RoughnessSpec", "load_roughness",
              "corrugation_levels", "load_spectrum_csv", "load_profile_csv", "PROFILE_COLUMNS", "SPECTRUM_COLUMNS",
              "CSV_FORMATS", "open_roughness", "open_spectrum", "RoughnessProfile", "realise", "realise_profile"}
    assert set(rg.__all__) == public and all(hasattr(rg, n) for n in public)
    home = {"AarPsd": "psd", "RoughnessSpec": "psd", "corrugation_levels": "psd", "realise": "realisation",
            "RoughnessProfile": "realisation", "load_roughness": "files", "open_roughness": "files"}
    for name, module in home.items():
        assert getattr(rg, name) is getattr(importlib.import_module(f"metro_exudyn.parts.roughness.{module}"), name)
    for path in Path(rg.__file__).parent.glob("*.py"):
        assert len(path.read_text().splitlines()) <= 300, path.name


def test_periodic_uniform_cubic_is_the_periodic_cubic_spline():
    """The FFT-built B-spline interpolant of a realisation equals scipy's periodic CubicSpline (the
    periodic C2 cubic through the points is unique), at the samples and between them."""
    import numpy as np
    from scipy.interpolate import CubicSpline

    from metro_exudyn.parts.roughness.realisation import PeriodicUniformCubic
    rng = np.random.default_rng(3)
    n, dx = 1001, 0.013
    z = rng.standard_normal(n)
    x = 2.0 + np.arange(n) * dx
    ref = CubicSpline(np.append(x, x[0] + n * dx), np.append(z, z[0]), bc_type="periodic")
    f = PeriodicUniformCubic(x[0], dx, z)
    q = np.append(rng.uniform(x[0], x[0] + n * dx, 20000), x)
    assert np.max(np.abs(f(q) - ref(q))) <= 1e-12 * np.max(np.abs(z))
    assert np.allclose(f(x), z, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["linear", "cubic"])
def test_realisation_on_its_grid_is_the_periodic_profile_of_its_samples(aar5, kind):
    """RoughnessProfile.on_grid (what realise_profile builds: the grid k dx not held) gives the
    profile the general periodic constructor gives from the same samples, bit for bit."""
    b = rg.default_band(V)
    x, z = rg.realise(aar5, 300.0, 5, b)
    general = rg.RoughnessProfile(x, z, periodic=True, period_m=x[1] * x.size, kind=kind)
    grid = rg.realise_profile(aar5, 300.0, 5, b, kind=kind)
    q = np.random.default_rng(1).uniform(-500.0, 900.0, 5000)
    np.testing.assert_array_equal(grid(q), general(q))
    for a, c in zip(grid.samples() + (grid.x, grid.z), general.samples() + (general.x, general.z)):
        np.testing.assert_array_equal(a, c)
    assert (grid.x_min, grid.x_max, grid.period_m) == (general.x_min, general.x_max, general.period_m)
    assert grid.max_spacing_m == pytest.approx(general.max_spacing_m, rel=1e-12)


def test_a_long_ride_s_realisation_is_built_and_held_in_a_few_arrays_of_its_length(aar5):
    """A 450 s ride's profile (11 km, 1.15 million points): held, its samples and the spline's
    coefficients (2 arrays of n); built with at most 4 arrays of n at a time (the lines a block at a
    time; all at once the temporaries took 7.5 arrays of n and the profile held 3)."""
    import tracemalloc
    b = rg.default_band(V)
    length = 450.0 * V + 30.0
    tracemalloc.start()
    p = rg.realise_profile(aar5, length, 1, b, kind="cubic")
    held, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    array = 8.0 * p.samples()[1].size
    assert p.samples()[1].size > 1_000_000
    assert held <= 2.1 * array, held / array
    assert peak <= 4.0 * array, peak / array
