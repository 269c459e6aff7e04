"""`metro-exudyn sweep`: parameter studies over speed, track, seeds and model parameters (spring
design variants, fastener stiffness, ...), in parallel over local processes or a Dask cluster, with
resume after interruption, a results table and coincidence maps (:mod:`metro_exudyn.studies.sweep`)."""
from __future__ import annotations

from metro_exudyn.api.overrides import model_file_path, sweep_column_name
from metro_exudyn.api.settings import (
    DOMAINS,
    EXECUTORS,
    SWEEP_DAMPING_MODELS,
    SWEEP_SPRING_MODELS,
    RideSettings,
    SweepSettings,
)
from metro_exudyn.api.study_runs import check_fixed_against_axes, run_sweep_study
from metro_exudyn.cli.commands.options import add_assembly_option
from metro_exudyn.model.bands import RMS_DEFINITION, rms_label
from metro_exudyn.model.config import ModelError
from metro_exudyn.output.headers import named_model

DEFAULT_PARAMS = ("track=slab60,slab20,booted",)
FIXED = SweepSettings()      # the speed and track of every case when neither is an axis


def add_arguments(parser):
    parser.epilog = ("For sweep, an existing --out DIR holding the same grid is resumed: its finished "
                     "cases (DIR/cases/*.json) are kept and only the others are run; a different grid "
                     "is an error unless --force (start over).  Without --out the sweep runs in a "
                     "temporary directory and only prints its table.")
    parser.add_argument("--param", action="append", default=None, metavar="NAME=VALUES",
                        help="a grid axis: NAME=a:b:step (inclusive) or NAME=v1,v2,...; names: speed [km/h], "
                             "track, seed, spring.variant (baseline, high_surge, damped, high_surge_damped), "
                             "dotted model paths as in the model files, SI units (spring.inner.active_coils, "
                             "track.fastener.stiffness, vehicle.wheelset.mass, ...; the paths of "
                             "'metro-exudyn ride --set'); repeatable "
                             f"(default: {' '.join(DEFAULT_PARAMS)})")
    parser.add_argument("--seeds", type=int, default=None, help="N roughness realisations per case (seeds 1..N)")
    parser.add_argument("--domain", default="time", choices=DOMAINS, help="time-domain ride or frequency-domain model")
    parser.add_argument("--roughness", default="aar5", help="roughness model (aar1..aar6, corrugation, FILE)")
    parser.add_argument("--vehicle", default="metro_b", help="vehicle model name or TOML file")
    parser.add_argument("--speed", type=float, default=None,
                        help=f"speed [km/h] when speed is not an axis (default {FIXED.speed_km_per_h:g})")
    parser.add_argument("--track", default=None,
                        help=f"track when track is not an axis (default {FIXED.track}; with the default --param, "
                             "give --param too)")
    parser.add_argument("--duration", type=float, default=None,
                        help=f"time domain: simulated time incl. run-in [s] (default {RideSettings.duration:g})")
    parser.add_argument("--run-in", type=float, default=None,
                        help=f"time domain: discarded start [s] (default {RideSettings.run_in:g})")
    parser.add_argument("--dt", type=float, default=None, help=f"time domain: step [s] (default {RideSettings.dt:g})")
    parser.add_argument("--contact", default=None, choices=("hertz", "linear"), help="time domain: contact law")
    parser.add_argument("--damping", default=None, choices=SWEEP_DAMPING_MODELS,
                        help="frequency domain: hysteretic (paper, default) or viscous (as Exudyn integrates)")
    parser.add_argument("--spring-model", default="chain", choices=SWEEP_SPRING_MODELS,
                        help="chain (calibrated against each case's drawing helix, default) or helix (the reduced "
                             "helical-wire springs: about 1.2 x the chain ride's time, or about 20 s CPU per "
                             "frequency-domain case against 3 s); the choice enters every case id")
    parser.add_argument("--executor", default="local", choices=EXECUTORS,
                        help="local process pool (fork) or a Dask distributed cluster")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="Dask scheduler address (tcp://host:8786); default: a LocalCluster of --workers")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: CPU count)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_assembly_option(parser, "time domain: ")


def settings_from_args(args) -> SweepSettings:
    assembly = getattr(args, "assembly", None)   # None: not given
    time_only = {"--duration": args.duration, "--run-in": args.run_in, "--dt": args.dt, "--contact": args.contact,
                 "--assembly": assembly}
    if args.domain == "frequency":
        given = [k for k, v in time_only.items() if v is not None]
        if given:
            raise ModelError(f"{given[0]}: only for --domain time (the frequency domain has no time history)")
    elif args.damping is not None:
        raise ModelError("--damping: only for --domain frequency (the time domain integrates viscous damping)")
    # a fixed value for a name that is also an axis would be ignored by every case
    check_fixed_against_axes(args.param or DEFAULT_PARAMS, {"speed": ("--speed", args.speed), "track": ("--track", args.track)},
                             "--param", default_params=args.param is None)
    d = RideSettings()
    s = SweepSettings(domain=args.domain, roughness=args.roughness, vehicle=args.vehicle,
                      track=FIXED.track if args.track is None else args.track,
                      speed_km_per_h=FIXED.speed_km_per_h if args.speed is None else args.speed,
                      duration=d.duration if args.duration is None else args.duration,
                      run_in=d.run_in if args.run_in is None else args.run_in,
                      dt=d.dt if args.dt is None else args.dt,
                      contact=args.contact or d.contact, damping=args.damping or "hysteretic",
                      spring_model=args.spring_model, assembly=assembly or d.assembly)
    s.validate()
    return s


def _text(s: dict) -> str:
    g = s["grid"]
    axes = " x ".join(f"{n} ({len(v)})" for n, v in g["params"]) or "one case"
    st = g["settings"]
    fixed = "".join(f", track {named_model(st['track'], 'track')}" if st.get("track") else "")
    analysed = (f", {st['duration'] - st['run_in']:g} s analysed per ride ({st['run_in']:g} s run-in)"
                if st["domain"] == "time" else "")
    lines = [f"Sweep: {axes} = {s['n_cases']} cases, {st['domain']} domain, vehicle "
             f"{named_model(st['vehicle'], 'vehicle')}{fixed}, roughness {named_model(st['roughness'], 'roughness')}"
             f"{analysed}, {st.get('spring_model', 'chain')} springs; computed {s['n_computed']}, resumed {s['n_resumed']}, "
             f"failed {s['n_failed']} in {s['wall_time_s']:.1f} s ({s['executor']})"]
    head = [sweep_column_name(n) for n, _ in g["params"]]
    for extra in ("speed_km_per_h", "track"):
        if extra not in head:
            head.append(extra)
    changed_track = [model_file_path(n) for n, _ in g["params"] if n.startswith("track.")]
    width = {h: max(len(h), 8) for h in head}

    def cell(h, r):
        v = r.get(h)
        if h == "track" and changed_track:
            v = f"{v}*"
        if isinstance(v, float):
            v = f"{v:.4g}"
        return f"{str(v):>{width[h]}s}"

    lines.append("  " + "  ".join(f"{h:>{width[h]}s}" for h in head)
                 + f"   inner {rms_label()} [MPa]  peak [Hz]  outer {rms_label()} [MPa]  P2 [Hz]  surge [Hz]"
                 "  inner damage [1/km]"
                 + ("  damage x baseline" if any("inner_damage_ratio_to_baseline" in r for r in s["rows"]) else ""))
    for r in s["rows"]:
        d = r.get("inner_damage_per_km_dirlik")
        ratio = r.get("inner_damage_ratio_to_baseline")
        lines.append("  " + "  ".join(cell(h, r) for h in head)
                     + f"   {r['inner_rms_dynamic_MPa']:24.2f}  {r['inner_peak_frequency_Hz']:9.1f}"
                     f"  {r['outer_rms_dynamic_MPa']:24.2f}  {r['p2_frequency_Hz']:7.1f}  {r['inner_surge_chain_Hz']:10.1f}"
                     f"  {'-' if d is None else f'{d:19.3g}'}" + ("" if ratio is None else f"  {ratio:17.3g}"))
    if changed_track:
        lines.append(f"  * track model modified by --param {', '.join(changed_track)} (see its column)")
    lines.append("  rms: " + RMS_DEFINITION.split(";")[0] + "; damage by Dirlik's method (on the S-N curve at its file's P_s: "
                 "ratios between cases, not absolute lives)")
    if any(n == "speed" for n, _ in g["params"]):
        trend = ("the inner-spring stress rises with speed at every step of this grid, its growth varying from "
                 "step to step" if s.get("inner_rms_rises_with_speed") else "the stress is not monotonic in speed")
        lines.append(f"  note: {trend}: the two wheels of a bogie ({s['wheelbase_m']:g} m "
                     "apart) see the same roughness wheelbase / v apart, so their inputs add or cancel at a frequency f as "
                     "f x wheelbase / v passes whole and half numbers (wheelbase filtering)")
    if s.get("variants"):
        lines.append("Spring variants (inner spring; Eq. 1 change against the baseline, static stress at the preload share):")
        lines.append("  variant              d [mm]  D [mm]  n act  D/d   Eq.1 [%]  Eq.2 [Hz]  chain [Hz]  static [MPa]  loss  feasible")
        for name, v in s["variants"].items():
            c = v["springs"]["inner"]
            lines.append(f"  {name:18s} {c['wire_diameter_m'] * 1e3:7.2f} {c['coil_diameter_m'] * 1e3:7.1f} "
                         f"{c['active_coils']:6.2f} {c['spring_index']:5.2f} {100 * c['stiffness_change']:+9.2f} "
                         f"{c['surge_eq2_Hz']:10.1f} {c['surge_chain_Hz']:11.1f} {c['static_stress_Pa'] / 1e6:13.1f} "
                         f"{c['loss_factor']:5.3f}  {'yes' if v['feasible'] else 'NO: ' + '; '.join(v['problems'])}")
    for cid, err in s["failed"].items():
        lines.append(f"  FAILED {cid}: {err}")
    if s["files"]:
        lines.append(f"Files in {s['out_dir']}: cases/ (one per case), " + ", ".join(s["files"].values()))
    return "\n".join(lines)


def run(args):
    settings = settings_from_args(args)
    result = run_sweep_study(args.param or DEFAULT_PARAMS, settings, args.seeds, args.out, args.executor,
                             args.workers, args.scheduler, args.force, progress=not (args.no_progress or args.json))
    return result.summary, _text(result.summary)
