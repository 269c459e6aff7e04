"""`metro-exudyn track`: track receptances, static stiffness and P2 frequency per track (paper Fig. 5).

Analytical receptances are the paper's model (infinite Timoshenko rail, hysteretic damping); the
modal column is the Craig-Bampton substructure handed to Exudyn (viscous damping, or with
``--damping maxwell`` the generalized Maxwell series of the ride's option), evaluated from
its own matrices at the first wheel.  The wheel receptance is the vehicle model's own point
receptance (``--wheel vehicle``, default; paper Fig. 5) or a pure unsprung mass (``--wheel mass``).
P2 is the receptance crossing at which wheel and track resonate (vehicle_response.p2_frequency;
for a pure mass the single crossing).
"""
from __future__ import annotations

from metro_exudyn.api.track_and_vehicle import (
    PAPER_TRACKS,
    TRACK_FREQUENCY_HZ,
    load_track,
    track_result,
    track_summary,
    unsprung_mass_receptance,
    vehicle_wheel_receptance,
)
from metro_exudyn.model.config import ModelError
from metro_exudyn.output.files import check_out_dir
from metro_exudyn.output.track_files import _write


def add_arguments(parser):
    parser.add_argument("--track", default=",".join(PAPER_TRACKS),
                        help=f"comma-separated track names or TOML files (default {','.join(PAPER_TRACKS)})")
    parser.add_argument("--wheel", default="vehicle", choices=("vehicle", "mass"),
                        help="wheel receptance: the vehicle model's own (default) or a free unsprung mass")
    parser.add_argument("--vehicle", default="metro_b", help="vehicle model name or TOML file (--wheel vehicle)")
    parser.add_argument("--unsprung-mass", type=float, default=900.0, metavar="KG",
                        help="unsprung mass per wheel with --wheel mass [kg] (default 900)")
    parser.add_argument("--damping", default="viscous", choices=("viscous", "maxwell"),
                        help="the modal track's loss factors as the ride integrates them: viscous dashpots "
                             "(default, the ride's default) or Maxwell series (ride --damping maxwell)")






def _wheel(args, wheel_receptance):
    """(unsprung mass or None, receptance f -> complex [m/N], label) of the wheel to compare with."""
    if wheel_receptance is not None:
        return None, wheel_receptance, "wheel: vehicle model"
    if args.wheel == "vehicle":
        return None, vehicle_wheel_receptance(args.vehicle), f"wheel: vehicle {named_model(args.vehicle, 'vehicle')} (hysteretic)"
    if not args.unsprung_mass > 0:
        raise ModelError(f"--unsprung-mass: {args.unsprung_mass:g} kg out of range (allowed: > 0)")
    return (args.unsprung_mass, unsprung_mass_receptance(args.unsprung_mass),
            f"wheel: unsprung mass {args.unsprung_mass:g} kg")


def named_model(name, kind):
    from metro_exudyn.output.headers import named_model as named
    return named(name, kind)


def run(args, wheel_receptance=None):
    """``wheel_receptance``: callable f_Hz -> complex wheel point receptance [m/N]; None: --wheel."""
    names = [n.strip() for n in args.track.split(",") if n.strip()]
    if not names:
        raise ModelError("--track: give at least one track name")
    mass, wheel_receptance, wheel_label = _wheel(args, wheel_receptance)
    out = check_out_dir(args.out, args.force)
    tracks = [load_track(n) for n in names]
    f = TRACK_FREQUENCY_HZ
    damping = getattr(args, "damping", "viscous")
    results = {t.name: track_result(t, f, wheel_receptance, damping=damping) for t in tracks}

    summary = track_summary(results, f, mass)

    if out is not None:
        _write(out, args.force, f, results, wheel_receptance, wheel_label, summary)
    return summary, _text(results, wheel_label)




def _text(results, wheel_label) -> str:
    from metro_exudyn.output.headers import model_file
    lines = [f"Track receptances, 1-300 Hz: "
             f"{', '.join(model_file(r['track'].source, name) for name, r in results.items())}; P2 against {wheel_label}",
             f"{'track':8s} {'static stiffness':>17s} {'receptance peak':>28s} {'P2':>8s} {'paper P2':>9s}"]
    for name, r in results.items():
        fp, ap = r["peaks"][0]
        paper = r["track"].paper_p2_frequency
        lines.append(f"{name:8s} {r['static_stiffness_N_per_m'] / 1e6:12.1f} MN/m {ap:12.3e} m/N at {fp:5.1f} Hz "
                     f"{r['p2_frequency_Hz']:5.1f} Hz {paper if paper is not None else float('nan'):6.0f} Hz")
    lines.append("modal substructure (Craig-Bampton, viscous) vs analytical with the same viscous damping:")
    for name, r in results.items():
        m = r["modal_size"]
        lines.append(f"  {name}: L = {m['rail_length_m']:g} m, {m['n_modes']} modes below {m['cutoff_frequency_Hz']:g} Hz, "
                     f"{m['n_coordinates']} coordinates, nnz M/K/D = {m['nnz']['mass']}/{m['nnz']['stiffness']}/"
                     f"{m['nnz']['damping']}; max error {r['modal_error_dB']:.2f} dB; viscous vs hysteretic "
                     f"model form up to {r['viscous_vs_hysteretic_dB']:.1f} dB")
    for name, r in results.items():
        lines.append(f"  {name}: modal track ({r['modal_damping']}) vs analytical (hysteretic), 10-300 Hz: "
                     f"max {r['modal_vs_hysteretic_max_dB']:.2f} dB at {r['modal_vs_hysteretic_at_Hz']:.0f} Hz")
    return "\n".join(lines)
