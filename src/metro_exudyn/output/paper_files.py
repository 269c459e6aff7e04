"""The paper study's files: every figure's analogue (PNG), report.md and summary.json."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from metro_exudyn.model.bands import rms_label
from metro_exudyn.model.units import KMH
from metro_exudyn.studies.paper import TRACKS, Study


def write_figures(st: Study, d) -> dict:
    """Every figure's analogue (PNG) into directory d; returns name -> file."""
    from metro_exudyn.analysis.spectra import profile_third_octave, spec_third_octave
    from metro_exudyn.output.figures.frequency import fig10
    from metro_exudyn.output.figures.ride import contact_psd_figure, stress_along_figure, stress_psd_figure
    from metro_exudyn.output.figures.roughness import RoughnessCurve, third_octave_roughness
    from metro_exudyn.output.figures.spring import plot_dynamic_stiffness
    from metro_exudyn.output.figures.track import receptance_figure
    from metro_exudyn.output.frequency_files import write_outputs as write_frequency
    from metro_exudyn.parts.roughness import load_roughness
    from metro_exudyn.parts.track import load_track
    from metro_exudyn.solvers.vehicle_response import linear_vehicle, wheel_point_receptance
    from metro_exudyn.studies.compare import track_ratios_at_peak
    from metro_exudyn.studies.track_study import FREQUENCY_HZ, track_result
    files = {}
    plot_dynamic_stiffness(st.spring["dyn"], st.spring["set"], d / "fig3_dynamic_stiffness.png")
    files["Fig. 3 spring dynamic stiffness"] = "fig3_dynamic_stiffness.png"
    v = st.frequency["vehicle"]
    lv = linear_vehicle(v)
    f = FREQUENCY_HZ
    wheel = lambda x: wheel_point_receptance(lv, x)
    res = {t: track_result(load_track(t), f, wheel, v.wheel_x) for t in TRACKS}
    receptance_figure(d / "fig5_receptances.png", f, {t: np.abs(r["analytical"]) for t, r in res.items()},
                      {t: np.abs(r["modal"]) for t, r in res.items()}, np.abs(wheel(f)), "wheel: vehicle model",
                      {t: r["p2_frequency_Hz"] for t, r in res.items()},
                      {t: r["track"].paper_p2_frequency for t, r in res.items()})
    files["Fig. 5 receptances"] = "fig5_receptances.png"
    fdir = d / "frequency_domain"
    fdir.mkdir()
    for k, name in write_frequency(fdir, st.frequency).items():
        if name.endswith(".png"):
            files[f"frequency domain {k}"] = f"frequency_domain/{name}"
    ride = st.rides[("slab60", "aar5")]
    psd = ride["psd"]
    fr = psd["frequency_Hz"]
    case = f"slab60, AAR5, {st.settings.speed / KMH:.0f} km/h, Hertz contact"
    curves = {f"{sp} {end}": (psd[f"stress_axle1_{sp}_{end}_Pa2_per_Hz"], {"color": "C0" if sp == "inner" else "C1"})
              for sp in ("inner", "outer") for end in ("bottom", "top")}
    stress_psd_figure(d / "fig7_stress_psd_time_domain.png", fr, curves, f"Time domain: stress at 1.2 coils, axle box 1 — {case}")
    along = {sp: (ride["records"]["stress_along_spring"][sp]["coils_from_bottom"],
                  ride["records"]["stress_along_spring"][sp]["rms_dynamic_MPa"]) for sp in ("inner", "outer")}
    stress_along_figure(d / "fig8_stress_along_spring_time_domain.png", along,
                        f"Time domain: dynamic stress ({rms_label()}) along the springs, axle box 1\n{case}", v.spring_set.inner.total_coils)
    contact_psd_figure(d / "fig9_contact_force_time_domain.png", fr,
                       {t: (st.rides[(t, "aar5")]["psd"]["contact_wheel1_N2_per_Hz"], {"color": f"C{i}"})
                        for i, t in enumerate(TRACKS)},
                       "Time domain: contact force, wheel 1, AAR5", {t: res[t]["track"].paper_p2_frequency for t in TRACKS})
    spectra_t = {t: st.rides[(t, "aar5")]["psd"]["stress_axle1_inner_bottom_Pa2_per_Hz"] for t in TRACKS}
    fig10(d / "fig10_inner_stress_tracks_time_domain.png", fr, spectra_t,
          "Time domain: inner spring, 1.2 coils from the bottom, axle box 1, AAR5",
          track_ratios_at_peak({t: (fr, S) for t, S in spectra_t.items()}))
    files.update({"Fig. 7 (time domain)": "fig7_stress_psd_time_domain.png",
                  "Fig. 8 (time domain)": "fig8_stress_along_spring_time_domain.png",
                  "Fig. 9 (time domain)": "fig9_contact_force_time_domain.png",
                  "Fig. 10 (time domain)": "fig10_inner_stress_tracks_time_domain.png"})
    curves = []
    for colour, rough in (("C0", "aar5"), ("C3", "corrugation")):
        r = st.rides[("slab60", rough)]
        x, z = r["profile"]
        lev = profile_third_octave(x, z, st.settings.speed)
        curves.append(RoughnessCurve(f"{rough} realisation", lev.center_Hz, lev.level_dB, analytical=False, color=colour))
        curves.append(RoughnessCurve(f"{rough} spectrum", lev.center_Hz,
                                     spec_third_octave(load_roughness(rough), st.settings.speed, lev.center_Hz, r["band"]),
                                     color=colour))
    third_octave_roughness(d / "fig11_roughness.png", curves, st.settings.speed)
    files["Fig. 11 roughness"] = "fig11_roughness.png"
    return files


def write_outputs(out: Path, force: bool, st: Study, summary: dict) -> dict:
    """The study's directory, whole or not at all: every figure, report.md (our numbers beside the
    paper's) and summary.json with the run record.  Returns {name: file name} of the figures."""
    from metro_exudyn.model.record import run_record
    from metro_exudyn.output.files import staged_dir, write_json
    from metro_exudyn.studies.paper import report_markdown
    with staged_dir(out, force) as d:
        files = write_figures(st, d)
        (d / "report.md").write_text(report_markdown(st, files), encoding="utf-8")
        write_json(d / "summary.json", {**summary, "inputs": run_record(vehicle=st.frequency["vehicle"])})
    return files
