"""The comparison's files: PSDs and band tables (CSV) and the overlay figures."""
from __future__ import annotations

from metro_exudyn.output.files import write_csv
from metro_exudyn.studies.compare import MODE_SPECS, QUANTITIES

UNITS = {q.name: (q.unit, 1.0 / q.ref) for q in QUANTITIES}   # quantity -> (unit, SI -> unit factor)


def _by_track(cmp) -> dict:
    by_track = {}
    for q in cmp.summary["quantities"]:
        by_track.setdefault(q["track"], []).append(q)
    return by_track


def write_outputs(d, cmp) -> dict:
    """Band tables and PSDs (CSV) and the figures of every track; returns the file list."""
    files = {}
    for track, rows in _by_track(cmp).items():
        cols = {"center_Hz": [b["center_Hz"] for b in rows[0]["bands"]]}
        for q in rows:
            for key in ("time_dB", "frequency_dB", "difference_dB"):
                cols[f"{q['name']}_{key}"] = [b[key] for b in q["bands"]]
            cols[f"{q['name']}_time_ci_low_dB"] = [b["time_ci_dB"][0] for b in q["bands"]]
            cols[f"{q['name']}_time_ci_high_dB"] = [b["time_ci_dB"][1] for b in q["bands"]]
            cols[f"{q['name']}_time_exact_period_dB"] = [b["time_exact_period_dB"] for b in q["bands"]]
        write_csv(d / f"bands_{track}.csv", cols)
        files[f"bands_{track}"] = f"bands_{track}.csv"
        files.update(_track_figures(d, cmp, track, rows))
        # PSDs themselves: time domain on its Welch bins, frequency model on its refined grid
        tp0 = cmp.time_psd[(track, rows[0]["name"])]
        write_csv(d / f"psd_time_{track}.csv",
                  {"frequency_Hz": tp0.f, **{f"{q['name']}_{UNITS[q['name']][0]}2_per_Hz":
                                             cmp.time_psd[(track, q["name"])].S * UNITS[q["name"]][1] ** 2 for q in rows}})
        f0 = cmp.frequency_psd[(track, rows[0]["name"])][0]
        write_csv(d / f"psd_frequency_{track}.csv",
                  {"frequency_Hz": f0, **{f"{q['name']}_{UNITS[q['name']][0]}2_per_Hz":
                                          cmp.frequency_psd[(track, q["name"])][1] * UNITS[q["name"]][1] ** 2 for q in rows}})
        files[f"psd_time_{track}"] = f"psd_time_{track}.csv"
        files[f"psd_frequency_{track}"] = f"psd_frequency_{track}.csv"
    return files


def write_figures(d, cmp) -> dict:
    """The PSD and 1/3-octave band overlays (time against frequency domain) of every track."""
    files = {}
    for track, rows in _by_track(cmp).items():
        files.update(_track_figures(d, cmp, track, rows))
    return files


def _track_figures(d, cmp, track: str, rows: list) -> dict:
    from metro_exudyn.output.figures.compare import band_overlay_figure, psd_overlay_figure
    st = cmp.summary["settings"]
    spec = MODE_SPECS[st["mode"]]
    t_label = f"time domain ({spec.contact} contact, {len(st['seeds'])} seed(s))"
    f_label = f"frequency model ({spec.damping}, {spec.track_model} track)"
    panels, bpanels = [], []
    for q in rows:
        unit, scale = UNITS[q["name"]]
        tp = cmp.time_psd[(track, q["name"])]
        f_f, S_f = cmp.frequency_psd[(track, q["name"])]
        panels.append({"label": q["label"], "unit": unit, "scale": scale, "f_time": tp.f, "S_time": tp.S,
                       "f_freq": f_f, "S_freq": S_f, "time_label": t_label, "freq_label": f_label})
        bpanels.append({"label": q["label"], "unit": unit, "bands": q["bands"], "time_label": t_label,
                        "freq_label": f_label})
    case = f"{track}, {st['roughness']}, {st['speed_km_per_h']:.0f} km/h, {st['mode']}"
    psd_overlay_figure(d / f"psd_overlay_{track}.png", panels, f"Time vs frequency domain: PSDs — {case}")
    band_overlay_figure(d / f"bands_{track}.png", bpanels,
                        f"Time vs frequency domain: 1/3-octave bands — {case}",
                        tolerance_dB=1.5 if st["mode"] == "like-for-like" else None)
    return {f"psd_overlay_{track}": f"psd_overlay_{track}.png", f"bands_fig_{track}": f"bands_{track}.png"}
