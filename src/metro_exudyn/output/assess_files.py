"""The service-life assessment's summary, report.md, tables and figures."""
from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from metro_exudyn.model.record import dumps, run_record
from metro_exudyn.studies.service_life.assess import Assessment, dominant, primary_method

CONDITION_COLUMNS = ("section", "stretch", "load_case", "track", "roughness", "speed_km_per_h",
                     "distance_per_year_km", "spring_set_load_kN", "static_stress_inner_MPa",
                     "static_stress_outer_MPa", "contact_loss_fraction", "damage_per_year_inner",
                     "damage_per_year_outer", "share_inner", "share_outer")


def assessment_summary(a: Assessment, out_dir: str | None = None) -> dict:
    """The machine-readable result (``--json`` and summary.json)."""
    d = a.duty
    s = {"duty": {"name": d.name, "file": d.source, "description": d.description, "vehicle": d.vehicle,
                  "line_length_km": d.line_length_m / 1000.0, "annual_distance_km": d.annual_distance_m / 1000.0,
                  "sections": d.sections, "load_cases": d.load_cases, "provenance": d.provenance},
         "domain": a.domain, "method": primary_method(a.domain), "seeds": a.seeds, "settings": a.settings,
         "survival_probability": a.survival_probability,
         "life_years": {sp: {"median": lf["median"], "lower": lf["lower"]} for sp, lf in a.life_years.items()},
         "life_detail": a.life_years,
         "critical_positions": a.critical,
         "dominant": {sp: {k: dominant(a, sp)[k] for k in ("section", "stretch", "load_case", f"share_{sp}")}
                      for sp in ("inner", "outer")},
         "conditions": a.conditions, "positions": a.positions,
         "n_condition_runs": len(a.runs), "n_computed": len(a.computed), "n_resumed": len(a.resumed),
         "wall_time_s": a.wall_time_s,
         "run_wall_time_s": sum(r["wall_time_s"] for r in a.runs),
         "sn_curve": a.sn_summary, "runs": a.runs,
         "record": _record(a), "out_dir": out_dir}
    return s


def _record(a: Assessment) -> dict:
    """The run record: the resolved duty cycle, vehicle, tracks and S-N curve, the seeds, the version."""
    from metro_exudyn.parts.materials import load_sn_curve
    from metro_exudyn.parts.track import load_track
    from metro_exudyn.parts.vehicle import load_vehicle
    tracks = {s.track: load_track(s.track) for s in a.duty.sections}
    return run_record(seed=None, seeds=a.seeds, settings=a.settings, duty=a.duty, vehicle=load_vehicle(a.duty.vehicle),
                      tracks=tracks, sn_curve=load_sn_curve().summary())


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def conditions_csv(a: Assessment) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    cols = list(CONDITION_COLUMNS) + ([c for c in a.conditions[0] if c.endswith("_dirlik")] if a.conditions else [])
    w.writerow(cols)
    for r in a.conditions:
        w.writerow([repr(r[c]) if isinstance(r[c], float) else r[c] for c in cols])
    return buf.getvalue()


def _fmt(x: float) -> str:
    return "inf" if x == float("inf") else f"{x:.3g}"


def report_markdown(s: dict) -> str:
    d = s["duty"]
    lines = [f"# Service life of the primary springs: {d['name']}", "",
             f"{d['description']}", "",
             f"Line {d['line_length_km']:.3g} km, {d['annual_distance_km']:.4g} km per car and year; "
             f"{s['domain']} domain ({s['method']} damage, Goodman mean-stress correction, Miner), "
             + (f"seeds {s['seeds']}, rides of {s['settings'].get('duration')} s ({s['settings'].get('run_in')} s run-in)"
                if s['domain'] == 'time' else f"{s['settings'].get('damping')} damping") + "; lives at the critical 1.2-coil position "
             f"of each spring; lower bound at survival probability {100 * s['survival_probability']:.1f} % "
             "(S-N scatter and seed scatter).", "",
             "| spring | critical position | damage per year [1/yr] | median life [years] | lower bound [years] |",
             "|---|---|---|---|---|"]
    for sp in ("inner", "outer"):
        c, lf = s["critical_positions"][sp], s["life_years"][sp]
        lines.append(f"| {sp} | axle box {c['axle_box']}, {c['coils_from_end']:.1f} coils from the {c['end']} | "
                     f"{_fmt(c['damage_per_year'])} | {_fmt(lf['median'])} | {_fmt(lf['lower'])} |")
    for sp in ("inner", "outer"):
        dm = s["dominant"][sp]
        lines.append("")
        lines.append(f"Dominant condition ({sp} spring): {dm['section']} ({dm['stretch']}), {dm['load_case']}: "
                     f"{100 * dm[f'share_{sp}']:.1f} % of the damage per year.")
    contact_head = ("contact open [% of time]" if s["domain"] == "time"
                    else "contact force < 0, Gaussian estimate [% of time]")   # the linear model cannot open
    lines += ["", "## Conditions", "",
              "| section | stretch | load case | speed [km/h] | distance [km/yr] | spring-set load [kN] | "
              f"inner static [MPa] | {contact_head} | inner damage [1/yr] | share inner [%] | outer damage [1/yr] | "
              "share outer [%] |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in s["conditions"]:
        lines.append(f"| {r['section']} | {r['stretch']} | {r['load_case']} | {r['speed_km_per_h']:.0f} | "
                     f"{r['distance_per_year_km']:.4g} | {r['spring_set_load_kN']:.2f} | "
                     f"{r['static_stress_inner_MPa']:.1f} | {100 * r['contact_loss_fraction']:.1f} | "
                     f"{_fmt(r['damage_per_year_inner'])} | {100 * r['share_inner']:.2f} | "
                     f"{_fmt(r['damage_per_year_outer'])} | {100 * r['share_outer']:.2f} |")
    det = s["life_detail"]["inner"]
    lines += ["", "## How the bounds are made", "",
              f"S-N life scatter s_N = {det['sn_log10_life_std']:.3f} (log10), quantile u = {det['sn_quantile']:.3f}; "
              + (f"seed scatter of log10 annual damage {det['seed_log10_std']:.3f} over {det['n_seeds']} seeds "
                 f"(Student t {det['seed_t_quantile']:.2f})." if det["seed_log10_std"] is not None
                 else "no seed scatter (one seed or frequency domain)."),
              f"Per-seed inner life [years]: {', '.join(_fmt(x) for x in det['life_per_seed'])}.", "",
              f"Condition runs: {s['n_condition_runs']} ({s['n_computed']} computed, {s['n_resumed']} resumed), "
              f"wall time {s['wall_time_s']:.1f} s; package {s['record']['version']}, Exudyn "
              f"{s['record']['exudyn_version']}.", "",
              "![damage shares](damage_shares.png)", "", "![life distribution](life_distribution.png)", ""]
    return "\n".join(lines)


def write_files(out: Path, a: Assessment, s: dict) -> dict:
    """report.md, conditions.csv, summary.json and the two figures, each written whole."""
    from metro_exudyn.output.figures.assess import plot_damage_shares, plot_life_distribution
    out = Path(out)
    files = {"report": "report.md", "conditions_csv": "conditions.csv", "summary": "summary.json",
             "damage_shares": "damage_shares.png", "life_distribution": "life_distribution.png"}
    title = f"{a.duty.name}, {a.domain} domain" + (f", {len(a.seeds)} seeds" if a.domain == "time" else "")
    for key, plot in (("damage_shares", lambda p: plot_damage_shares(p, a.conditions, f"Damage shares: {title}")),
                      ("life_distribution", lambda p: plot_life_distribution(
                          p, a.life_years, a.survival_probability, f"Spring life: {title}"))):
        tmp = out / f".{files[key]}.{os.getpid()}.tmp.png"
        plot(tmp)
        os.replace(tmp, out / files[key])
    _atomic(out / files["conditions_csv"], conditions_csv(a))
    s["files"] = files
    _atomic(out / files["report"], report_markdown(s))
    _atomic(out / files["summary"], dumps(s) + "\n")
    return files
