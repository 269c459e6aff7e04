"""Track receptances (paper Fig. 5): analytical and modal, transfer at the wheel spacings, P2 against a wheel."""
from __future__ import annotations

import numpy as np

from metro_exudyn.assembly.track_modal import ModalTrack
from metro_exudyn.parts.track import receptance, static_stiffness
from metro_exudyn.solvers.vehicle_response import p2_frequency

TRACKS = ("slab60", "slab20", "booted")


# Wheel spacings reported as transfer receptances [m]: within a bogie (2.2 m, paper's JSON key) and
# between bogie centres (12.6 m)
WHEEL_X = (0.0, 2.2, 12.6, 14.8)


FREQUENCY_HZ = np.arange(1.0, 301.0, 1.0)


def _peaks(f, a):
    """Local maxima of |alpha| on the grid: [(frequency_Hz, abs_m_per_N), ...], largest first."""
    i = np.nonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    return sorted(((float(f[j]), float(a[j])) for j in i), key=lambda p: -p[1])


CHECK_BAND_HZ = (10.0, 300.0)   # modal track against the paper's hysteretic receptance


def track_result(track, frequency_Hz, wheel_receptance, wheel_x=WHEEL_X, damping: str = "viscous") -> dict:
    """Everything the command reports for one track (plain numbers and arrays).  ``damping``: the
    modal track's, as the ride integrates it ("viscous" dashpots or "maxwell" series)."""
    f = np.asarray(frequency_Hz, dtype=float)
    a = receptance(track, f)
    modal = ModalTrack.from_track(track)
    cb = modal.craig_bampton(modal.centred(wheel_x))
    a_viscous_modal = cb.wheel_receptance(f)[:, 0, 0]
    a_modal = cb.maxwell_system().wheel_receptance(f)[:, 0, 0] if damping == "maxwell" else a_viscous_modal
    a_viscous = receptance(track, f, damping="viscous")
    band = (f >= CHECK_BAND_HZ[0]) & (f <= CHECK_BAND_HZ[1])
    modal_vs_hyst = 20 * np.log10(np.abs(a_modal[band]) / np.abs(a[band]))
    x = np.asarray(wheel_x, dtype=float)
    distances = (x[1] - x[0], x[2] - x[0])
    return {
        "track": track,
        "static_stiffness_N_per_m": static_stiffness(track),
        "p2_frequency_Hz": p2_frequency(a, wheel_receptance(f), f),
        "analytical": a,
        "modal": a_modal,
        "transfer": {f"{d:g}": receptance(track, f, d) for d in distances},
        "peaks": _peaks(f, np.abs(a)),
        "modal_damping": damping,
        "modal_vs_hysteretic_max_dB": float(np.max(np.abs(modal_vs_hyst))),
        "modal_vs_hysteretic_at_Hz": float(f[band][np.argmax(np.abs(modal_vs_hyst))]),
        "modal_error_dB": float(np.max(np.abs(20 * np.log10(np.abs(a_viscous_modal) / np.abs(a_viscous))))),
        "viscous_vs_hysteretic_dB": float(np.max(np.abs(20 * np.log10(np.abs(a_viscous) / np.abs(a))))),
        "modal_size": {"rail_length_m": modal.length, "cutoff_frequency_Hz": track.modal.cutoff_frequency,
                       "n_modes": modal.n_modes, "n_coordinates": cb.n_coordinates, "nnz": cb.nnz},
    }


def summary(results: dict, frequency_Hz, unsprung_mass: float | None) -> dict:
    """The command's --json document: static stiffness, P2 and the receptances of every track."""
    return {"tracks": {name: {
        "static_stiffness_N_per_m": r["static_stiffness_N_per_m"],
        "p2_frequency_Hz": r["p2_frequency_Hz"],
        "unsprung_mass_kg": unsprung_mass,
        "receptance": {"frequency_Hz": frequency_Hz,
                       "analytical_point_abs_m_per_N": np.abs(r["analytical"]),
                       "analytical_point_phase_rad": np.angle(r["analytical"]),
                       "modal_point_abs_m_per_N": np.abs(r["modal"]),
                       "analytical_transfer_abs_m_per_N": {k: np.abs(v) for k, v in r["transfer"].items()}},
    } for name, r in results.items()}}
