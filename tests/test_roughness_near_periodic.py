"""Near-periodic corrugation (issue 14): same 1/3-octave spectrum as the random-phase realisation,
narrow-band and not Gaussian in the time history."""
import numpy as np
import pytest

from metro_exudyn.parts.roughness import default_band, load_roughness, realise_profile

SPEED = 25.0


@pytest.fixture(scope="module")
def specs():
    return load_roughness("corrugation"), load_roughness("corrugation_near_periodic")


def test_same_bands_as_the_random_phase_model(specs):
    rp, npc = specs
    assert npc.realisation == "near_periodic" and rp.realisation == "random_phase"
    assert npc.bands == rp.bands and npc.aar == rp.aar


def test_band_levels_of_the_realisation_match_the_spectrum(specs):
    from metro_exudyn.analysis.spectra import profile_third_octave, spec_third_octave
    _, spec = specs
    band = default_band(SPEED)
    prof = realise_profile(spec, 1500.0, 1, band)
    x, z = prof.samples()
    lev = profile_third_octave(x, z, SPEED)
    ref = spec_third_octave(spec, SPEED, lev.center_Hz, band)
    sel = (lev.center_Hz >= 31.5) & (lev.center_Hz <= 100.0)   # the corrugation bands that matter
    assert np.max(np.abs(np.asarray(lev.level_dB)[sel] - np.asarray(ref)[sel])) < 1.0


def test_narrow_band_and_not_gaussian(specs):
    rp, npc = specs
    band = default_band(SPEED)
    kurt = {}
    for name, spec in (("random", rp), ("near_periodic", npc)):
        x, z = realise_profile(spec, 1500.0, 2, band).samples()
        # the 0.4 m corrugation: band-pass 0.35-0.45 m by FFT
        Z = np.fft.rfft(z)
        k = np.fft.rfftfreq(z.size, x[1] - x[0])
        Z[(k < 1 / 0.45) | (k > 1 / 0.35)] = 0
        zb = np.fft.irfft(Z, z.size)
        kurt[name] = np.mean(zb**4) / np.mean(zb**2) ** 2
    # Gaussian narrow-band: kurtosis 3; a sinusoid with slowly drifting phase: 1.5
    assert kurt["random"] == pytest.approx(3.0, abs=0.4)
    assert kurt["near_periodic"] < 2.0
