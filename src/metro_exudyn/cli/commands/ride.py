"""`metro-exudyn ride`: the coupled time-domain ride (vehicle + spring chains + modal track + Hertz
contact) over AAR-class, corrugated or measured roughness; stress histories, spectra, figures."""
from __future__ import annotations

import sys

import numpy as np

from metro_exudyn.api.overrides import (
    model_file_path,
    models_with_overrides,
    overrides_text,
    parse_overrides,
    spring_set_input,
    vehicle_with_spring_set,
)
from metro_exudyn.api.ride_analysis import (
    peak_rss_MB,
    psd_bin_interval_dB,
    ride_excitation,
    ride_warnings,
    simulate_ride,
    summarise_ride,
)
from metro_exudyn.api.settings import SPRING_NAMES, RideSettings
from metro_exudyn.cli.commands.options import add_assembly_option, add_set_option, add_spring_option
from metro_exudyn.model.bands import RMS_DEFINITION, rms_label
from metro_exudyn.model.config import ModelError, warn
from metro_exudyn.model.units import KMH
from metro_exudyn.output.files import check_out_dir, write_run_dir
from metro_exudyn.output.headers import analysed, ride_case
from metro_exudyn.output.ride_files import critical_position_lines, write_outputs


def add_arguments(parser):
    parser.add_argument("--track", default="slab60", help="slab60 | slab20 | booted | FILE.toml")
    parser.add_argument("--roughness", default="aar5",
                        help="aar1..aar6 | corrugation | FILE: a .toml spectrum, or a CSV with the header "
                             "x_m,z_m (a measured profile: spacing <= v / (10 x 200 Hz), length >= speed x "
                             "duration + the wheel spread (first to last wheel) + 2 m; no seed) or "
                             "wavelength_m,level_dB_re_1um (a 1/3-octave spectrum, realised with --seed); "
                             "see models/roughness/README.md")
    parser.add_argument("--vehicle", default="metro_b", help="vehicle model name or TOML file")
    parser.add_argument("--speed", type=float, default=90.0, help="running speed [km/h] (default 90)")
    parser.add_argument("--duration", type=float, default=RideSettings.duration,
                        help=f"simulated time incl. run-in [s] (default {RideSettings.duration:g})")
    parser.add_argument("--run-in", type=float, default=RideSettings.run_in, help="discarded start [s]")
    parser.add_argument("--seed", type=int, default=None,
                        help=f"roughness realisation seed (default {RideSettings.seed}; a measured profile CSV has none)")
    parser.add_argument("--dt", type=float, default=RideSettings.dt, help="time step [s]")
    parser.add_argument("--output-rate", type=float, default=RideSettings.output_rate, help="recorded samples/s [Hz]")
    parser.add_argument("--contact", default="hertz", choices=("hertz", "linear"),
                        help="Hertz (default) or linearised contact (like-for-like with the frequency model)")
    parser.add_argument("--damping", default=RideSettings.damping, choices=("maxwell", "viscous"),
                        help="loss factors as viscous dashpots c = eta k / w_ref (default) or generalized Maxwell series")
    parser.add_argument("--moving", action="store_true",
                        help="vehicle moves over discretely supported track (sleeper passing)")
    add_set_option(parser, "vehicle.wheelset.mass=900 or track.fastener.stiffness=40e6",
                   "the paths of 'metro-exudyn sweep --param'")
    add_spring_option(parser)
    parser.add_argument("--mat", action="store_true", help="also write the histories as MATLAB .mat (spring chains only)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--spring-model", default="chain", choices=("chain", "helix"),
                        help="spring chains (default) or Craig-Bampton helical-wire springs (stress along the wire, coil gaps), "
                             "wheels fixed or with --moving")
    parser.add_argument("--wheel-polygon", action="append", default=None, metavar="ORDER:AMPLITUDE_MM[:WHEELS]",
                        help="wheel out-of-roundness on top of the roughness: polygon order and radius-deviation "
                             "amplitude [mm] (half its peak-to-peak), on wheels WHEELS (all, or e.g. 1,2; default all); "
                             "repeatable; a line at order x v / (2 pi R) (models/excitations/README.md)")
    parser.add_argument("--weld", action="append", default=None, metavar="[dip:|peak:]DEPTH_MM:LENGTH_M[:SPACING_M[:POSITION_M]]",
                        help="rail weld on top of the roughness: cosine dip (default) or peak of DEPTH_MM [mm] over "
                             "LENGTH_M [m], repeated every SPACING_M [m] or once, the first at POSITION_M [m] "
                             "(default 1 m past the run-in); repeatable")
    parser.add_argument("--excitation", default=None, metavar="NAME|FILE",
                        help="excitation model (models/excitations/: polygons, measured radius deviations, welds), "
                             "combined with --wheel-polygon and --weld")
    add_assembly_option(parser)
    parser.add_argument("--with-chain", action="store_true",
                        help="with --spring-model helix: also run the chain ride and draw both side by side")


def check_option_pairs(args) -> None:
    """Options the chosen spring model would ignore are refused, before any work."""
    helix = getattr(args, "spring_model", "chain") == "helix"
    if getattr(args, "with_chain", False) and not helix:
        raise ModelError("--with-chain without --spring-model helix: not allowed "
                         "(allowed: --with-chain with --spring-model helix; the chain ride is the default)")
    if getattr(args, "mat", False) and helix:
        raise ModelError("--mat with --spring-model helix: not supported (allowed: --mat with --spring-model chain; "
                         "the helix ride writes summary.json and spectra.csv)")


def settings_from_args(args) -> RideSettings:
    s = RideSettings(speed=args.speed * KMH, duration=args.duration, run_in=args.run_in, dt=args.dt,
                     output_rate=args.output_rate, seed=RideSettings.seed if args.seed is None else args.seed,
                     contact=args.contact,
                     coupling="moving" if args.moving else "fixed", damping=args.damping,
                     spring_model=getattr(args, "spring_model", "chain"),
                     assembly=getattr(args, "assembly", None) or RideSettings.assembly)
    s.validate()
    return s


def _progress(disabled: bool):
    if disabled or not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm
    bar = tqdm(total=100, file=sys.stderr, desc="integrating", unit="%", leave=False)

    def update(frac):
        bar.n = int(100 * frac)
        bar.refresh()
    return update, bar


def text_summary(s: dict) -> str:
    inp = s["inputs"]["model"]["settings"]
    changed = s["inputs"].get("overrides")
    lines = [f"Ride: {ride_case(s['inputs']['model'])}"
             + (f" with --set {overrides_text(changed.items())}" if changed else "")
             + spring_file_text(s["inputs"].get("spring_file")) + "; "
             f"{analysed(s['analysed_s'], inp['speed'], s['simulated_time_s'], inp['run_in'])}",
             f"  {s['sim_seconds_per_wall_second']:.2f} simulated s per wall s; spectra: Welch {s['welch']['segment_s']:g} s "
             f"Hann segments, {s['welch']['averages_equivalent']:.1f} equivalent averages (95 % interval of a PSD bin "
             + "{:+.1f}/{:+.1f} dB)".format(*psd_bin_interval_dB(s['welch']['averages_equivalent'])),
             *([f"  moving vehicle over discrete supports ({s['moving']['rail_length_m']:g} m {s['moving']['rail']}, "
                f"{s['moving']['track_coordinates']} track coordinates): sleeper passing at "
                f"{s['moving']['sleeper_passing_frequency_Hz']:.1f} Hz"] if "moving" in s else []),
             f"Stress at 1.2 coils from each end [MPa] (axle box 1); {RMS_DEFINITION}",
             f"  spring end     static  {rms_label():>12s}  max|dyn|  peak [Hz]  damage/km (rainflow, Dirlik)  life [km]"]
    for r in s["stress_locations"]:
        if r["axle_box"] == 1:
            lines.append(f"  {r['spring']:6s} {r['end']:6s} {r['static_MPa']:8.1f} {r['rms_dynamic_MPa']:13.2f} "
                         f"{r['max_abs_dynamic_MPa']:8.2f} {r['peak_frequency_Hz']:9.1f}  "
                         f"{r.get('damage_per_km_rainflow', float('nan')):10.2e} {r.get('damage_per_km_dirlik', float('nan')):10.2e}"
                         f"      {r.get('life_km', float('nan')):9.2e}")
    lines.append(f"Contact forces [kN]:  wheel  static  {rms_label()}  peak [Hz]  contact loss")
    for c in s["contact"]:
        lines.append(f"  {c['wheel']:20d} {c['static_N'] / 1e3:7.2f} {c['rms_dynamic_N'] / 1e3:12.2f} "
                     f"{c['peak_frequency_Hz']:9.1f}  {100 * c['contact_loss_fraction']:.2f} %")
    for sp in SPRING_NAMES:
        a = s["stress_along_spring"][sp]
        i = int(np.argmax(a["rms_dynamic_MPa"]))
        lines.append(f"Largest dynamic stress ({rms_label()}) along the {sp} spring (axle box 1): "
                     f"{a['rms_dynamic_MPa'][i]:.2f} MPa "
                     f"at {a['coils_from_bottom'][i]:.2f} coils from the bottom")
    lines += critical_position_lines(s.get("critical_position"))
    if "files" in s:
        lines.append(f"Files in {s['out_dir']}: " + ", ".join([*s["files"].values(), "summary.json"]))
    lines[1:1] = [f"warning: {w}" for w in s.get("spring_models", {}).get("warnings", [])]
    return "\n".join(lines)


def spring_file_text(given: dict | None) -> str:
    """' with --spring FILE (replacing NAME)' for headers, or nothing."""
    return "" if not given else f" with --spring {given['file']} (replacing {given['replaces']})"


def warn_unused_seed(args, res) -> None:
    """A measured profile is run as measured: an explicit --seed has nothing to realise."""
    if args.seed is not None and res.info.get("roughness_spec") is None:
        warn(f"--seed {args.seed}: not used (--roughness {args.roughness} is a measured profile, not a spectrum "
             "to realise)")


def run(args):
    check_option_pairs(args)
    out = check_out_dir(args.out, args.force)
    settings = settings_from_args(args)
    progress, bar = _progress(args.no_progress or args.json)
    overrides = parse_overrides(args.overrides)
    spring = getattr(args, "spring", None)
    vehicle, track = ((args.vehicle, args.track) if not overrides
                      else models_with_overrides(args.vehicle, args.track, overrides, spring))
    if spring is not None and not overrides:
        vehicle = vehicle_with_spring_set(args.vehicle, spring)
    # without --out (no histories file to write) the chain ride keeps its records on disk in chunks:
    # memory flat in the duration (solvers/ride_records.py), the same summary
    streamed = {"records": "stream"} if out is None and settings.spring_model == "chain" else {}
    excitation = ride_excitation(getattr(args, "excitation", None), getattr(args, "wheel_polygon", None),
                                 getattr(args, "weld", None))
    excited = {"excitation": excitation} if excitation else {}
    try:
        res = simulate_ride(track, args.roughness, vehicle, settings, progress, **streamed, **excited)
    finally:
        if bar is not None:
            bar.close()
    warn_unused_seed(args, res)
    changed = {model_file_path(k): v for k, v in overrides}
    if settings.spring_model == "helix":
        from dataclasses import replace

        from metro_exudyn.cli.commands.ride_helix import helix_ride_output
        # the comparison runs the models the helix ride ran, --set overrides included
        chain = (simulate_ride(track, args.roughness, vehicle, replace(settings, spring_model="chain"), **excited)
                 if args.with_chain else None)
        summary, text = helix_ride_output(res, out, args.force, chain, changed,
                                          None if spring is None else spring_set_input(args.vehicle, spring))
        summary["peak_rss_MB"] = peak_rss_MB()
        return summary, text
    summary = summarise_ride(res)
    if overrides:
        summary["inputs"]["overrides"] = changed
    if spring is not None:
        summary["inputs"]["spring_file"] = spring_set_input(args.vehicle, spring)
    for message in ride_warnings(summary):
        warn(message)
    if out is not None:
        write_run_dir(out, args.force, summary, lambda d: write_outputs(d, res, summary, args.mat))
    summary.pop("_psd")
    summary["peak_rss_MB"] = peak_rss_MB()
    return summary, text_summary(summary)
