"""Service-life figures: the share of each condition in the damage a year, and the life distribution.

Inputs are the assessment's computed numbers (:mod:`metro_exudyn.studies.service_life`); nothing
here computes damage.
"""
from __future__ import annotations

from pathlib import Path
from statistics import NormalDist

import numpy as np

from metro_exudyn.output.figures import plt, save


def condition_label(r: dict) -> str:
    stretch = "" if r["stretch"] == "whole" else f" ({r['stretch']})"
    return f"{r['section']}{stretch}, {r['load_case']}, {r['speed_km_per_h']:.0f} km/h"


def plot_damage_shares(path: str | Path, conditions: list[dict], title: str) -> None:
    """Horizontal bars: share of each condition in the annual damage at each spring's critical position."""
    labels = [condition_label(r) for r in conditions]
    y = np.arange(len(conditions))
    fig, ax = plt.subplots(figsize=(8.5, 0.42 * len(conditions) + 1.6))
    h = 0.38
    ax.barh(y - h / 2, [100 * r["share_inner"] for r in conditions], h, label="inner spring")
    ax.barh(y + h / 2, [100 * r["share_outer"] for r in conditions], h, label="outer spring")
    ax.set_yticks(y, labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("share of the damage per year at the critical position [%]")
    ax.set_xlim(0, 100)
    ax.grid(axis="x", alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(title, fontsize=9)
    save(fig, path)


def plot_life_distribution(path: str | Path, life: dict, survival_probability: float, title: str) -> None:
    """Probability of failure over service years per spring: log-normal with the combined scatter
    (S-N and seed), the median and the lower bound at the stated survival probability marked."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    nd = NormalDist()
    for (spring, lf), color in zip(life.items(), ("C0", "C1")):
        med, margin = lf["median"], lf["log10_margin"]
        if not np.isfinite(med) or med <= 0:
            continue
        u = nd.inv_cdf(survival_probability)
        s_total = margin / u if u > 0 and margin > 0 else lf["sn_log10_life_std"]
        if not s_total > 0:
            continue
        x = np.logspace(np.log10(med) - 4 * s_total, np.log10(med) + 4 * s_total, 300)
        p = [nd.cdf((np.log10(v) - np.log10(med)) / s_total) for v in x]
        ax.semilogx(x, 100 * np.array(p), color=color, label=f"{spring} spring")
        ax.axvline(med, color=color, ls="--", lw=0.8)
        ax.axvline(lf["lower"], color=color, ls=":", lw=1.2)
        for v in lf.get("life_per_seed", []):
            if np.isfinite(v) and v > 0:
                ax.plot([v], [50], marker="|", ms=12, color=color)
    ax.axhline(100 * (1 - survival_probability), color="0.4", lw=0.8)
    ax.text(ax.get_xlim()[0], 100 * (1 - survival_probability) + 1.5,
            f" P_f = {100 * (1 - survival_probability):.1f} % (lower bound)", fontsize=7, color="0.3")
    ax.set_xlabel("service life [years]")
    ax.set_ylabel("probability of failure [%]")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, title="dashed: median, dotted: lower bound, |: per seed", title_fontsize=7)
    ax.set_title(title, fontsize=9)
    save(fig, path)
