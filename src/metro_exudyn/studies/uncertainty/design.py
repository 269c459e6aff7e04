"""The sampling designs and their analyses, with SALib (Herman & Usher 2017, JOSS 2(9) 97).

- **Morris screening** (Morris 1991; Campolongo et al. 2007 mu*): r trajectories of D + 1 points
  over all D ranged values (``SALib.sample.morris``), elementary effects per output
  (SALib's mu* estimator, :func:`elementary_effects`), from every trajectory step whose two ends
  are accepted (``SALib.analyze.morris`` itself would drop a whole trajectory for one rejected point).
- **Sobol indices** (Saltelli et al. 2010; first order S1 and total order ST, bootstrap confidence
  intervals): ``SALib.sample.sobol`` / ``SALib.analyze.sobol`` without second-order indices on the
  top-ranked values each in its own group and all other ranged values together in one group
  ("the others"), so that every sample still varies every ranged value.  N base samples give
  N (G + 2) rows in blocks of G + 2 (A, the G mixed rows, B); a block with a rejected or
  non-finite row is dropped whole, so the indices are those of the accepted (plausible) region.
"""
from __future__ import annotations

import hashlib
import json
import math
import warnings

import numpy as np

from metro_exudyn.parts.ranges import RangeSet

MORRIS_LEVELS = 4
OTHERS = "the others"
CONFIDENCE = 0.95


class StoredDesign:
    """What a stage's resume store holds (``CaseStore`` compares it on resume): the stage, its
    size and seed, and a digest of everything else (ranges, groups, numerics)."""

    SHOWN = ("seed", "trajectories", "N", "step_Hz", "cases")

    def __init__(self, stage: str, spec: dict):
        full = json.dumps({"stage": stage, **spec}, sort_keys=True, default=str)
        shown = {k: spec[k] for k in self.SHOWN if k in spec and k != "cases"}
        self._spec = {"params": [], "settings": {"stage": stage, **shown,
                                                 "design_sha1": hashlib.sha1(full.encode()).hexdigest()[:16]}}

    def spec(self) -> dict:
        return self._spec


def problem(ranges: RangeSet, groups: list[str] | None = None) -> dict:
    """SALib problem over every ranged value (uniform on [low, high])."""
    p = {"num_vars": len(ranges.ranges), "names": ranges.paths,
         "bounds": [[r.low, r.high] for r in ranges.ranges]}
    if groups is not None:
        p["groups"] = list(groups)
    return p


def morris_design(ranges: RangeSet, trajectories: int, seed: int) -> np.ndarray:
    from SALib.sample import morris
    return morris.sample(problem(ranges), trajectories, num_levels=MORRIS_LEVELS, seed=seed)


def elementary_effects(ranges: RangeSet, X: np.ndarray, Y: np.ndarray) -> list[list[float]]:
    """Per ranged value, the elementary effects (y_j+1 - y_j) / delta of every trajectory step that
    moves it and whose both ends have a finite output; delta in units of the range (0..1).

    This is SALib.analyze.morris's estimator, step by step: SALib needs every point of a
    trajectory, and one rejected point would drop the whole trajectory (D + 1 points)."""
    D = len(ranges.ranges)
    lo = np.array([r.low for r in ranges.ranges])
    span = np.array([r.high - r.low for r in ranges.ranges])
    U = (np.asarray(X, dtype=float) - lo) / span
    effects: list[list[float]] = [[] for _ in range(D)]
    for t in range(len(U) // (D + 1)):
        rows = slice(t * (D + 1), (t + 1) * (D + 1))
        u, y = U[rows], np.asarray(Y, dtype=float)[rows]
        for j in range(D):
            step = u[j + 1] - u[j]
            i = int(np.argmax(np.abs(step)))
            if np.isfinite(y[j]) and np.isfinite(y[j + 1]) and step[i] != 0:
                effects[i].append(float((y[j + 1] - y[j]) / step[i]))
    return effects


def morris_analysis(ranges: RangeSet, X: np.ndarray, outputs: dict[str, np.ndarray], seed: int,
                    resamples: int = 1000) -> dict:
    """Per output: mu* (mean |elementary effect|, Campolongo et al. 2007), its bootstrap confidence
    half-width, sigma, and the number of effects per value (steps with a rejected end left out)."""
    rng = np.random.default_rng(seed)
    z = 1.959963984540054       # two-sided 95 %
    out = {}
    for name, Y in outputs.items():
        ee = elementary_effects(ranges, X, Y)
        mu_star, ci, sigma, n = [], [], [], []
        for e in ee:
            a = np.abs(np.asarray(e))
            n.append(len(e))
            if len(e) == 0:
                mu_star.append(np.nan), ci.append(np.nan), sigma.append(np.nan)
                continue
            mu_star.append(float(a.mean()))
            sigma.append(float(np.std(e, ddof=1)) if len(e) > 1 else np.nan)
            boot = a[rng.integers(0, len(a), (resamples, len(a)))].mean(axis=1)
            ci.append(float(z * boot.std(ddof=1)))
        out[name] = {"mu_star": np.array(mu_star), "mu_star_ci": np.array(ci), "sigma": np.array(sigma),
                     "n_effects": n}
    return out


def ranking(ranges: RangeSet, analysis: dict) -> list[dict]:
    """Ranged values by importance: mu* of each output over that output's largest mu* (so outputs
    in different units weigh alike), the maximum over outputs; largest first."""
    scores = np.zeros(len(ranges.ranges))
    lead = [""] * len(ranges.ranges)
    for name, a in analysis.items():
        mu = np.nan_to_num(a["mu_star"], nan=0.0)
        if not np.max(mu) > 0:
            continue
        rel = mu / np.max(mu)
        for i, x in enumerate(rel):
            if x > scores[i]:
                scores[i], lead[i] = float(x), name
    order = np.argsort(-scores, kind="stable")
    return [{"parameter": ranges.paths[i], "score": float(scores[i]), "most_on": lead[i]} for i in order]


def sobol_groups(ranges: RangeSet, top: list[str]) -> list[str]:
    """Group of every ranged value: its own path for the top ones, OTHERS for the rest."""
    return [p if p in top else OTHERS for p in ranges.paths]


def group_names(groups: list[str]) -> list[str]:
    return list(dict.fromkeys(groups))


def sobol_design(ranges: RangeSet, groups: list[str], n_base: int, seed: int) -> np.ndarray:
    from SALib.sample import sobol
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # SALib warns for N that is not a power of 2
        return sobol.sample(problem(ranges, groups), n_base, calc_second_order=False, scramble=True, seed=seed)


def block_size(groups: list[str]) -> int:
    return len(group_names(groups)) + 2


def base_rows(n_rows: int, groups: list[str]) -> np.ndarray:
    """Indices of the A and B rows of a Sobol design: independent draws over the whole space."""
    step = block_size(groups)
    starts = np.arange(0, n_rows, step)
    return np.sort(np.concatenate([starts, starts + step - 1]))


def sobol_analysis(ranges: RangeSet, groups: list[str], Y: np.ndarray, seed: int,
                   resamples: int = 1000) -> dict | None:
    """S1, ST and their bootstrap confidence half-widths per group, from the blocks whose every
    row is finite (rejected rows are NaN); None with fewer than 8 blocks."""
    from SALib.analyze import sobol
    step = block_size(groups)
    Y = np.asarray(Y, dtype=float)
    keep = np.all(np.isfinite(Y.reshape(-1, step)), axis=1)
    if keep.sum() < 8 or np.std(Y[np.repeat(keep, step)]) == 0:
        return None
    rows = np.repeat(keep, step)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = sobol.analyze(problem(ranges, groups), Y[rows], calc_second_order=False, num_resamples=resamples,
                          conf_level=CONFIDENCE, seed=seed)
    names = group_names(groups)
    clean = lambda a: [float(x) if math.isfinite(x) else None for x in np.asarray(a, dtype=float)]
    return {"groups": names, "S1": clean(r["S1"]), "S1_ci": clean(r["S1_conf"]), "ST": clean(r["ST"]),
            "ST_ci": clean(r["ST_conf"]), "n_blocks": int(keep.sum())}
