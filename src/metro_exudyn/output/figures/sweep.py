"""Coincidence (Campbell) diagram of a sweep (paper §4.2 / §5: excitation meeting the P2 resonance
and the spring's first surge mode).

Right panel, the Campbell diagram: frequency over the swept variable.  Over speed, the excitation
lines f = v / lambda of sleeper passing (the track's sleeper spacing) and of corrugation
wavelengths fan out from the origin, while the system frequencies (P2 of each track, the inner and
outer first surge modes) stay horizontal: where a line crosses a system frequency the excitation
drives the resonance (marked, with its speed).  Over a model parameter at one speed the excitation
lines are horizontal and the system frequencies move with the parameter.  The frequency of the
inner-stress peak of every case is drawn as a point sized by the case's metric.
Left panel: the metric (inner-spring rms dynamic stress, or damage per km in log colour) over the
swept variable x category (track, spring variant, ...).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from metro_exudyn.model.units import KMH
from metro_exudyn.output.figures import plt, save


@dataclass(frozen=True)
class Excitation:
    """A wavelength that excites f = v / wavelength (sleeper passing, corrugation)."""

    label: str
    wavelength_m: float
    style: str = "--"


@dataclass(frozen=True)
class Axis:
    """The swept variable on the x axis: its results-table column, label with unit, log scale."""

    column: str
    label: str
    is_speed: bool
    log: bool = False


def _mean(rows, key):
    vals = [r[key] for r in rows if isinstance(r.get(key), (int, float)) and np.isfinite(r[key])]
    return float(np.mean(vals)) if vals else float("nan")


def _edges(x: list[float], log: bool) -> np.ndarray:
    v = np.log10(x) if log else np.asarray(x, dtype=float)
    d = np.diff(v).min() if len(v) > 1 else (0.5 if log else 10.0)
    e = np.concatenate([[v[0] - d / 2], (v[1:] + v[:-1]) / 2, [v[-1] + d / 2]]) if len(v) > 1 \
        else np.array([v[0] - d / 2, v[0] + d / 2])
    return 10.0 ** e if log else e


def _label_lines(ax, items, x_text, colour_of):
    """Right-edge labels of horizontal lines, spread apart so that close lines (slab20's and
    booted's P2) stay readable."""
    lo, hi = ax.get_ylim()
    gap = 0.04 * (hi - lo)
    last = -np.inf
    for label, y, key in sorted(items, key=lambda it: it[1]):
        yt = max(y, last + gap)
        last = yt
        ax.text(x_text, yt, " " + label, va="center", fontsize=6.5, color=colour_of(key), clip_on=False)


def coincidence_map(path, rows: list[dict], title: str, x: Axis, category: str | None,
                    excitations: list[Excitation], metric: str = "inner_rms_dynamic_MPa",
                    metric_label: str = "inner-spring dynamic stress, rms 2-200 Hz [MPa]", log_metric: bool = False,
                    f_max: float = 200.0, note: str | None = None) -> None:
    """Campbell diagram and metric map of one group of sweep rows (seeds averaged).

    Parameters
    ----------
    path : path-like
        PNG file.
    rows : list of dict
        Results-table rows (columns as :func:`metro_exudyn.studies.sweep.column_name`).
    title : str
        What the figure shows (domain, roughness, fixed values).
    x : Axis
        The swept variable on the x axis.
    category : str or None
        Column whose values are the map's rows and the diagram's colours (e.g. ``track``).
    excitations : list of Excitation
        Wavelengths whose f = v / lambda lines are drawn.
    note : str, optional
        A line under the panels (e.g. why the stress is not monotonic in speed).
    """
    xs = sorted({float(r[x.column]) for r in rows})
    cats = list(dict.fromkeys(r[category] for r in rows)) if category else ["all cases"]

    def rows_of(c):
        return [r for r in rows if category is None or r[category] == c]

    Z = np.full((len(cats), len(xs)), np.nan)
    peak = np.full_like(Z, np.nan)
    p2 = np.full_like(Z, np.nan)
    surge = {s: np.full(len(xs), np.nan) for s in ("inner", "outer")}
    for i, c in enumerate(cats):
        for j, xv in enumerate(xs):
            rc = [r for r in rows_of(c) if float(r[x.column]) == xv]
            Z[i, j], peak[i, j] = _mean(rc, metric), _mean(rc, "inner_peak_frequency_Hz")
            p2[i, j] = _mean(rc, "p2_frequency_Hz")
    for s in surge:
        surge[s] = np.array([_mean([r for r in rows if float(r[x.column]) == xv], f"{s}_surge_chain_Hz") for xv in xs])
    speeds = np.array([_mean([r for r in rows if float(r[x.column]) == xv], "speed_km_per_h") for xv in xs])

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(15, 5.6), gridspec_kw={"width_ratios": [1, 1.35]})
    fig.subplots_adjust(wspace=0.42, right=0.72)
    # --- left: the metric over x and category
    data = np.log10(np.where(Z > 0, Z, np.nan)) if log_metric else Z
    m = ax0.pcolormesh(_edges(xs, x.log), np.arange(len(cats) + 1) - 0.5, data, shading="flat", cmap="viridis")
    for i in range(len(cats)):
        for j, xv in enumerate(xs):
            if np.isfinite(Z[i, j]):
                ax0.text(xv, i, f"{Z[i, j]:.3g}", ha="center", va="center", fontsize=7, color="w")
    def p2_text(i):
        lo, hi = np.nanmin(p2[i]), np.nanmax(p2[i])
        return f"P2 {lo:.1f} Hz" if hi - lo < 0.05 else f"P2 {lo:.1f}-{hi:.1f} Hz"
    ax0.set_yticks(range(len(cats)), [f"{c}\n{p2_text(i)}" for i, c in enumerate(cats)])
    ax0.set_ylabel(category or "")
    ax0.set_xlabel(x.label)
    if x.log:
        ax0.set_xscale("log")
    fig.colorbar(m, ax=ax0, label=("log10 " if log_metric else "") + metric_label)
    ax0.set_title("inner spring, 1.2 coils from the bottom, axle box 1", fontsize=9)

    # --- right: the Campbell diagram
    lo_x, hi_x = (min(xs), max(xs)) if len(xs) > 1 else (0.8 * xs[0], 1.2 * xs[0])
    if x.is_speed:
        lo_x = 0.0
    xx = np.linspace(lo_x, hi_x, 200)
    ax1.set_xlim(lo_x, hi_x)
    system = [np.nanmax(a) for a in (p2, peak, surge["inner"], surge["outer"]) if np.isfinite(a).any()]
    ax1.set_ylim(0, min(f_max, 1.6 * max(system)) if system else f_max)
    for k, e in enumerate(excitations):
        if x.is_speed:
            ax1.plot(xx, xx * KMH / e.wavelength_m, color="0.35", ls=e.style, lw=1.0,
                     label=f"{e.label}: f = v / {e.wavelength_m:.3g} m")
        else:
            f_e = float(np.nanmean(speeds)) * KMH / e.wavelength_m
            ax1.axhline(f_e, color="0.35", ls=e.style, lw=1.0,
                        label=f"{e.label}: v / {e.wavelength_m:.3g} m = {f_e:.1f} Hz")
    labels = []
    for i, c in enumerate(cats):
        col = f"C{i}"
        style = ("--", "-.", (0, (5, 1.5, 1, 1.5)), ":")[i % 4]
        if x.is_speed:
            y = float(np.nanmean(p2[i]))
            ax1.axhline(y, color=col, ls=style, lw=1.4, label=f"P2, {c}: {y:.1f} Hz")
            labels.append((f"P2 {c} {y:.1f}", y, i))
        else:
            ax1.plot(xs, p2[i], color=col, ls=style, lw=1.4, marker="s", ms=3, label=f"P2, {c}")
        dodge = (i - (len(cats) - 1) / 2) * 0.012 * (hi_x - lo_x) if x.is_speed and not x.log else 0.0
        size = 15 + 120 * np.nan_to_num(Z[i] / np.nanmax(Z)) if np.nanmax(Z) > 0 else 20
        ax1.scatter(np.array(xs) + dodge, peak[i], s=size, color=col, edgecolor="k", lw=0.5, zorder=4,
                    label=f"inner-stress peak, {c}" + (" (size: the left panel's value)" if i == 0 else ""))
    for s, col, ls in (("inner", "k", "-"), ("outer", "0.5", "-")):
        if np.ptp(surge[s][np.isfinite(surge[s])]) < 0.05 if np.isfinite(surge[s]).any() else True:
            y = float(np.nanmean(surge[s]))
            ax1.axhline(y, color=col, ls=ls, lw=1.8, label=f"{s} spring, first surge mode: {y:.1f} Hz")
            labels.append((f"{s} surge {y:.1f}", y, s))
            if s == "outer":
                labels[-1] = (*labels[-1][:2], "outer-no-mark")
        else:
            ax1.plot(xs, surge[s], color=col, ls=ls, lw=1.8, marker="o", ms=3, label=f"{s} spring, first surge mode")
    if x.is_speed:   # coincidences: v = f lambda
        for e in excitations:
            for label, y, key in labels:
                v = y * e.wavelength_m / KMH
                if lo_x < v <= hi_x and key != "outer-no-mark":
                    ax1.plot(v, y, "x", color="r", ms=7, mew=1.8, zorder=5)
                    ax1.annotate(f"{v:.0f} km/h", (v, y), xytext=(3, 4), textcoords="offset points",
                                 fontsize=6.5, color="r")
        _label_lines(ax1, labels, hi_x, lambda key: f"C{key}" if isinstance(key, int) else
                     ("k" if key == "inner" else "0.45"))
    ax1.set_xlabel(x.label)
    if x.log:
        ax1.set_xscale("log")
    ax1.set_ylabel("frequency [Hz]")
    ax1.set_title("Campbell diagram: excitation f = v / λ against P2 and the surge modes "
                  "(x: coincidence)" if x.is_speed else
                  f"system frequencies over {x.label} at {np.nanmean(speeds):.0f} km/h against the excitation",
                  fontsize=9)
    ax1.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.13, 1.0), borderaxespad=0)
    ax1.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    if note:
        fig.text(0.01, 0.005, note, fontsize=7, va="bottom")
    save(fig, path)
