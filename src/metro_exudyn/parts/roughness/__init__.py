"""Vertical rail roughness: AAR (FRA) track-class spectra, corrugation bands, realisations, CSV input.

One job a module:

- :mod:`~metro_exudyn.parts.roughness.psd`: the spectra (AAR track classes, paper §4.1; 1/3-octave
  bands by wavelength, paper §4.3 / Fig. 11), the wavelength band of a realisation, the corrugation
  band levels over a background;
- :mod:`~metro_exudyn.parts.roughness.realisation`: seeded random-phase realisations (Shinozuka &
  Jan 1972) and profiles evaluated anywhere along the rail;
- :mod:`~metro_exudyn.parts.roughness.near_periodic`: drifting-phase sinusoids for near-periodic
  corrugation;
- :mod:`~metro_exudyn.parts.roughness.files`: model files and measured spectra and profiles from CSV.

Everything public is importable from here (``from metro_exudyn.parts.roughness import load_roughness``).
Conventions (SI inside): S(Omega) in m^2/(rad/m), one-sided; S_f = 2 pi S / v [m^2/Hz] at speed v.
"""
from metro_exudyn.parts.roughness.files import (
    CSV_FORMATS,
    PROFILE_COLUMNS,
    SPECTRUM_COLUMNS,
    load_profile_csv,
    load_roughness,
    load_spectrum_csv,
    open_roughness,
    open_spectrum,
)
from metro_exudyn.parts.roughness.psd import (
    DEFAULT_F_MAX_HZ,
    DEFAULT_F_MIN_HZ,
    LEVEL_UNIT,
    POINTS_PER_WAVELENGTH,
    REALISATIONS,
    AarPsd,
    BandPsd,
    RoughnessSpec,
    WavelengthBand,
    corrugation_levels,
    default_band,
    grid_spacing,
)
from metro_exudyn.parts.roughness.realisation import RoughnessProfile, realise, realise_profile

__all__ = ["DEFAULT_F_MIN_HZ", "DEFAULT_F_MAX_HZ", "POINTS_PER_WAVELENGTH", "LEVEL_UNIT", "REALISATIONS",
           "AarPsd", "BandPsd", "WavelengthBand", "default_band", "grid_spacing", "RoughnessSpec",
           "corrugation_levels", "load_roughness", "load_spectrum_csv", "load_profile_csv", "PROFILE_COLUMNS",
           "SPECTRUM_COLUMNS", "CSV_FORMATS", "open_roughness", "open_spectrum", "RoughnessProfile", "realise",
           "realise_profile"]
