"""`metro-exudyn frequency`: the paper's frequency-domain model (§3-4) on the same model the ride
integrates: contact-force and spring-stress PSDs 0-200 Hz at 0.2 Hz, peak frequencies and rms
values, the Fig. 7, 9 and 10 analogues, and the track ratios at the ~60 Hz peak (paper §4.2)."""
from __future__ import annotations

import time

import numpy as np

from ..compare import PAPER_TRACK_RATIOS, track_order_at_peak, track_ratios_at_peak
from ..config import ModelError
from ..frequency import DAMPING_MODELS, TRACK_MODELS, FrequencyModel, roughness_psd, summarise
from ..output import check_out_dir, run_record, write_csv, write_run_dir
from ..spectra import third_octave_centers
from ..units import KMH

GRID_STEP_HZ = 0.2
GRID_MAX_HZ = 200.0            # the paper's range; the response is also computed to the upper edge
BAND_EDGE_HZ = 224.0           # of the 200 Hz 1/3-octave band so that its band level is complete
PAPER_TRACKS = ("slab60", "slab20", "booted")


def add_arguments(parser):
    parser.add_argument("--track", default="slab60",
                        help="comma-separated: slab60 | slab20 | booted | FILE.toml (default slab60)")
    parser.add_argument("--roughness", default="aar5",
                        help="aar1..aar6 | corrugation | FILE (.toml or 1/3-octave spectrum .csv)")
    parser.add_argument("--vehicle", default="metro_b", help="vehicle model name or TOML file")
    parser.add_argument("--speed", type=float, default=90.0, help="running speed [km/h] (default 90)")
    parser.add_argument("--damping", default="hysteretic", choices=DAMPING_MODELS,
                        help="hysteretic (the paper's complex moduli, default) or viscous (as the ride)")
    parser.add_argument("--track-model", default="analytical", choices=TRACK_MODELS,
                        help="analytical infinite Timoshenko rail (paper, default) or the ride's modal track")


def _tracks(text: str) -> list[str]:
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise ModelError("--track: no track given (allowed: slab60, slab20, booted or TOML files, comma-separated)")
    if len(set(names)) != len(names):
        raise ModelError(f"--track: '{text}' names a track twice")
    return names


def compute_track(v, track, spec, speed: float, damping: str, track_model: str, band) -> dict:
    """One track: refined response, PSDs, records; times the base-grid part."""
    t0 = time.perf_counter()
    model = FrequencyModel.build(v, track)
    f_base = np.arange(0.0, BAND_EDGE_HZ + 1e-9, GRID_STEP_HZ)
    resp = model.respond_refined(f_base, speed, damping, track_model)
    S_z = roughness_psd(spec, resp.frequency_Hz, speed, band)
    s = summarise(v, resp, S_z, model.wheel_loads)
    wall = time.perf_counter() - t0
    # the base grid (0-200 Hz at 0.2 Hz) for CSV and figures
    k = resp.frequency_Hz / GRID_STEP_HZ
    on_base = (np.abs(k - np.round(k)) < 1e-6) & (resp.frequency_Hz <= GRID_MAX_HZ + 1e-9)
    base = {k: np.asarray(x)[on_base] for k, x in s["psd"].items()}
    return {"track": track, "records": {k: s[k] for k in ("stress_locations", "contact", "stress_along_spring")},
            "psd": s["psd"], "base_psd": base, "wall_time_s": wall, "n_frequencies": int(resp.frequency_Hz.size)}


def compute(tracks: list[str], roughness: str = "aar5", vehicle: str = "metro_b", speed: float = 25.0,
            damping: str = "hysteretic", track_model: str = "analytical") -> dict:
    from ..roughness import default_band, open_spectrum
    from ..track import load_track
    from ..vehicle import load_vehicle
    spec = open_spectrum(roughness, "the frequency model")
    v = load_vehicle(vehicle)
    band = default_band(speed)
    results = [compute_track(v, load_track(t), spec, speed, damping, track_model, band) for t in tracks]
    names = [r["track"].name for r in results]
    if len(set(names)) != len(names):
        raise ModelError(f"--track: two tracks have the same name ({', '.join(names)})")
    inner = {r["track"].name: (r["psd"]["frequency_Hz"], r["psd"]["stress_axle1_inner_bottom_Pa2_per_Hz"])
             for r in results}
    ratios = track_ratios_at_peak(inner)
    if ratios:
        ratios["order_largest_first"] = track_order_at_peak(inner, ratios["band_center_Hz"])
    first = results[0]
    summary = {
        "inputs": run_record(vehicle=v, tracks=[r["track"] for r in results], roughness=str(roughness),
                             roughness_band_m=band),
        "settings": {"speed_km_per_h": speed / KMH, "damping": damping, "track_model": track_model,
                     "contact": "linearised Hertz at the static wheel load",
                     "frequency_grid_Hz": {"min": 0.0, "max": GRID_MAX_HZ, "step": GRID_STEP_HZ,
                                           "computed_to": BAND_EDGE_HZ},
                     "refinement": "bisection wherever a transfer function departs from log-linear "
                                   "interpolation by > 0.1 dB (FrequencyModel.respond_refined)",
                     "rms_band_Hz": [2.0, 200.0], "roughness_band_m": [band.min_m, band.max_m]},
        "primary_track": first["track"].name,
        **first["records"],
        "tracks": [{"track": r["track"].name, "paper_p2_frequency_Hz": r["track"].paper_p2_frequency,
                    "n_frequencies": r["n_frequencies"], "wall_time_s": r["wall_time_s"], **r["records"]}
                   for r in results],
    }
    if ratios:
        summary["track_ratios_at_peak"] = ratios
    return {"summary": summary, "results": results, "vehicle": v, "spec": spec, "speed": speed, "band": band}


def _text(s: dict) -> str:
    st = s["settings"]
    lines = [f"Frequency model: {st['damping']} damping, {st['track_model']} track, {s['inputs']['model']['roughness']}, "
             f"{st['speed_km_per_h']:.0f} km/h, 0-{st['frequency_grid_Hz']['max']:.0f} Hz at "
             f"{st['frequency_grid_Hz']['step']:g} Hz (refined near resonances); rms over 2-200 Hz"]
    for tr in s["tracks"]:
        lines.append(f"{tr['track']}  ({tr['n_frequencies']} frequencies, {tr['wall_time_s']:.2f} s)")
        lines.append("  stress at 1.2 coils, axle box 1   rms dyn [MPa]  peak [Hz]")
        for r in tr["stress_locations"]:
            if r["axle_box"] == 1:
                lines.append(f"    {r['spring']:6s} {r['end']:6s}              {r['rms_dynamic_MPa']:10.2f} {r['peak_frequency_Hz']:10.1f}")
        lines.append("  contact force  wheel  rms dyn [kN]  peak [Hz]"
                     + (f"   (paper P2 {tr['paper_p2_frequency_Hz']:.0f} Hz)" if tr["paper_p2_frequency_Hz"] else ""))
        for c in tr["contact"]:
            lines.append(f"    {c['wheel']:17d} {c['rms_dynamic_N'] / 1e3:11.2f} {c['peak_frequency_Hz']:10.1f}")
        for sp, a in tr["stress_along_spring"].items():
            i = int(np.argmax(a["rms_dynamic_MPa"]))
            lines.append(f"  largest rms along the {sp} spring: {a['rms_dynamic_MPa'][i]:.2f} MPa at "
                         f"{a['coils_from_bottom'][i]:.2f} coils from the bottom")
    r = s.get("track_ratios_at_peak")
    if r:
        lines.append(f"Inner-spring stress at the peak near 60 Hz (slab60 peak {r['peak_frequency_Hz']:.1f} Hz, "
                     f"{r['band_center_Hz']:.0f} Hz 1/3-octave band, amplitude ratio):")
        for k, paper in PAPER_TRACK_RATIOS.items():
            if k in r:
                lines.append(f"  {k.replace('_to_', ' / '):18s} {r[k]:5.2f}   (paper {paper:.1f})")
        lines.append("  largest to smallest: " + " > ".join(r["order_largest_first"]))
    if "files" in s:
        lines.append(f"Files in {s['out_dir']}: " + ", ".join(s["files"].values()))
    return "\n".join(lines)


def write_outputs(d, out: dict) -> dict:
    from ..plots.frequency import fig7, fig9, fig10
    from ..track import load_track
    s = out["summary"]
    files = {}
    for r in out["results"]:
        name = r["track"].name
        write_csv(d / f"spectra_{name}.csv", r["base_psd"])
        files[f"spectra_{name}"] = f"spectra_{name}.csv"
        centers = third_octave_centers(5.0, 200.0)
        cols = {"center_Hz": centers}
        for rec in r["records"]["stress_locations"]:
            cols[f"axle{rec['axle_box']}_{rec['spring']}_{rec['end']}_rms_MPa"] = rec["third_octave"]["rms_dynamic_MPa"]
        for rec in r["records"]["contact"]:
            cols[f"contact_wheel{rec['wheel']}_rms_N"] = rec["third_octave"]["rms_dynamic_N"]
        write_csv(d / f"third_octave_{name}.csv", cols)
        files[f"third_octave_{name}"] = f"third_octave_{name}.csv"
    st = s["settings"]
    case = f"{st['damping']}, {st['track_model']} track, {s['inputs']['model']['roughness']}, {st['speed_km_per_h']:.0f} km/h"
    first = out["results"][0]
    f = first["base_psd"]["frequency_Hz"]
    fig7(d / "fig7_stress_psd.png", f, first["base_psd"], f"Frequency model: stress at 1.2 coils, axle box 1\n"
                                                          f"{first['track'].name}, {case}")
    fig9(d / "fig9_contact_force_psd.png", f,
         {r["track"].name: r["base_psd"]["contact_wheel1_N2_per_Hz"] for r in out["results"]},
         {r["track"].name: r["track"].paper_p2_frequency for r in out["results"]},
         f"Frequency model: wheel-rail contact force\n{case}")
    # Fig. 10 compares the paper's three tracks: the ones not asked for are computed for it
    by_name = {r["track"].name: r for r in out["results"]}
    for t in PAPER_TRACKS:
        if t not in by_name:
            by_name[t] = compute_track(out["vehicle"], load_track(t), out["spec"], out["speed"], st["damping"],
                                       st["track_model"], out["band"])
    inner = {t: (r["psd"]["frequency_Hz"], r["psd"]["stress_axle1_inner_bottom_Pa2_per_Hz"]) for t, r in by_name.items()}
    fig10(d / "fig10_inner_stress_tracks.png", f,
          {t: r["base_psd"]["stress_axle1_inner_bottom_Pa2_per_Hz"] for t, r in by_name.items()},
          f"Frequency model: inner spring, 1.2 coils from the bottom, axle box 1\n{case}",
          track_ratios_at_peak(inner))
    files.update({"fig7": "fig7_stress_psd.png", "fig9": "fig9_contact_force_psd.png",
                  "fig10": "fig10_inner_stress_tracks.png"})
    return files


def run(args):
    out_dir = check_out_dir(args.out, args.force)
    if not args.speed > 0:
        raise ModelError(f"--speed: {args.speed:g} km/h not allowed (allowed: > 0)")
    tracks = _tracks(args.track)
    out = compute(tracks, args.roughness, args.vehicle, args.speed * KMH, args.damping, args.track_model)
    s = out["summary"]
    if out_dir is not None:
        write_run_dir(out_dir, args.force, s, lambda d: write_outputs(d, out))
    return s, _text(s)
