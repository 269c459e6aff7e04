"""Ride figures: analogues of the paper's Figs. 7 (stress PSD at 1.2 coils), 8 (stress along the
inner spring) and 9 (contact-force PSD)."""
from __future__ import annotations

import numpy as np

from metro_exudyn.model.bands import rms_label
from metro_exudyn.output.figures import plt, save

PAPER_INNER_PEAK_HZ = 58.0   # paper §4.1
PAPER_OUTER_PEAK_HZ = 51.0
FIELD_FRACTURE_COILS = (1.0, 1.6)   # paper §2.1: > 90 % of fractures


def stress_psd_figure(path, f, curves: dict, title: str, f_max: float = 200.0, paper_marks=True) -> None:
    """curves: label -> (PSD [Pa^2/Hz], style). Two panels: lower and upper 1.2-coil positions."""
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    for ax, end in zip(axes, ("bottom", "top")):
        top = 0.0
        for label, (S, kw) in curves.items():
            if end in label:
                y = np.asarray(S) * 1e-12
                ax.semilogy(f, y, label=label.replace(f" {end}", ""), **kw)
                top = max(top, float(np.max(y[(f > 1) & (f <= f_max)])))
        if top > 0:
            ax.set_ylim(top * 1e-9, top * 3)     # nine decades below the largest peak
        if paper_marks:
            ax.axvline(PAPER_INNER_PEAK_HZ, color="C0", ls=":", lw=1, label="paper: inner peak 58 Hz")
            ax.axvline(PAPER_OUTER_PEAK_HZ, color="C1", ls=":", lw=1, label="paper: outer peak 51 Hz")
        ax.set_ylabel("stress PSD [MPa²/Hz]")
        ax.set_title(f"{'lower' if end == 'bottom' else 'upper'} position, 1.2 coils from the {end}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].set_xlim(0, f_max)
    axes[-1].set_xlabel("frequency [Hz]")
    fig.suptitle(title, fontsize=10)
    save(fig, path)


def stress_along_figure(path, along: dict, title: str, inner_total_coils: float) -> None:
    """along: label -> (coils_from_bottom, rms_MPa); the field-fracture band is drawn at both ends
    of the inner spring (95 % of the field fractures, paper §2.1)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for label, (x, y) in along.items():
        ax.plot(x, y, "o-", label=label)
    lo, hi = FIELD_FRACTURE_COILS
    ax.axvspan(lo, hi, color="0.88", zorder=0, label="field fractures (inner): 1.0-1.6 coils from an end")
    ax.axvspan(inner_total_coils - hi, inner_total_coils - lo, color="0.88", zorder=0)
    ax.set_xlabel("position along the wire [coils from the bottom end]")
    ax.set_ylabel(f"dynamic stress, {rms_label()} [MPa]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, path)


def contact_psd_figure(path, f, curves: dict, title: str, p2_Hz: dict | None = None, f_max: float = 200.0) -> None:
    """curves: label -> (PSD [N^2/Hz], style); p2_Hz: label -> frequency marked as a line."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    top = 0.0
    for label, (S, kw) in curves.items():
        ax.semilogy(f, S, label=label, **kw)
        top = max(top, float(np.max(np.asarray(S)[(f > 1) & (f <= f_max)])))
    if top > 0:
        ax.set_ylim(top * 1e-6, top * 3)
    for i, (label, fp) in enumerate((p2_Hz or {}).items()):
        ax.axvline(fp, color=f"C{i}", ls=":", lw=1, label=f"paper P2, {label}: {fp:.0f} Hz")
    ax.set_xlim(0, f_max)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("contact-force PSD [N²/Hz]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, path)


def stress_history_figure(path, t, curves: dict, title: str, zoom_s: float = 0.5) -> None:
    """curves: label -> (total stress history [Pa], static stress [Pa], style).  Top: the whole
    analysed record with the static (preload) stress dashed; bottom: ``zoom_s`` around the largest
    dynamic excursion of the first curve, where the surge oscillation can be seen."""
    t = np.asarray(t, dtype=float)
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(7.5, 6.0))
    first = next(iter(curves.values()))
    k = int(np.argmax(np.abs(np.asarray(first[0]) - first[1])))
    sel = np.abs(t - t[k]) <= zoom_s / 2
    for label, (x, static, kw) in curves.items():
        y = np.asarray(x) * 1e-6
        ax0.plot(t, y, lw=0.4, label=label, **kw)
        ax0.axhline(static * 1e-6, ls="--", lw=0.8, color=kw.get("color", "k"),
                    label=f"{label}: static {static * 1e-6:.1f} MPa")
        ax1.plot(t[sel], y[sel], lw=0.9, label=label, **kw)
        ax1.axhline(static * 1e-6, ls="--", lw=0.8, color=kw.get("color", "k"))
    ax0.set_xlabel("simulated time [s] (the run-in before the record is discarded)")
    ax1.set_xlabel("simulated time [s]")
    for ax in (ax0, ax1):
        ax.set_ylabel("shear stress [MPa]")
        ax.grid(True, alpha=0.3)
    ax0.legend(fontsize=7, ncol=2)
    ax1.set_title(f"{zoom_s:g} s around the largest dynamic excursion ({t[k]:.2f} s)", fontsize=9)
    fig.suptitle(title, fontsize=10)
    save(fig, path)
