"""The corrugation level from one paper statement (Zhou et al. 2019, §4.3).

The paper states that its (linear, frequency-domain) model gives about 20 dB (10 times) more inner
spring stress between 40 and 80 Hz on the corrugated rail than under AAR5, on slab60 at 90 km/h.
The corrugation spectrum (Fig. 11) is missing; its shape over the 1/3-octave bands is a
reconstruction (models/roughness/corrugation.toml) and its overall level is fitted here to that one
statement, in the paper's own model (hysteretic damping, infinite rail, linearised contact; inner
spring 1.2 coils from the bottom, axle box 1).  The time-domain gain with Hertz contact and the
contact-loss fraction are then predictions, not fits.

The model is linear in the roughness PSD: with A and C the 40-80 Hz stress mean squares under the
background and under the corrugation component alone, a uniform level shift s [dB] of the component
gives the gain G = 10 log10(1 + 10^(s/10) C / A), so s = 10 log10((10^(G/10) - 1) A / C), exactly.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from metro_exudyn.analysis.spectra import integrate_psd
from metro_exudyn.parts.roughness import BandPsd, RoughnessSpec, default_band

PAPER_GAIN_DB = 20.0
BAND_HZ = (40.0, 80.0)
SPEED = 25.0                  # m/s, 90 km/h (paper §4.1)
TRACK = "slab60"
STRESS_KEY = "stress_axle1_inner_bottom_Pa2_per_Hz"


def _band_mean_square(vehicle, track, spec: RoughnessSpec) -> float:
    from metro_exudyn.studies.frequency_study import compute_track
    r = compute_track(vehicle, track, spec, SPEED, "hysteretic", "analytical", default_band(SPEED))
    return float(integrate_psd(r["psd"]["frequency_Hz"], r["psd"][STRESS_KEY], *BAND_HZ))


def frequency_domain_gain(vehicle, corrugation: RoughnessSpec) -> float:
    """40-80 Hz inner-spring stress, corrugation over its background alone [dB], paper's model."""
    from metro_exudyn.parts.track import load_track
    track = load_track(TRACK)
    background = replace(corrugation, bands=None)
    return 10.0 * math.log10(_band_mean_square(vehicle, track, corrugation) / _band_mean_square(vehicle, track, background))


def level_shift_for_gain(vehicle, corrugation: RoughnessSpec, gain_dB: float = PAPER_GAIN_DB) -> dict:
    """The uniform shift of the corrugation band levels that gives ``gain_dB`` (closed form)."""
    from metro_exudyn.parts.track import load_track
    track = load_track(TRACK)
    A = _band_mean_square(vehicle, track, replace(corrugation, bands=None))
    total = _band_mean_square(vehicle, track, corrugation)
    C = total - A
    shift = 10.0 * math.log10((10.0 ** (gain_dB / 10.0) - 1.0) * A / C)
    levels = tuple(float(x) + shift for x in corrugation.bands.level_dB)
    shifted = replace(corrugation, bands=BandPsd.from_levels(corrugation.bands.wavelength_m, levels))
    return {"gain_before_dB": 10.0 * math.log10(total / A), "shift_dB": shift,
            "levels_dB": np.round(levels, 2), "gain_after_dB": frequency_domain_gain(vehicle, shifted)}
