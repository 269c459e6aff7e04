"""The stresses of one ride for its fatigue analysis: total-stress histories at the 1.2-coil
positions (paper §4.1) and in every chain element, their static (preload) stresses from the model's
static solution, and where each came from; built from a ride result or read back from the
directory ``metro-exudyn ride --out`` writes (``summary.json``, ``histories.npz``)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from metro_exudyn.analysis import fatigue as fa
from metro_exudyn.analysis.records import ENDS, SENSOR_COILS
from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.spring import SPRING_NAMES

N_AXLE_BOXES = 4


# --- the stresses of one ride ---------------------------------------------------------------

@dataclass(frozen=True)
class RideStress:
    """Total-stress histories of one ride [Pa] at the 1.2-coil positions and every chain element.

    ``segments`` rows are time, columns the chain elements top first (as ``segment_coils_from_bottom``).
    ``static_Pa`` / ``segment_static_Pa``: the static (preload) stress of the model's static solution,
    where the source had it (a key missing: not available); ``provenance`` says where the static
    stresses and the coil counts came from (recorded in the fatigue outputs)."""

    fs_Hz: float
    speed_m_per_s: float
    locations: dict                  # (axle_box 1..4, spring, end) -> [n_t]
    segments: dict                   # (axle_box 1..4, spring) -> [n_t, n_seg]
    segment_coils_from_bottom: dict  # spring -> [n_seg], top first
    static_Pa: dict                  # (axle_box, spring, end) -> static (preload) stress [Pa]
    total_coils: dict                # spring -> n_t (active + dead)
    active_coils: dict               # spring -> n
    case: dict = field(default_factory=dict)   # track, roughness, seed (for titles and records)
    segment_static_Pa: dict = field(default_factory=dict)   # (axle_box, spring) -> [n_seg] static stress [Pa]
    provenance: dict = field(default_factory=dict)          # static_stress, spring_set: their source
    wire_diameter: dict = field(default_factory=dict)       # spring -> d [m] (a wire-dependent S-N curve needs it)

    @property
    def n_samples(self) -> int:
        return len(next(iter(self.locations.values())))

    @property
    def duration_s(self) -> float:
        return self.n_samples / self.fs_Hz

    @property
    def distance_km(self) -> float:
        return self.speed_m_per_s * self.duration_s / 1000.0

    def dead_coils_per_end(self, spring: str) -> float:
        return 0.5 * (self.total_coils[spring] - self.active_coils[spring])


def stress_from_result(res) -> RideStress:
    """The stresses of a :class:`metro_exudyn.solvers.ride.RideResult` (same as its histories.npz)."""
    from metro_exudyn.analysis.ride_summary import segment_static_stress, segment_stress, sensor_stress
    locs, static, segs, seg_static, pos = {}, {}, {}, {}, {}
    for a in range(N_AXLE_BOXES):
        for spring in SPRING_NAMES:
            for end in ENDS:
                x, st = sensor_stress(res, a, spring, end)
                locs[(a + 1, spring, end)], static[(a + 1, spring, end)] = np.asarray(x, dtype=float), float(st)
            pos[spring], segs[(a + 1, spring)] = segment_stress(res, a, spring)
            seg_static[(a + 1, spring)] = segment_static_stress(res, a, spring)
    ss = res.vehicle.spring_set
    return RideStress(
        fs_Hz=float(res.fs), speed_m_per_s=float(res.settings.speed), locations=locs, segments=segs, static_Pa=static,
        segment_coils_from_bottom={k: np.asarray(v, dtype=float) for k, v in pos.items()},
        total_coils={s: ss.spring(s).total_coils for s in SPRING_NAMES},
        active_coils={s: ss.spring(s).active_coils for s in SPRING_NAMES},
        case={"track": getattr(res.info.get("track"), "name", res.info.get("track")),
              "roughness": res.info.get("roughness"), "seed": res.settings.seed},
        segment_static_Pa=seg_static,
        provenance={"static_stress": "the ride's static solution", "spring_set": "the ride's vehicle model"},
        wire_diameter={s: float(ss.spring(s).wire_diameter) for s in SPRING_NAMES})


def load_run_dir(run_dir, spring_set=None) -> tuple[RideStress, dict]:
    """(stresses, ride summary) of a ``metro-exudyn ride --out RUN_DIR`` directory.

    Parameters
    ----------
    run_dir : path
        The directory.
    spring_set : SpringSet, optional
        The spring set the ride ran with, needed only if ``summary.json`` does not record one
        (every ride records its resolved model); it must agree with a recorded one.

    The static stresses are the ride's static solution as recorded: ``static_MPa`` of each
    1.2-coil record of ``summary.json`` and ``segment_static_stress_axle{a}_{spring}_Pa`` of
    ``histories.npz``; where a file lacks them they are left out (``mean_stress="static"`` then
    fails with a ModelError), never replaced by the history mean.  Missing directory or file,
    missing key or a NaN/inf in a stress history: ModelError naming the file."""
    d = Path(run_dir)
    if not d.is_dir():
        raise ModelError(f"{d}: run directory not found (expected the --out DIR of 'metro-exudyn ride')")
    summary_file, hist_file = d / "summary.json", d / "histories.npz"
    for p in (summary_file, hist_file):
        if not p.is_file():
            raise ModelError(f"{p}: file not found (expected in the --out DIR of 'metro-exudyn ride')")
    try:
        summary = json.loads(summary_file.read_text(encoding="utf-8"))
        settings = summary["inputs"]["model"]["settings"]
        speed = float(settings["speed"])
        model = summary["inputs"]["model"]
    except (ValueError, KeyError, TypeError) as e:
        raise ModelError(f"{summary_file}: not a ride summary ({type(e).__name__}: {e})") from None
    try:
        h = np.load(hist_file)
        arrays = {k: h[k] for k in h.files}
    except Exception as e:  # noqa: BLE001 - any unreadable archive is the same user error
        raise ModelError(f"{hist_file}: cannot read ({type(e).__name__}: {e})") from None

    def get(key, ndim):
        if key not in arrays:
            raise ModelError(f"{hist_file}: key '{key}' missing")
        try:
            return fa.check_history(arrays[key], f"{hist_file}: {key}", ndim=ndim)
        except ModelError as e:
            raise ModelError(str(e)) from None

    t = get("t_s", 1)
    if t.size < 3 or not np.all(np.diff(t) > 0):
        raise ModelError(f"{hist_file}: t_s must be increasing with >= 3 samples")
    fs = 1.0 / float(np.mean(np.diff(t)))
    locs, segs, pos = {}, {}, {}
    for a in range(1, N_AXLE_BOXES + 1):
        for spring in SPRING_NAMES:
            for end in ENDS:
                locs[(a, spring, end)] = get(f"stress_axle{a}_{spring}_{end}_Pa", 1)
            segs[(a, spring)] = get(f"segment_stress_axle{a}_{spring}_Pa", 2)
            pos[spring] = get(f"segment_coils_from_bottom_{spring}", 1)
    static = {}
    for r in summary.get("stress_locations", []):
        key = (r.get("axle_box"), r.get("spring"), r.get("end"))
        if key in locs and r.get("static_MPa") is not None and r.get("coils_from_end", SENSOR_COILS) == SENSOR_COILS:
            static[key] = float(r["static_MPa"]) * 1e6
    seg_static = {k: get(f"segment_static_stress_axle{k[0]}_{k[1]}_Pa", 1) for k in segs
                  if f"segment_static_stress_axle{k[0]}_{k[1]}_Pa" in arrays}
    (total, active), spring_source = _coil_counts(model.get("vehicle", {}).get("spring_set"), spring_set, summary_file)
    track = model.get("track")
    rs = RideStress(fs_Hz=fs, speed_m_per_s=speed, locations=locs, segments=segs, static_Pa=static,
                    segment_coils_from_bottom=pos, total_coils=total, active_coils=active,
                    case={"track": track.get("name") if isinstance(track, dict) else track,
                          "roughness": model.get("roughness"), "seed": settings.get("seed")},
                    segment_static_Pa=seg_static,
                    provenance={"static_stress": f"the ride's static solution as recorded in {summary_file.name} "
                                                 f"({len(static)} of {len(locs)} positions) and {hist_file.name} "
                                                 f"({len(seg_static)} of {len(segs)} springs)",
                                "spring_set": spring_source},
                    wire_diameter=_wire_diameters(model.get("vehicle", {}).get("spring_set"), spring_set))
    return rs, summary


def _wire_diameters(recorded: dict | None, given) -> dict:
    """spring -> wire diameter [m]: the ride's recorded spring set, else the one given, else none."""
    try:
        return {s: float(recorded[s]["wire_diameter"]) for s in SPRING_NAMES}
    except (KeyError, TypeError, ValueError):
        return {} if given is None else {s: float(given.spring(s).wire_diameter) for s in SPRING_NAMES}


def _coil_counts(recorded: dict | None, given, summary_file: Path) -> tuple[tuple[dict, dict], str]:
    """((total, active) coils per spring, their source): the ride's recorded spring set, or the
    one given when the summary has none; both present must agree; neither: ModelError."""
    from_given = None if given is None else ({s: float(given.spring(s).total_coils) for s in SPRING_NAMES},
                                             {s: float(given.spring(s).active_coils) for s in SPRING_NAMES})
    try:
        from_record = ({s: float(recorded[s]["total_coils"]) for s in SPRING_NAMES},
                       {s: float(recorded[s]["active_coils"]) for s in SPRING_NAMES})
    except (KeyError, TypeError, ValueError):
        if from_given is None:
            raise ModelError(f"{summary_file}: inputs.model.vehicle.spring_set (total_coils, active_coils of "
                             f"{' and '.join(SPRING_NAMES)}) missing; pass the ride's spring set "
                             "(load_run_dir(run_dir, spring_set=...))") from None
        return from_given, "given to load_run_dir (the summary records none)"
    if from_given is not None and from_given != from_record:
        raise ModelError(f"{summary_file}: the recorded spring set (coils {from_record}) differs from the one "
                         f"given (coils {from_given}); allowed: the ride's own spring set")
    return from_record, f"the ride's vehicle model as recorded in {summary_file.name}"
