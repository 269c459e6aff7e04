"""`metro-exudyn assess`: service life of the springs on a line (duty cycle: sections, load cases,
annual mileage) from the damage of every distinct condition, run once each through the sweep
engine (resumable), in the time or the frequency domain (:mod:`metro_exudyn.studies.service_life`)."""
from __future__ import annotations

from metro_exudyn.api.settings import (
    DEFAULT_SN_CURVE,
    DOMAINS,
    EXECUTORS,
    SWEEP_DAMPING_MODELS,
    SWEEP_SPRING_MODELS,
    RideSettings,
    SweepSettings,
)
from metro_exudyn.api.study_runs import check_assess_spring_model, run_assess_study
from metro_exudyn.cli.commands.options import add_assembly_option, add_spring_option
from metro_exudyn.output.assess_files import fleet_lines, validity_lines
from metro_exudyn.output.ride_files import critical_position_lines

DEFAULT_SEEDS = 3
QUICK_DURATION_S = 12.0       # --quick: 10 s analysed per ride (rainflow scatter about -40/+45 % at 16 s)


def add_arguments(parser):
    parser.epilog = ("An existing --out DIR of an earlier assessment is resumed: its finished condition runs "
                     "(DIR/cases/*.json) are kept.  Without --out the runs go to a temporary directory.")
    parser.add_argument("file", nargs="?", default="example_line",
                        help="duty-cycle file (.toml) or a name under models/duty/ (default: example_line)")
    parser.add_argument("--domain", default="time", choices=DOMAINS, help="time-domain rides or frequency-domain model")
    parser.add_argument("--seeds", type=int, default=None,
                        help=f"time domain: roughness realisations per condition (default {DEFAULT_SEEDS})")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: CPU count)")
    parser.add_argument("--executor", default="local", choices=EXECUTORS, help="local process pool or Dask")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler address")
    parser.add_argument("--survival", type=float, default=None,
                        help="survival probability of the lower bound (default: the S-N file's, 0.975)")
    parser.add_argument("--quick", action="store_true",
                        help=f"time domain: {QUICK_DURATION_S:g} s rides instead of {RideSettings.duration:g} s")
    parser.add_argument("--duration", type=float, default=None,
                        help=f"time domain: simulated time per ride incl. the {RideSettings.run_in:g} s run-in [s] "
                             f"(default {RideSettings.duration:g})")
    parser.add_argument("--damping", default=None, choices=SWEEP_DAMPING_MODELS,
                        help="frequency domain: hysteretic (paper, default) or viscous (as the time domain integrates)")
    parser.add_argument("--spring-model", default="chain", choices=SWEEP_SPRING_MODELS,
                        help="chain (calibrated against the drawing's helix, default; either domain) or helix (the "
                             "reduced helical-wire springs; --domain frequency only, about 20 s CPU a condition; "
                             "its validity guards are the same drawing's chain's)")
    add_spring_option(parser)
    add_assembly_option(parser, "time domain: ")
    parser.add_argument("--sn-curve", default=DEFAULT_SN_CURVE, metavar="NAME|FILE",
                        help=f"S-N curve under models/materials/ or a .toml file (default {DEFAULT_SN_CURVE}: the "
                             "EN 13906-1 fatigue diagrams, each spring the curve of its own wire; spring_steel: the "
                             "FKM-based curve); part of every case id, so a resumed --out DIR never mixes curves")


def _settings(args) -> SweepSettings:
    from metro_exudyn.model.config import ModelError
    if args.domain == "frequency" and (args.quick or args.duration is not None):
        raise ModelError("--quick / --duration: only for --domain time")
    if args.domain == "frequency" and args.seeds is not None:
        raise ModelError("--seeds: the frequency domain has no roughness realisations (allowed: --domain time)")
    if args.quick and args.duration is not None:
        raise ModelError("--quick and --duration: give one of them")
    assembly = getattr(args, "assembly", None)   # None: not given
    if args.domain == "frequency" and assembly is not None:
        raise ModelError("--assembly: only for --domain time (the frequency model has no Exudyn assembly)")
    if args.domain == "time" and args.damping is not None:
        raise ModelError("--damping: only for --domain frequency (the time domain integrates viscous damping)")
    check_assess_spring_model(args.domain, args.spring_model)
    d = RideSettings()
    duration = QUICK_DURATION_S if args.quick else (d.duration if args.duration is None else args.duration)
    s = SweepSettings(domain=args.domain, duration=duration, run_in=d.run_in, dt=d.dt, contact=d.contact,
                      damping=args.damping or "hysteretic", spring_model=args.spring_model,
                      spring_set=args.spring,   # the file and its hash enter every case id
                      assembly=assembly or d.assembly)
    s.validate()          # the ride's own checks: --duration 0 is an error, not the default
    return s


def _text(s: dict) -> str:
    lines = [f"Service life on {s['duty']['name']} ({s['duty']['line_length_km']:.3g} km, "
             f"{s['duty']['annual_distance_km']:.4g} km a year), {s['domain']} domain, {s['method']}"
             + (f", seeds {s['seeds'][0]}-{s['seeds'][-1]}" if s["domain"] == "time" else "")
             + f", {s.get('spring_model', 'chain')} springs"
             + (f" (spring set {s['settings']['spring_set']}, --spring)" if "spring_set" in s["settings"] else "")
             + (f", wheels {s['settings']['excitation']} (duty file's excitation)" if "excitation" in s["settings"] else "")
             + f"; lower bound at P_s = {100 * s['survival_probability']:.1f} %:"]
    for sp, c in s.get("sn_curves", {}).items():
        lines.append(f"  S-N curve {c['name']} ({sp}"
                     + ("" if c["wire_diameter_m"] is None else f", wire d = {1e3 * c['wire_diameter_m']:.4g} mm")
                     + f"): knee {c['knee_amplitude_Pa'] / 1e6:.0f} MPa at {c['knee_cycles']:.3g} cycles, slope "
                     f"{c['exponent']:.3g}, P_s {100 * c['survival_probability']:.1f} %")
    for sp in ("inner", "outer"):
        c, lf = s["critical_positions"][sp], s["life_years"][sp]
        dm = s["dominant"][sp]
        life = ("no valid life" if lf["median"] is None
                else f"median {lf['median']:.3g} years, lower {lf['lower']:.3g} years")
        lines.append(f"  {sp}: {life} at axle box "
                     f"{c['axle_box']}, 1.2 coils from the {c['end']}; dominant: {dm['section']} ({dm['stretch']}), "
                     f"{dm['load_case']} ({100 * dm[f'share_{sp}']:.1f} %)")
    lines += critical_position_lines(s.get("critical_position"), "  ")
    lines.append("Validity (guards with value and limit):")
    lines += [f"  {line}" for line in validity_lines(s)]
    lines.append("Fleet:")
    lines += [f"  {line}" for line in fleet_lines(s)]
    lines.append("  section            stretch      load     km/h  km/yr    inner dmg/yr  share   outer dmg/yr  share  failed guards")
    for r in s["conditions"]:
        failed = [g for g, v in r["validity"].items() if v["ok"] is False]
        lines.append(f"  {r['section'][:18]:18s} {r['stretch'][:12]:12s} {r['load_case'][:8]:8s} "
                     f"{r['speed_km_per_h']:4.0f} {r['distance_per_year_km']:7.0f}  {r['damage_per_year_inner']:12.3g} "
                     f"{100 * r['share_inner']:5.1f}%  {r['damage_per_year_outer']:12.3g} {100 * r['share_outer']:5.1f}%  "
                     f"{', '.join(failed) or 'none'}")
    lines.append(f"  {s['n_condition_runs']} condition runs ({s['n_computed']} computed, {s['n_resumed']} resumed) "
                 f"in {s['wall_time_s']:.1f} s")
    if s["out_dir"]:
        lines.append(f"Files in {s['out_dir']}: " + ", ".join(s["files"].values()) + ", cases/")
    return "\n".join(lines)


def run(args):
    result = run_assess_study(args.file, args.out, domain=args.domain,
                              seeds=DEFAULT_SEEDS if args.seeds is None else args.seeds, settings=_settings(args),
                              survival_probability=args.survival, executor=args.executor, workers=args.workers,
                              scheduler=args.scheduler, force=args.force, sn_curve=args.sn_curve)
    return result.summary, _text(result.summary)
