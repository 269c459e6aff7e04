#!/usr/bin/env python3
"""Refit the time-domain loss-factor element (models/damping/maxwell.toml) and show what it reaches:
per loss factor of the default models the fitted generalized Maxwell series (equilibrium ratio,
branch ratios and relaxation frequencies), its largest storage and loss-factor errors over the fit
band against the hysteretic k (1 + i eta), the constant-loss (Kramers-Kronig) storage rise over the
band, and the ride's modal track (Maxwell layers) against the paper's hysteretic infinite rail over
10-300 Hz, beside the viscous dashpots'.  ``--search``: the fit's own knobs (fit band, storage
weight) on a grid, ranked by the largest track-receptance error over the three tracks (what the
issue measures).  Usage: python scripts/fit_damping.py [--json] [--search]."""
from __future__ import annotations

import argparse
import dataclasses
import itertools
import json

import numpy as np

from metro_exudyn.assembly.track_modal import ModalTrack
from metro_exudyn.model.record import to_jsonable
from metro_exudyn.parts.track import load_track, receptance
from metro_exudyn.parts.vehicle import load_vehicle
from metro_exudyn.parts.viscoelastic import constant_loss_storage_rise, default_maxwell_settings, fit_errors

TRACKS = ("slab60", "slab20", "booted")


def _db(a, b):
    return 20.0 * np.log10(np.abs(a) / np.abs(b))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--search", action="store_true", help="grid of fit bands and storage weights, ranked")
    a = ap.parse_args()
    ms = default_maxwell_settings()
    if a.search:
        search(ms)
        return
    v = load_vehicle()
    etas = {"rubber pad (spring set)": v.spring_set.pad.loss_factor, "arm bush": v.bush_loss_factor}
    for name in TRACKS:
        t = load_track(name)
        etas[f"{name} fastener"] = t.fastener.loss_factor
        if t.two_layer:
            etas[f"{name} boot"] = t.boot.loss_factor
    etas["rail (kept viscous)"] = load_track("slab60").rail.loss_factor
    elements = {}
    for label, eta in etas.items():
        s = ms.series(eta)
        elements[label] = {"loss_factor": eta, "series": s, "errors": fit_errors(s),
                           "constant_loss_storage_rise": constant_loss_storage_rise(eta, ms.fit_band_Hz)}
    f = np.geomspace(10.0, 300.0, 300)
    tracks = {}
    for name in TRACKS:
        t = load_track(name)
        mt = ModalTrack.from_track(t)
        cb = mt.craig_bampton(mt.centred(v.wheel_x))
        hyst = receptance(t, f, 0.0, "hysteretic")
        row = {}
        for label, h in (("maxwell", cb.maxwell_system(ms).wheel_receptance(f)[:, 0, 0]),
                         ("viscous", cb.wheel_receptance(f, "viscous")[:, 0, 0])):
            e = _db(h, hyst)
            i = int(np.argmax(np.abs(e)))
            row[label] = {"max_abs_dB": float(abs(e[i])), "at_Hz": float(f[i]), "rms_dB": float(np.sqrt(np.mean(e**2)))}
        row["maxwell_track_coordinates"] = cb.maxwell_system(ms).n_coordinates
        tracks[name] = row
    out = {"settings": ms, "elements": elements, "track_point_receptance_vs_hysteretic_10_300Hz": tracks}
    if a.json:
        print(json.dumps(to_jsonable(out), indent=2))
        return
    print(f"generalized Maxwell series: {ms.n_branches} branches, fit band {ms.fit_band_Hz[0]:g}-{ms.fit_band_Hz[1]:g} Hz "
          f"({ms.source})")
    for label, el in elements.items():
        s, e = el["series"], el["errors"]
        print(f"  {label:26s} eta {el['loss_factor']:<6g} r0 {s.equilibrium_ratio:.4f}  r_j "
              + " ".join(f"{r:.4f}@{fj:.1f}Hz" for r, fj in zip(s.branch_ratios, s.branch_frequencies_Hz))
              + f"  | storage {e['storage_ratio_range'][0]:.3f}-{e['storage_ratio_range'][1]:.3f} k, loss factor "
              f"{e['loss_factor_range'][0]:.4g}-{e['loss_factor_range'][1]:.4g}; constant-loss storage rise "
              f"x{el['constant_loss_storage_rise']:.2f}")
    print("ride's modal track (Maxwell layers) against the hysteretic infinite rail, point receptance 10-300 Hz:")
    for name, row in tracks.items():
        m, vv = row["maxwell"], row["viscous"]
        print(f"  {name:7s} maxwell max {m['max_abs_dB']:.2f} dB at {m['at_Hz']:.0f} Hz, rms {m['rms_dB']:.2f} dB "
              f"({row['maxwell_track_coordinates']} coordinates) | viscous max {vv['max_abs_dB']:.2f} dB at "
              f"{vv['at_Hz']:.0f} Hz, rms {vv['rms_dB']:.2f} dB")


def search(ms) -> None:
    """Fit band and storage weight on a grid: the largest |dB| of the ride's modal track against
    the hysteretic infinite rail (10-300 Hz, point receptance under wheel 1) over the three tracks."""
    v = load_vehicle()
    f = np.geomspace(10.0, 300.0, 90)
    cases = {}
    for name in TRACKS:
        t = load_track(name)
        mt = ModalTrack.from_track(t)
        cases[name] = (mt.craig_bampton(mt.centred(v.wheel_x)), receptance(t, f, 0.0, "hysteretic"))
    rows = []
    for f1, f2, w in itertools.product((2.0, 5.0, 10.0, 20.0), (200.0, 300.0, 400.0), (1.0, 2.0, 3.0, 5.0, 8.0)):
        trial = dataclasses.replace(ms, fit_band_Hz=(f1, f2), storage_weight=w)
        err = {n: float(np.abs(_db(cb.maxwell_system(trial).wheel_receptance(f)[:, 0, 0], h)).max())
               for n, (cb, h) in cases.items()}
        rows.append((max(err.values()), f1, f2, w, err))
    rows.sort(key=lambda r: r[0])
    print(f"{'fit band [Hz]':>14s} {'weight':>6s} {'worst [dB]':>10s}  " + "  ".join(f"{n:>7s}" for n in TRACKS))
    for worst, f1, f2, w, err in rows:
        mark = "  <- models/damping/maxwell.toml" if (f1, f2) == tuple(ms.fit_band_Hz) and w == ms.storage_weight else ""
        print(f"{f1:6g}-{f2:<7g} {w:6g} {worst:10.2f}  " + "  ".join(f"{err[n]:7.2f}" for n in TRACKS) + mark)


if __name__ == "__main__":
    main()
