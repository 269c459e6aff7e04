"""Figures of the uncertainty study: Sobol indices as bars, Morris mu*, histograms with the paper's value."""
from __future__ import annotations

import math

import numpy as np

from metro_exudyn.output.figures import plt, save


def _short(path: str) -> str:
    return path.replace("vehicle.", "").replace("spring.", "").replace("track.", "")


def sobol_bars(path, sobol: list[dict], quantities: list[str], title: str) -> None:
    """One panel per quantity: S1 and ST per value with their bootstrap 95 % half-widths."""
    qs = [q for q in quantities if any(r["quantity"] == q for r in sobol)]
    n = max(len(qs), 1)
    cols = 3
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.6 * rows), squeeze=False)
    for ax, q in zip(axes.flat, qs):
        rs = [r for r in sobol if r["quantity"] == q]
        x = np.arange(len(rs))
        val = lambda k: np.array([np.nan if r[k] is None else r[k] for r in rs], dtype=float)
        ax.bar(x - 0.2, val("S1"), 0.4, yerr=val("S1_ci"), capsize=2, label="first order S1")
        ax.bar(x + 0.2, val("ST"), 0.4, yerr=val("ST_ci"), capsize=2, label="total order ST")
        ax.set_xticks(x, [_short(r["parameter"]) for r in rs], rotation=40, ha="right", fontsize=7)
        ax.set_ylabel("Sobol index [-]")
        ax.set_title(q, fontsize=8)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylim(-0.2, 1.2)
    for ax in list(axes.flat)[len(qs):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    save(fig, path)


def morris_bars(path, ranking: list[dict], title: str) -> None:
    """Ranking score (mu* over the largest mu*, maximum over the quantities) per ranged value."""
    fig, ax = plt.subplots(figsize=(9, 0.28 * len(ranking) + 1.5))
    y = np.arange(len(ranking))[::-1]
    ax.barh(y, [r["score"] for r in ranking])
    ax.set_yticks(y, [_short(r["parameter"]) for r in ranking], fontsize=7)
    ax.set_xlabel("Morris mu* / largest mu* (maximum over quantities) [-]")
    ax.set_title(title, fontsize=10)
    save(fig, path)


def histograms(path, rows: list[dict], quantities: list[dict], title: str) -> None:
    """One histogram per quantity over the accepted samples; the paper's value (red) and the
    model's 5 / 95 % values (dashed) marked."""
    n = len(quantities)
    cols = 4
    nrows = math.ceil(n / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.0 * nrows), squeeze=False)
    for ax, q in zip(axes.flat, quantities):
        y = np.array([r[q["key"]] for r in rows if r.get("accepted") and r.get(q["key"]) is not None], dtype=float)
        y = y[np.isfinite(y)]
        log = q["unit"] == "1/km"
        data = np.log10(y[y > 0]) if log else y
        if data.size:
            ax.hist(data, bins=25, color="0.6")
        for v in (q["p05"], q["p95"]):
            if v is not None:
                ax.axvline(math.log10(v) if log else v, color="k", ls="--", lw=0.8)
        if q["paper"] is not None:
            ax.axvline(q["paper"], color="r", lw=1.5, label=f"paper {q['paper']:g}")
            ax.legend(fontsize=7)
        unit = "log10(1/km)" if log else q["unit"]
        ax.set_xlabel(f"{q['name']} [{unit}]", fontsize=7)
        ax.set_ylabel("samples [-]")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(title, fontsize=10)
    save(fig, path)
