"""The result of :func:`metro_exudyn.compare`: time domain against frequency domain, band by band."""
from __future__ import annotations

from pathlib import Path

from metro_exudyn.api.values import Spectrum, check_choice
from metro_exudyn.model.config import ModelError


class CompareRun:
    """PSDs of the ride (averaged over seeds) and of the frequency model on the same model,
    roughness spectrum and speed, compared in 1/3-octave bands 5-200 Hz with the time domain's
    chi-square confidence interval.

    Quantities: "inner_stress_bottom_axle1", "inner_stress_top_axle1", "outer_stress_bottom_axle1"
    (1.2 coils from the end), "contact_force_wheel1", "roughness_wheel1".

    Attributes
    ----------
    comparison : metro_exudyn.studies.compare.Comparison
    """

    def __init__(self, comparison):
        self.comparison = comparison

    def __repr__(self) -> str:
        st = self.summary["settings"]
        return f"CompareRun({st['mode']}, {', '.join(st['tracks'])}, {st['speed_km_per_h']:g} km/h)"

    @property
    def summary(self) -> dict:
        """What ``metro-exudyn compare --json`` prints."""
        return self.comparison.summary

    @property
    def tracks(self) -> list[str]:
        return list(self.summary["settings"]["tracks"])

    @property
    def quantities(self) -> list[str]:
        return list(dict.fromkeys(q["name"] for q in self.summary["quantities"]))

    def quantity(self, name: str = "inner_stress_bottom_axle1", track: str | None = None) -> dict:
        """The comparison record of a quantity on a track (default: the first): ``bands`` (center_Hz,
        time_dB, frequency_dB, difference_dB, time_ci_dB, ...), ``max_abs_difference_dB_16_160Hz``,
        ``rms_ratio_time_to_frequency``, ``rms_time``, ``rms_frequency`` [``rms_unit``]."""
        track = self.tracks[0] if track is None else check_choice(track, self.tracks, "track")
        check_choice(name, self.quantities, "quantity")
        return next(q for q in self.summary["quantities"] if (q["name"], q["track"]) == (name, track))

    def bands(self, name: str = "inner_stress_bottom_axle1", track: str | None = None) -> dict:
        """Band table as arrays: center_Hz, time_dB, frequency_dB, difference_dB (dB re the
        quantity's ``level_reference``: 1 MPa, 1 N or 1 µm)."""
        import numpy as np
        rows = self.quantity(name, track)["bands"]
        return {k: np.array([b[k] for b in rows]) for k in ("center_Hz", "time_dB", "frequency_dB", "difference_dB")}

    def max_abs_difference_dB(self, name: str = "inner_stress_bottom_axle1", track: str | None = None) -> float:
        """Largest |time - frequency| band level difference [dB] over the 16-160 Hz bands."""
        return self.quantity(name, track)["max_abs_difference_dB_16_160Hz"]

    def time_psd(self, name: str = "inner_stress_bottom_axle1", track: str | None = None) -> Spectrum:
        """The time domain's seed-averaged Welch PSD [SI unit²/Hz]."""
        q = self.quantity(name, track)
        p = self.comparison.time_psd[(q["track"], name)]
        return Spectrum(p.f, p.S, _si_unit(name), q["label"])

    def frequency_psd(self, name: str = "inner_stress_bottom_axle1", track: str | None = None) -> Spectrum:
        """The frequency model's PSD [SI unit²/Hz] on its refined grid."""
        q = self.quantity(name, track)
        f, S = self.comparison.frequency_psd[(q["track"], name)]
        return Spectrum(f, S, _si_unit(name), q["label"])

    def write(self, out_dir: str | Path, force: bool = False) -> dict:
        """Write the files of ``metro-exudyn compare --out DIR`` (summary.json, band tables and PSDs
        per track, overlay figures), whole or not at all.  Returns {name: file name}."""
        from metro_exudyn.output.compare_files import write_outputs
        from metro_exudyn.output.files import check_out_dir, write_run_dir
        from metro_exudyn.studies.compare import Comparison
        out = check_out_dir(out_dir, force)
        if out is None:
            raise ModelError("out_dir: a directory is needed")
        c = self.comparison
        copy = Comparison(c.settings, dict(c.summary), c.time_psd, c.frequency_psd, c.steps)
        write_run_dir(out, force, copy.summary, lambda d: write_outputs(d, copy))
        return copy.summary["files"]

    def figures(self, out_dir: str | Path, force: bool = False) -> dict:
        """Draw the PSD and band overlays of every track into ``out_dir``."""
        from metro_exudyn.output.compare_files import write_figures
        from metro_exudyn.output.files import staged_dir
        with staged_dir(Path(out_dir), force) as d:
            return write_figures(d, self.comparison)


def _si_unit(name: str) -> str:
    from metro_exudyn.studies.compare import QUANTITIES
    kind = next(q.kind for q in QUANTITIES if q.name == name)
    return {"stress": "Pa", "contact": "N", "roughness": "m"}[kind]
