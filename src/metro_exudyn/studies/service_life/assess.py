"""Service-life assessment of the primary springs on a line (duty cycle -> life in years).

1. Every distinct condition of the duty cycle runs once (one case per seed in the time domain)
   through the sweep engine's executor (local fork pool or Dask) into a resume store
   (``DIR/cases/<case id>.json``): a rerun of the same assessment skips the finished conditions.
2. Palmgren-Miner over sections, speeds, stretches and load cases: the damage a year at each
   1.2-coil position is ``sum_e distance_e [km/yr] * damage per km of e's condition``.
3. Critical position of each spring: the position of largest damage a year (seed mean).
4. Life at the critical position: ``L_c = 1 / D_year`` on the S-N curve, which stands for the
   survival probability its file states (P_c); every other P_s by the one conversion
   :func:`metro_exudyn.parts.materials.survival_life_factor`, applied once: median
   ``L_50 = L_c f(0.5)``, S-N lower bound ``L_c f(P_s)`` (= L_c at P_s = P_c), and with seeds::

       log10 L_low = log10 L_50 - sqrt((log10 f(0.5) - log10 f(P_s))^2 + (t_Ps,n-1 s_seed / sqrt(n))^2)

   where log10 f(0.5) - log10 f(P_s) = u_Ps s_N, s_N the S-N life scatter (log-normal,
   :mod:`metro_exudyn.parts.materials`), u_Ps the standard normal quantile, s_seed the standard deviation of log10 of the n per-seed annual
   damages (each seed a different roughness realisation: the scatter of a finite record, whose
   mean the median uses) and t the Student quantile for n - 1 degrees of freedom (no seed term
   with one seed or in the frequency domain; with a seed of zero or non-finite damage the log
   scatter does not exist and a ModelWarning says that the lower bound lacks it).

Time domain: rainflow (the primary estimate) and Dirlik over the Welch PSD; frequency domain:
Dirlik over the frequency model's stress PSD.

5. Validity: every condition carries the guards of :mod:`metro_exudyn.analysis.trust` (deflection
   beyond L0 - s_c - S_a, uncorrected shear peak above EN 13906-1's solid-length stress, corrected
   shear peak above the torsional yield, touching coils, wheels off the rail > 5 % of the time, a
   frequency-domain condition whose time-domain twin loses contact).  A condition failing one of
   the guards of a spring (or its own) is invalid for that spring; if invalid conditions carry more
   than 1 % of the spring's damage at its critical position, the spring has no valid life (its
   headline median and lower bound are null, ``status: "no valid life"``) and the life of the valid
   conditions alone is reported as such (``valid_only``), the invalid ones named.
6. Fleet numbers (duty file's [fleet]): :mod:`metro_exudyn.studies.service_life.fleet`.
7. Frequency against time domain: where the store holds the other domain's runs of a condition (an
   assessment in the other domain into the same DIR), the condition's ``domains`` compares them
   (:func:`domain_comparison`): the median life a year of that exposure alone in each domain at the
   spring's critical position, their factor, the reasons from the measured indicators, and the
   domain whose guards all hold.

Spring model (``SweepSettings.spring_model``, in every case id): the chain calibrated against the
drawing's helix (default) in either domain; the reduced helix in the frequency domain (about 20 s
CPU a condition against the chain's 3 s; the nine conditions of example_line take ~3 min CPU): the
damage and the critical position are the helix's (inner-fibre corrected shear), the validity guards
the same drawing's chain's, marked so.  The helix in the time domain is refused in one line
(:func:`check_spring_model`): the helix ride records the reduced coordinates of axle box 1 only, and
the line's damage, critical position and guards need the four axle boxes; running the chain there
instead would report a chain result as a helix one.
"""
from __future__ import annotations

import math
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from statistics import NormalDist

import numpy as np

from metro_exudyn.analysis.trust import failed_guards
from metro_exudyn.model.config import ModelError, warn
from metro_exudyn.parts.duty import DutyCycle
from metro_exudyn.parts.materials import DEFAULT_SN_CURVE, sn_curve_identity
from metro_exudyn.parts.spring import SPRING_NAMES
from metro_exudyn.studies.executor import check_executor
from metro_exudyn.studies.service_life.conditions import condition_cases, condition_key, run_condition
from metro_exudyn.studies.service_life.fleet import fleet_numbers, life_log10_std
from metro_exudyn.studies.sweep import CaseStore, SweepSettings
from metro_exudyn.studies.sweep.case import base_vehicle
from metro_exudyn.studies.sweep.run import run_pending

MARKER = "assess.json"             # marks a directory as an assessment's resume store


@dataclass
class Assessment:
    duty: DutyCycle
    domain: str
    seeds: list                     # seed numbers (time domain) or [None]
    survival_probability: float
    sn_summary: dict                # the shorter-lived spring's curve
    conditions: list                # one dict per exposure (section, stretch, speed, load case)
    positions: list                 # per 1.2-coil position: damage per year (seed mean, per seed)
    critical: dict                  # spring -> position dict
    life_years: dict                # spring -> {median, lower, ...}
    runs: list                      # the stored case rows (one per condition and seed)
    wall_time_s: float
    computed: list = field(default_factory=list)
    resumed: list = field(default_factory=list)
    failed: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)     # the conditions' shared settings (SweepSettings.spec)
    status: dict = field(default_factory=dict)       # spring -> validity status, invalid share, valid-only life
    fleet: dict | None = None                        # fleet numbers (fleet.fleet_numbers), None without [fleet]
    wire_critical: dict | None = None                # spring -> critical position on the wire (critical_position.line_critical)
    sn_curves: dict = field(default_factory=dict)    # spring -> the summary of the curve of its wire


def check_spring_model(domain: str, spring_model: str, option: str = "--spring-model", domain_option: str = "--domain") -> None:
    """The spring models assess runs: chain in either domain, helix in the frequency domain only."""
    from metro_exudyn.studies.sweep import SPRING_MODELS
    if spring_model not in SPRING_MODELS:
        raise ModelError(f"{option} {spring_model} not allowed (allowed: {', '.join(SPRING_MODELS)})")
    if spring_model == "helix" and domain != "frequency":
        raise ModelError(f"{option} helix with {domain_option} {domain} not allowed: the helix ride records axle box 1's "
                         f"wire only and the line needs all four (allowed: {domain_option} frequency with helix, or "
                         "chain in either domain)")


def primary_method(domain: str) -> str:
    return "rainflow" if domain == "time" else "dirlik"


def open_store(out: Path, force: bool) -> CaseStore:
    """DIR as the resume store: new, an earlier assessment's (resumed) or replaced with force."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ModelError(f"--out {out}: exists and is not a directory")
    if out.exists() and force:
        shutil.rmtree(out)
    if out.exists() and any(out.iterdir()) and not (out / MARKER).is_file():
        raise ModelError(f"--out {out}: exists and is not an assessment directory (no {MARKER}); "
                         f"use a new DIR or --force")
    store = CaseStore(out)
    store.cases_dir.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text('{"kind": "metro-exudyn assess"}\n', encoding="utf-8")
    return store


def run_cases(cases: list, store: CaseStore, executor: str = "local", workers: int | None = None,
              scheduler: str | None = None) -> tuple[list, list, dict]:
    """Run the cases not in the store; returns (computed ids, resumed ids, failed id -> error)."""
    return run_pending(run_condition, cases, store, executor, workers, scheduler)


def _check_spectra(duty: DutyCycle) -> None:
    from metro_exudyn.parts.roughness import open_spectrum
    for s in duty.sections:
        for st in s.stretches():
            try:
                open_spectrum(st.roughness, "--domain frequency", otherwise=", or --domain time")
            except ModelError as e:
                key = "corrugation.roughness" if st.label == "corrugated" else "roughness"
                raise ModelError(f"{duty.source}: sections.{s.name}.{key}: {e}") from None


def assess(duty: DutyCycle, out: Path, *, domain: str = "time", seeds: int = 3, settings: SweepSettings | None = None,
           survival_probability: float | None = None, executor: str = "local", workers: int | None = None,
           scheduler: str | None = None, force: bool = False, sn_curve: str | Path | None = None) -> Assessment:
    """Run (or resume) every condition of a duty cycle and sum the damage over the line.

    Parameters
    ----------
    duty : DutyCycle
        From :func:`metro_exudyn.parts.duty.load_duty`.
    out : Path
        The resume store (``out/cases/<case id>.json``); an earlier assessment's is resumed.
    domain : {"time", "frequency"}
        Time-domain rides (rainflow) or the frequency-domain model (Dirlik).
    seeds : int
        Roughness realisations per condition (time domain; the frequency domain has none).
    settings : SweepSettings, optional
        Ride length, time step, contact law (time) or damping (frequency) shared by all conditions.
    survival_probability : float, optional
        P_s of the lower bound (default: the S-N file's design survival probability).
    executor, workers, scheduler, force
        As for :func:`metro_exudyn.studies.sweep.run_sweep`.
    sn_curve : str or path, optional
        The S-N curve file (name under models/materials/ or a path; None: the default,
        :data:`metro_exudyn.parts.materials.DEFAULT_SN_CURVE`); EN 13906-1 diagrams give each spring
        the curve of its wire.  The curve and its file's hash are in every case id, and only the
        other domain's runs with the same curve are a condition's twins: a store never mixes curves.

    Returns
    -------
    Assessment
        Damage per year per exposure and position, critical positions, lives in years.
    """
    from metro_exudyn.parts.materials import load_sn_curve
    check_executor(executor, workers, scheduler)
    sn_curve = DEFAULT_SN_CURVE if sn_curve is None else str(sn_curve)
    sn = load_sn_curve(sn_curve)
    ps = sn.design_survival_probability if survival_probability is None else survival_probability
    if not 0 < ps < 1:
        raise ModelError(f"--survival {ps:g}: out of range (allowed: > 0 and < 1)")
    s = settings or SweepSettings(domain=domain)
    if s.domain != domain:
        raise ModelError(f"settings domain {s.domain} differs from domain {domain}")
    check_spring_model(domain, s.spring_model)
    if domain == "frequency":
        _check_spectra(duty)
        seeds = 1
    by_condition = condition_cases(duty, s, seeds, sn_curve)
    for cases in by_condition.values():
        cases[0].settings.validate()
    store = open_store(out, force)
    t0 = time.perf_counter()
    cases = [c for cs in by_condition.values() for c in cs]
    computed, resumed, failed = run_cases(cases, store, executor, workers, scheduler)
    wall = time.perf_counter() - t0
    if failed:
        first = next(iter(failed.values()))
        raise ModelError(f"{len(failed)} of {len(cases)} condition runs failed (first: {first}); finished "
                         f"ones are stored in {out}: rerun to retry the others")
    rows = {cid: store.read(cid) for cid in (c.case_id for c in cases)}
    other = domain_rows(store, "frequency" if domain == "time" else "time", sn_curve_identity(sn_curve)["sha256"],
                        s.spec().get("spring_set_sha256"), cases[0].settings.spec().get("excitation_sha256"))
    twins = other if domain == "frequency" else None
    result = summarise(duty, by_condition, rows, sn, ps, domain, twins, other)
    result.wall_time_s, result.computed, result.resumed = wall, computed, resumed
    unused = ("roughness", "track", "speed_km_per_h") + (("damping",) if domain == "time" else
                                                          ("duration", "run_in", "dt", "contact"))
    result.settings = {k: v for k, v in s.spec().items() if k not in unused}
    result.settings["spring_model"] = s.spring_model
    result.settings.update({k: v for k, v in cases[0].settings.spec().items() if k.startswith("excitation")})
    return result


def stored_damage(value) -> float:
    """A damage read back from a stored condition row: JSON has no infinity, so a damage that was
    infinite (a cycle beyond what the curve permits at its mean: fails at once) was stored as null;
    read as inf, not as NaN (np.array([None], float)), which no Miner sum or share can carry."""
    return math.inf if value is None else float(value)


def _damage_per_km(row: dict, method: str) -> np.ndarray:
    return np.array([stored_damage(p[f"damage_per_km_{method}"]) for p in row["positions"]], dtype=float)


def _twin_key(row: dict) -> tuple:
    return (row["track"], round(float(row["speed_km_per_h"]), 6), row["roughness"], round(float(row["car_body_mass_kg"]), 6))


def domain_rows(store: CaseStore, domain: str, sn_curve_sha256: str | None = None,
                spring_set_sha256: str | None = None, excitation_sha256: str | None = None) -> dict:
    """The runs of ``domain`` in the store (an earlier assessment in the other domain into the same
    DIR): (track, speed, roughness, car-body mass) -> their rows (one per seed), the conditions' twins;
    with ``sn_curve_sha256`` only the runs damaged on that curve file (a run that records no curve,
    from before the curve entered the rows, is nobody's twin then); only the runs of the same spring
    set (``spring_set_sha256``: the hash of the ``--spring`` file; None: the vehicle file's set) and of
    the same wheels (``excitation_sha256``: the duty file's excitation; None: round wheels)."""
    import json
    out: dict = {}
    for p in sorted(store.cases_dir.glob("*.json")):
        try:
            row = json.loads(p.read_text(encoding="utf-8"))
            if (row.get("domain") == domain and row.get("spring_set_sha256") == spring_set_sha256
                    and row.get("excitation_sha256") == excitation_sha256
                    and (sn_curve_sha256 is None or row.get("sn_curve_sha256") == sn_curve_sha256)):
                out.setdefault(_twin_key(row), []).append(row)
        except (ValueError, KeyError, TypeError, OSError):
            continue          # not a condition row: not a twin
    return out


LINEAR_RANGE_GUARDS = ("deflection", "solid_stress", "torsional_yield")


def _mean_damage_per_km(rows: list, where: tuple, method: str) -> float:
    return float(np.mean([next(stored_damage(p[f"damage_per_km_{method}"]) for p in r["positions"]
                               if (p["axle_box"], p["spring"], p["end"]) == where) for r in rows]))


def domain_comparison(time_rows: list, frequency_rows: list, spring_set, sn, distance_per_year_km: float,
                      curves: dict) -> dict:
    """Frequency against time domain on one condition run in both (their rows): per spring, at the
    1.2-coil position of the time-domain runs' largest rainflow damage (seed mean; the same whichever
    domain's assessment asks), the median life of this exposure alone in each domain (rainflow in the
    time domain, Dirlik in the frequency domain) and their factor; the reasons from the measured
    indicators (the time domain's contact loss and simulated coil contact, the guards beyond the
    linear range in either domain), and the domain whose guards all hold (``valid_domain``: time,
    frequency, both or neither)."""
    from metro_exudyn.analysis import trust
    from metro_exudyn.parts.materials import survival_life_factor
    twin = {_twin_key(time_rows[0]): time_rows}
    v = {"time": condition_validity(time_rows, spring_set, sn, "time", None),
         "frequency": condition_validity(frequency_rows, spring_set, sn, "frequency", twin)}
    out = {"n_time_runs": len(time_rows)}
    for sp in SPRING_NAMES:
        where = max(((p["axle_box"], sp, p["end"]) for p in time_rows[0]["positions"] if p["spring"] == sp),
                    key=lambda w: _mean_damage_per_km(time_rows, w, "rainflow"))
        c = curves[sp]
        to_median = survival_life_factor(0.5, c.survival_probability, c.log10_life_std)
        life = {}
        for dom, rows, method in (("time", time_rows, "rainflow"), ("frequency", frequency_rows, "dirlik")):
            d = _mean_damage_per_km(rows, where, method) * distance_per_year_km
            life[dom] = to_median / d if d > 0 else None
        out[sp] = {"axle_box": where[0], "end": where[2], "coils_from_end": 1.2,
                   "time_life_years": life["time"], "frequency_life_years": life["frequency"],
                   "factor": (life["time"] / life["frequency"]) if life["time"] and life["frequency"] else None}
    reasons = []
    loss = float(np.mean([r.get("contact_loss_fraction_worst_wheel", r["contact_loss_fraction"]) for r in time_rows]))
    if loss > 0:
        reasons.append(f"time domain: a wheel off the rail {100 * loss:.3g} % of the time (worst wheel); the linear "
                       f"frequency model keeps it on (its Gaussian probability of tension "
                       f"{100 * float(frequency_rows[0]['contact_loss_fraction']):.3g} %)")
    for sp in SPRING_NAMES:
        ct, cf = (v[dom][f"coil_contact_{sp}"] for dom in ("time", "frequency"))
        if ct["ok"] is False:
            reasons.append(f"time domain: {sp} coils touching {100 * ct['value']:.3g} % of the time (block stops "
                           "simulated where they close); the frequency model has no stop"
                           + (f" (Gaussian estimate {100 * cf['value']:.3g} %)" if cf["value"] is not None else ""))
        for dom in ("time", "frequency"):
            for g in LINEAR_RANGE_GUARDS:
                k = f"{g}_{sp}"
                if v[dom][k]["ok"] is False:
                    reasons.append(f"{dom} domain beyond the linear range: {trust.guard_text(k, v[dom][k])}")
    models = {dom: rows[0].get("spring_model", "chain") for dom, rows in (("time", time_rows), ("frequency", frequency_rows))}
    if models["time"] != models["frequency"]:
        reasons.append(f"spring models differ: {models['time']} (time), {models['frequency']} (frequency)")
    if not reasons:
        reasons.append("no guard fails in either domain and the wheels stay on the rail: the factor is the linear "
                       "model's and the damage method's (rainflow against Dirlik) difference")
    ok = {dom: not failed_guards(v[dom]) for dom in v}
    out.update(reasons=reasons, failed_guards_time=failed_guards(v["time"]),
               failed_guards_frequency=failed_guards(v["frequency"]),
               valid_domain="both" if all(ok.values()) else "time" if ok["time"] else
               "frequency" if ok["frequency"] else "neither")
    return out


def condition_validity(rows: list, spring_set, sn, domain: str, twins: dict | None) -> dict:
    """The guards of one condition (its rows: one per seed) {guard: {value, limit, ok}}: per spring
    the largest deflection and stress peaks over the seeds and the mean coil-contact fraction; the
    worst wheel's contact-loss fraction (time domain; the frequency domain's Gaussian probability of
    a tensile contact force); for a frequency-domain condition its time-domain twin's, where the
    store holds it ("not evaluated" otherwise)."""
    from metro_exudyn.analysis import trust
    v = {}
    if domain == "time" and all("contact_loss_fraction_worst_wheel" in r for r in rows):
        v["wheel_contact"] = trust.guard(float(np.mean([r["contact_loss_fraction_worst_wheel"] for r in rows])),
                                         trust.WHEEL_CONTACT_LIMIT)
    elif domain == "frequency":
        v["wheel_contact"] = trust.guard(float(rows[0]["contact_loss_fraction"]), trust.WHEEL_CONTACT_LIMIT,
                                         "Gaussian probability of a tensile contact force (the linear model cannot open)")
    else:
        v["wheel_contact"] = trust.guard(None, None, "not evaluated: the stored run predates the validity guards "
                                                     "(rerun with --force)")
    if domain == "time":
        v["frequency_twin_contact"] = trust.guard(None, None, "not applicable: a time-domain condition (wheel_contact "
                                                              "guards its own contact)")
    else:
        twin = (twins or {}).get(_twin_key(rows[0]))
        v["frequency_twin_contact"] = (
            trust.guard(None, None, "not evaluated: no time-domain run of this condition in the store (run "
                                    "assess --domain time into the same --out DIR)") if not twin else
            trust.guard(float(np.mean([r.get("contact_loss_fraction_worst_wheel", r["contact_loss_fraction"])
                                       for r in twin])), trust.TWIN_CONTACT_LIMIT,
                        f"{len(twin)} time-domain run(s) of this condition in the store"))
    for sp in SPRING_NAMES:
        ex = [r.get("extremes", {}).get(sp) for r in rows]
        if any(e is None for e in ex):
            merged = None
        else:
            fractions = [e["coil_contact_fraction"] for e in ex]
            merged = {k: max(e[k] for e in ex) for k in ("deflection_max_m", "corrected_peak_Pa", "uncorrected_peak_Pa")}
            merged["coil_contact_fraction"] = None if None in fractions else float(np.mean(fractions))
        v.update(trust.spring_guards(spring_set.spring(sp), merged, sn))
        note = _coil_contact_note(rows, [e["coil_contact_fraction"] if e else None for e in ex])
        if note:
            v[f"coil_contact_{sp}"]["note"] = note
    if rows[0].get("guards_spring_model"):       # a helix condition: its guards are the chain's (conditions.py)
        for k, g in v.items():
            if k.endswith(("_inner", "_outer")) or k == "wheel_contact":
                g["note"] = f"{g['note']}; " if g.get("note") else ""
                g["note"] += f"from the {rows[0]['guards_spring_model']}"
    return v


def _coil_contact_note(rows: list, fractions: list) -> str | None:
    """How a time-domain condition's closing coils were found, where they closed: simulated (the
    chains' block stops in the ride: a spring going solid) or detected only (the ride with the stops
    failed, its reason); None where no coil closed or the rows predate the record."""
    closed = [r for r, f in zip(rows, fractions) if f]
    if not closed or any("coil_contact_simulated" not in r for r in closed):
        return None
    failed = [r for r in closed if not r["coil_contact_simulated"]]
    note = f"simulated with the block stops in {len(closed) - len(failed)} of {len(closed)} run(s) where coils close"
    if failed:
        note += ("; detected only (linear chain) in seed(s) " + ", ".join(str(r["seed"]) for r in failed)
                 + f": {failed[0].get('stopped_run_failed')}")
    return note


def condition_label(row: dict) -> str:
    stretch = "" if row["stretch"] == "whole" else f" ({row['stretch']})"
    return f"{row['section']}{stretch}, {row['load_case']}, {row['speed_km_per_h']:.0f} km/h"


def damage_share(part: float, total: float) -> float:
    """``part`` / ``total`` of a Miner sum that may be infinite: a cycle beyond what the curve permits
    at its mean (equivalent amplitude inf, e.g. a peak over the diagram's cap) fails at once, so a
    part holding such a cycle is the whole damage (1.0) and a finite part of an infinite total none
    (0.0); inf / inf would be NaN, and a NaN share compares as "not above the limit"."""
    if math.isnan(part) or math.isnan(total):
        raise ValueError(f"damage share of {part!r} in {total!r}: not a number")
    if total <= 0:
        return 0.0
    if math.isinf(total):
        return 1.0 if math.isinf(part) else 0.0
    return part / total


def validity_status(per_year: np.ndarray, valid: np.ndarray, positions: list, spring: str, conditions: list,
                    curve, ps: float) -> dict:
    """A spring's status from its damage a year per exposure, seed and position ([n_exp, n_seed, n_pos])
    and which exposures are valid for it: the share of its damage (critical position, seed mean) from
    invalid conditions; above :data:`~metro_exudyn.analysis.trust.INVALID_SHARE_LIMIT` no valid life.
    The valid conditions' own life (their critical position) is reported either way."""
    from metro_exudyn.analysis.trust import INVALID_SHARE_LIMIT
    ks = [k for k, p in enumerate(positions) if p["spring"] == spring]
    mean = per_year.sum(axis=0).mean(axis=0)
    k_all = max(ks, key=lambda k: mean[k])
    total = float(mean[k_all])
    invalid = float(per_year[~valid, :, k_all].sum(axis=0).mean()) if np.any(~valid) else 0.0
    share = damage_share(invalid, total)
    out = {"status": "no valid life" if share > INVALID_SHARE_LIMIT else "valid", "invalid_share": share,
           "invalid_conditions": [condition_label(c) for c, ok in zip(conditions, valid) if not ok],
           "valid_only": None}
    if np.any(valid):
        kept = per_year[valid].sum(axis=0)                         # [n_seed, n_pos]
        k = max(ks, key=lambda j: kept[:, j].mean())
        lf = life_bounds(kept[:, k], curve, ps, where=f"{spring} spring, valid conditions only")
        p = positions[k]
        out["valid_only"] = {"median": lf["median"], "lower": lf["lower"], "damage_per_year": float(kept[:, k].mean()),
                             "critical_position": {"axle_box": p["axle_box"], "end": p["end"],
                                                   "coils_from_end": p["coils_from_end"]},
                             "n_conditions": int(np.sum(valid)), "log10_std": life_log10_std(lf)}
    return out


def summarise(duty: DutyCycle, by_condition: dict, rows: dict, sn, ps: float, domain: str,
              twins: dict | None = None, other: dict | None = None) -> Assessment:
    """Miner over the exposures, critical positions and lives from the stored condition rows; the
    validity guards of every condition and each spring's status (:func:`validity_status`); with
    ``other`` (the other domain's rows in the store, :func:`domain_rows`) each condition run in both
    domains compared (``domains``, :func:`domain_comparison`; null where it ran in one)."""
    method = primary_method(domain)
    methods = [method] + (["dirlik"] if domain == "time" else [])
    seeds = [c.seed if domain == "time" else None for c in next(iter(by_condition.values()))]
    template = rows[next(iter(by_condition.values()))[0].case_id]["positions"]
    n_pos = len(template)
    exposures = duty.exposures()
    # damage a year per exposure, seed and position: [n_exp, n_seed, n_pos]
    per = {m: np.zeros((len(exposures), len(seeds), n_pos)) for m in methods}
    for i, e in enumerate(exposures):
        cases = by_condition[condition_key(e.track, e.speed_m_s, e.roughness, e.load_case)]
        for j, c in enumerate(cases):
            for m in methods:
                per[m][i, j] = e.distance_per_year_m / 1000.0 * _damage_per_km(rows[c.case_id], m)
    total = per[method].sum(axis=0)                 # [n_seed, n_pos]
    mean = total.mean(axis=0)
    positions = []
    for k, p in enumerate(template):
        positions.append({"axle_box": p["axle_box"], "spring": p["spring"], "end": p["end"],
                          "coils_from_end": 1.2, "damage_per_year": float(mean[k]),
                          "damage_per_year_per_seed": [float(x) for x in total[:, k]],
                          **({"damage_per_year_dirlik": float(per["dirlik"].sum(axis=0).mean(axis=0)[k])}
                             if domain == "time" else {})})
    crit_idx = {}
    for spring in SPRING_NAMES:
        ks = [k for k, p in enumerate(template) if p["spring"] == spring]
        crit_idx[spring] = max(ks, key=lambda k: mean[k])
    critical = {sp: {**positions[k], "index": k} for sp, k in crit_idx.items()}
    wires = base_vehicle(duty.vehicle, next(iter(by_condition.values()))[0].settings.spring_set).spring_set
    curves = {sp: sn.for_wire(wires.spring(sp).wire_diameter) for sp in SPRING_NAMES}   # diagrams: per wire
    life = {sp: life_bounds(total[:, k], curves[sp], ps, where=f"{sp} spring, critical position")
            for sp, k in crit_idx.items()}
    conditions, validity = [], {}
    tot_crit = {sp: mean[k] for sp, k in crit_idx.items()}
    for i, e in enumerate(exposures):
        cases = by_condition[condition_key(e.track, e.speed_m_s, e.roughness, e.load_case)]
        r0 = rows[cases[0].case_id]
        d = {sp: float(per[method][i, :, k].mean()) for sp, k in crit_idx.items()}
        row = {"section": e.section, "stretch": e.stretch, "load_case": e.load_case, "track": e.track,
               "roughness": e.roughness, "speed_km_per_h": e.speed_m_s * 3.6,
               "distance_per_year_km": e.distance_per_year_m / 1000.0,
               "spring_set_load_kN": r0["spring_set_load_N"] / 1e3,
               "static_stress_inner_MPa": r0["positions"][crit_idx["inner"]]["static_MPa"],
               "static_stress_outer_MPa": r0["positions"][crit_idx["outer"]]["static_MPa"],
               "contact_loss_fraction": float(np.mean([rows[c.case_id]["contact_loss_fraction"] for c in cases])),
               "damage_per_year_inner": d["inner"], "damage_per_year_outer": d["outer"],
               "share_inner": damage_share(d["inner"], tot_crit["inner"]),
               "share_outer": damage_share(d["outer"], tot_crit["outer"])}
        if domain == "time":
            for sp, k in crit_idx.items():
                row[f"damage_per_year_{sp}_dirlik"] = float(per["dirlik"][i, :, k].mean())
        key = condition_key(e.track, e.speed_m_s, e.roughness, e.load_case)
        if key not in validity:
            validity[key] = condition_validity([rows[c.case_id] for c in cases], wires, sn, domain, twins)
        row["validity"] = validity[key]
        for sp in SPRING_NAMES:
            row[f"failed_guards_{sp}"] = failed_guards(validity[key], sp)
            row[f"valid_{sp}"] = not row[f"failed_guards_{sp}"]
        here = [rows[c.case_id] for c in cases]
        there = (other or {}).get(_twin_key(r0))
        row["domains"] = None if not there else domain_comparison(
            *((here, there) if domain == "time" else (there, here)), wires, sn, e.distance_per_year_m / 1000.0, curves)
        conditions.append(row)
    runs = [rows[c.case_id] for cs in by_condition.values() for c in cs]
    shortest = min(life, key=lambda sp: life[sp]["lower"])      # the curve reported: the shorter-lived spring's
    status = {sp: validity_status(per[method], np.array([c[f"valid_{sp}"] for c in conditions]), positions, sp,
                                  conditions, curves[sp], ps) for sp in SPRING_NAMES}
    from metro_exudyn.analysis.critical_position import DAMAGE_DIRLIK, DAMAGE_RAINFLOW, line_critical
    wire = line_critical(((e.distance_per_year_m / 1000.0,
                           [rows[c.case_id].get("wire_damage") for c in
                            by_condition[condition_key(e.track, e.speed_m_s, e.roughness, e.load_case)]])
                          for e in exposures), DAMAGE_RAINFLOW if method == "rainflow" else DAMAGE_DIRLIK)
    first = rows[next(iter(by_condition.values()))[0].case_id]
    if wire is not None and first.get("spring_model") == "helix":    # element mid-points of the helices
        from metro_exudyn.analysis.critical_position import MEASURE_HELIX
        for rec in wire.values():
            rec["measure"] = MEASURE_HELIX + " (inner fibre)"
            rec["search"]["positions"] = ("every element mid-point of every axle box's helix (inner fibre), Miner "
                                          "over the line's exposures")
    return Assessment(duty, domain, seeds, ps, curves[shortest].summary(), conditions, positions, critical, life,
                      runs, 0.0, status=status, fleet=fleet_numbers(duty.fleet, life, status), wire_critical=wire,
                      sn_curves={sp: c.summary() for sp, c in curves.items()})


def spring_lives(summary: dict) -> dict:
    """Per spring of an assessment's summary: the median and design-P_s life over every condition
    [years] (``life_detail``; those outside the model's validity included), its validity status and
    the share and names of the conditions outside (``life_years``)."""
    out = {}
    for n in SPRING_NAMES:
        detail, ly = summary["life_detail"][n], summary["life_years"][n]
        out[n] = {"median": detail["median"], "design_ps": detail["lower"], "status": ly["status"],
                  "invalid_share": ly.get("invalid_share"), "invalid_conditions": ly.get("invalid_conditions", [])}
    return out


def smaller_design_life(lives: dict) -> float | None:
    """The smaller of the springs' design-P_s lives of :func:`spring_lives` [years] (None when one is missing)."""
    vals = [lives[n]["design_ps"] for n in SPRING_NAMES]
    return None if any(v is None for v in vals) else min(vals)


def life_bounds(damage_per_year_per_seed, sn, ps: float, where: str = "") -> dict:
    """Median and lower-bound life from the per-seed annual damages (see the module docstring).

    Parameters
    ----------
    damage_per_year_per_seed : array_like
        Miner damage a year at one position, one value per seed [1/year].
    sn : SNCurve
        Gives the P_s the damages stand for (``survival_probability``, the curve's) and the S-N
        life scatter ``log10_life_std``.
    ps : float
        Survival probability of the lower bound.
    where : str
        The position, for the warning when the seed scatter cannot be computed.

    Returns
    -------
    dict
        ``median`` and ``lower`` [years], the log10 margin between them and its parts
        (``sn_only_lower``: the life at P_s without the seed scatter; ``life_per_seed``: medians).
    """
    from metro_exudyn.parts.materials import survival_life_factor
    d = np.asarray(damage_per_year_per_seed, dtype=float)
    n = d.size
    mean = float(d.mean())
    on_curve = math.inf if mean == 0 else 1.0 / mean      # the life at the curve's own P_s
    to_median, to_ps = (survival_life_factor(p, sn.survival_probability, sn.log10_life_std) for p in (0.5, ps))
    median, sn_only_lower = on_curve * to_median, on_curve * to_ps
    u = NormalDist().inv_cdf(ps)
    s_n = sn.log10_life_std
    usable = np.isfinite(d) & (d > 0)          # log10 needs a positive, finite damage per seed
    s_seed = float(np.std(np.log10(d), ddof=1)) if n >= 2 and np.all(usable) else None
    if n >= 2 and s_seed is None:
        warn(f"{where or 'life'}: the seed scatter of the life is not computed ({int(np.sum(~usable))} of {n} "
             f"seeds give a damage a year that is zero or not finite: {', '.join(f'{x:.3g}' for x in d[~usable])}); "
             "the lower bound carries the S-N scatter only, not the seed scatter")
    t_q = None
    if s_seed is not None:
        from scipy.stats import t as student_t
        t_q = float(student_t.ppf(ps, n - 1))
    seed_term = 0.0 if s_seed is None else t_q * s_seed / math.sqrt(n)
    sn_margin = math.log10(to_median / to_ps)             # u_Ps s_N
    if seed_term == 0.0:                                  # the S-N scatter alone: the conversion's life itself
        margin, lower = sn_margin, sn_only_lower
    else:
        margin = math.sqrt(sn_margin ** 2 + seed_term ** 2)
        lower = median * 10.0 ** (-margin)
    per_seed = [math.inf if x == 0 else to_median / x for x in d]
    return {"median": median, "lower": lower, "log10_margin": margin,
            "sn_log10_life_std": s_n, "sn_quantile": u, "seed_log10_std": s_seed, "seed_t_quantile": t_q,
            "n_seeds": n, "life_per_seed": per_seed, "sn_only_lower": sn_only_lower}


def dominant(assessment: Assessment, spring: str = "inner") -> dict:
    """The exposure of largest share at the spring's critical position."""
    return max(assessment.conditions, key=lambda r: r[f"share_{spring}"])
