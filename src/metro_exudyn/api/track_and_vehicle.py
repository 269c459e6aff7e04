"""The track and the vehicle on their own (``metro-exudyn track``, ``metro-exudyn vehicle``): track
receptances and the P2 frequency against a wheel, the vehicle's static loads, modes and wheel
receptance."""
from __future__ import annotations

from typing import Callable

import numpy as np

from metro_exudyn.parts.track import load_track, unsprung_mass_receptance
from metro_exudyn.studies.track_study import FREQUENCY_HZ as TRACK_FREQUENCY_HZ
from metro_exudyn.studies.track_study import TRACKS as PAPER_TRACKS
from metro_exudyn.studies.track_study import summary as track_summary
from metro_exudyn.studies.track_study import track_result
from metro_exudyn.studies.vehicle_study import compute as characterise_vehicle

__all__ = ["load_track", "unsprung_mass_receptance", "TRACK_FREQUENCY_HZ", "PAPER_TRACKS", "track_summary",
           "track_result", "characterise_vehicle", "vehicle_wheel_receptance"]


def vehicle_wheel_receptance(vehicle) -> Callable[[np.ndarray], np.ndarray]:
    """The first wheel's point receptance of the free vehicle, f_Hz -> complex [m/N] (hysteretic;
    paper Fig. 5, 'wheel').  ``vehicle``: a model name, a TOML file or a loaded Vehicle."""
    from metro_exudyn.parts.vehicle import Vehicle, load_vehicle
    from metro_exudyn.solvers.vehicle_response import linear_vehicle, wheel_point_receptance
    lv = linear_vehicle(vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle))
    return lambda f: wheel_point_receptance(lv, f)
