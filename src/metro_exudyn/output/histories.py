"""The ride's histories file: compact and self-describing (``histories.npz``, optionally ``.mat``).

Every recorded history (stress at the 1.2-coil positions and in every chain element, contact
forces, roughness under the wheels, displacements) is stored as float32 in a compressed NumPy
archive: at the stress levels of a spring (a few hundred MPa) float32 resolves about 40 Pa, six
orders of magnitude below the dynamic stress, and halves the file.  Beside them the archive holds
what is needed to read them without the summary: the sample rate, the static (preload) stresses,
the case (speed, track, roughness and its source, seed, model files), the units and meaning of every
array, and the resolved model record (``metadata_json``).  Rows are time; chain elements are listed
from the bottom up (``segment_coils_from_bottom_<spring>`` ascending).  The .mat file carries the
same arrays (1-D as N x 1 columns, as the N x k arrays), a ``metadata`` struct and the spectra.
"""
from __future__ import annotations

import json

import numpy as np

from metro_exudyn.model.bands import RMS_DEFINITION
from metro_exudyn.model.record import dumps
from metro_exudyn.model.units import KMH

FORMAT = "metro-exudyn ride histories, version 2"
STORED_DTYPE = np.float32

DESCRIPTIONS = {
    "t_s": ("s", "simulated time of each sample (the run-in before the first one is discarded)"),
    "contact_force_N": ("N", "total wheel-rail contact force, columns wheels 1-4 (leading first)"),
    "roughness_at_wheels_m": ("m", "roughness under each wheel, columns wheels 1-4"),
    "wheel_displacement_m": ("m", "dynamic vertical wheel displacement, columns wheels 1-4"),
    "frame_displacement_m": ("m", "bounce of the bogie frames, columns bogies 1-2"),
    "arm_rotation_rad": ("rad", "radial-arm rotation, columns axle boxes 1-4"),
    "stress_axle{a}_{spring}_{end}_Pa": ("Pa", "total shear stress (static + dynamic) 1.2 coils from the {end}, "
                                               "{spring} spring, axle box {a}"),
    "segment_stress_axle{a}_{spring}_Pa": ("Pa", "total shear stress of every chain element, columns from the "
                                                 "bottom up (segment_coils_from_bottom_{spring})"),
    "segment_static_stress_axle{a}_{spring}_Pa": ("Pa", "static (preload) shear stress of every chain element, "
                                                        "from the bottom up (segment_coils_from_bottom_{spring})"),
    "segment_coils_from_bottom_{spring}": ("coils", "chain-element midpoints, coils from the bottom end, ascending"),
}


def _describe(key: str) -> tuple[str, str]:
    import re
    for pattern, (unit, text) in DESCRIPTIONS.items():
        rx = "^" + re.sub(r"\\\{(\w+)\\\}", lambda m: f"(?P<{m.group(1)}>[a-z0-9]+)", re.escape(pattern)) + "$"
        m = re.match(rx, key)
        if m:
            return unit, text.format(**m.groupdict())
    raise KeyError(key)


def metadata(hist: dict, summary: dict, fs_Hz: float, static_Pa: dict) -> dict:
    """What a reader of the histories needs besides the arrays (JSON-ready)."""
    model = summary["inputs"]["model"]
    st = model["settings"]
    track = model.get("track") or {}
    vehicle = model.get("vehicle") or {}
    return {
        "format": FORMAT,
        "sample_rate_Hz": fs_Hz, "n_samples": int(len(hist["t_s"])), "stored_dtype": np.dtype(STORED_DTYPE).name,
        "case": {"speed_m_per_s": st["speed"], "speed_km_per_h": st["speed"] / KMH,
                 "track": track.get("name"), "track_file": track.get("source"),
                 "vehicle_file": vehicle.get("source"), "roughness": model.get("roughness"),
                 "roughness_source": model.get("roughness_source"), "roughness_kind": model.get("roughness_kind"),
                 "seed": st.get("seed") if model.get("roughness_kind") != "measured profile" else None,
                 "analysed_s": summary.get("analysed_s"), "run_in_s": st.get("run_in"),
                 "coupling": st.get("coupling"), "contact": st.get("contact")},
        "static_stress_Pa": static_Pa,
        "arrays": {k: dict(zip(("unit", "description"), _describe(k))) for k in hist},
        "rms_definition": RMS_DEFINITION,
        "package": summary["inputs"].get("package"), "version": summary["inputs"].get("version"),
    }


def write_histories(d, hist: dict, summary: dict, fs_Hz: float, static_Pa: dict, spectra: dict | None,
                    mat: bool) -> dict:
    """Write ``histories.npz`` (and ``histories.mat`` if ``mat``); returns the file list.

    Parameters
    ----------
    d : pathlib.Path
        Output directory (staged).
    hist : dict
        name -> array, rows time; names as in :data:`DESCRIPTIONS`.
    summary : dict
        The ride summary (its ``inputs`` record the resolved model, seed and version).
    fs_Hz : float
        Sample rate [Hz].
    static_Pa : dict
        stress history name -> static (preload) stress [Pa].
    spectra : dict, optional
        ``frequency_Hz`` and the PSD columns (also in spectra.csv), put into the .mat file.
    mat : bool
        Also write the MATLAB file.
    """
    meta = metadata(hist, summary, fs_Hz, static_Pa)
    full = {**meta, "inputs": summary["inputs"]}
    stored = {k: (np.asarray(v, dtype=STORED_DTYPE) if k != "t_s" and np.ndim(v) > 0 and len(v) > 100
                  else np.asarray(v)) for k, v in hist.items()}
    np.savez_compressed(d / "histories.npz", **stored, sample_rate_Hz=np.float64(fs_Hz),
                        metadata_json=np.array(dumps(full)))
    files = {"histories": "histories.npz"}
    if mat:
        from scipy.io import savemat
        mat_meta = json.loads(dumps(meta))
        mat_meta["arrays"] = {k: f"[{v['unit']}] {v['description']}" for k, v in mat_meta["arrays"].items()}
        mat_meta["static_stress_Pa"] = {k: v for k, v in static_Pa.items()}
        mat_meta["case"] = {k: ("" if v is None else v) for k, v in mat_meta["case"].items()}
        content = {**stored, "sample_rate_Hz": fs_Hz, "metadata": mat_meta, "metadata_json": dumps(full)}
        if spectra is not None:
            content["spectra"] = {k: np.asarray(v) for k, v in spectra.items()}
        savemat(d / "histories.mat", content, oned_as="column", do_compression=True, long_field_names=True)
        files["histories_mat"] = "histories.mat"
    return files


def read_metadata(path) -> dict:
    """The metadata record of a ``histories.npz`` (version 2 and later)."""
    with np.load(path) as h:
        return json.loads(str(h["metadata_json"]))
