"""Comparison figures: time-domain Welch PSD over the frequency model's PSD, and 1/3-octave band
levels of both domains with the time-domain confidence interval and the band differences."""
from __future__ import annotations

import numpy as np

from metro_exudyn.output.figures import plt, save


def psd_overlay_figure(path, panels: list[dict], title: str, f_max: float = 200.0) -> None:
    """panels: dicts with label, unit ("MPa" or "N"), scale (SI -> unit), f_time, S_time, f_freq,
    S_freq, time_label, freq_label."""
    n = len(panels)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 2.6 * n), sharex=True, squeeze=False)
    for ax, p in zip(axes[:, 0], panels):
        s2 = p["scale"] ** 2
        ax.semilogy(p["f_freq"], np.asarray(p["S_freq"]) * s2, color="C1", lw=1.2, label=p["freq_label"])
        ax.semilogy(p["f_time"], np.asarray(p["S_time"]) * s2, color="C0", lw=0.8, alpha=0.85, label=p["time_label"])
        y = np.asarray(p["S_freq"]) * s2
        sel = (np.asarray(p["f_freq"]) > 2) & (np.asarray(p["f_freq"]) <= f_max)
        top = float(np.max(y[sel])) if sel.any() else 1.0
        ax.set_ylim(top * 1e-7, top * 3)
        ax.set_ylabel(f"PSD [{p['unit']}²/Hz]")
        ax.set_title(p["label"], fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    axes[-1, 0].set_xlim(0, f_max)
    axes[-1, 0].set_xlabel("frequency [Hz]")
    fig.suptitle(title, fontsize=10)
    save(fig, path)


def band_overlay_figure(path, panels: list[dict], title: str, check_band_Hz=(16.0, 160.0),
                        tolerance_dB: float | None = 1.5) -> None:
    """panels: dicts with label, unit, bands (the JSON band rows); two rows per panel: levels with
    the time-domain CI as error bars, and the difference time - frequency."""
    n = len(panels)
    fig, axes = plt.subplots(2 * n, 1, figsize=(7.5, 3.3 * n), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": [2, 1] * n})
    for i, p in enumerate(panels):
        ax, axd = axes[2 * i, 0], axes[2 * i + 1, 0]
        b = p["bands"]
        c = np.array([r["center_Hz"] for r in b])
        lt = np.array([r["time_dB"] for r in b])
        lf = np.array([r["frequency_dB"] for r in b])
        ci = np.array([r["time_ci_dB"] for r in b])
        ax.errorbar(c, lt, yerr=[-ci[:, 0], ci[:, 1]], fmt="o", ms=3, color="C0", capsize=2,
                    label=f"{p.get('time_label', 'time domain')} (95 % CI)")
        ax.plot(c, lf, "s-", ms=3, color="C1", lw=1, label=p.get("freq_label", "frequency model"))
        exact = np.array([r.get("time_exact_period_dB", np.nan) for r in b])
        if np.isfinite(exact).any():
            ax.plot(c, exact, "x", ms=5, color="C0", label="time domain, exact line powers of one period")
        ax.set_xscale("log")
        ax.set_ylabel(f"level [dB re 1 {p['unit']}]")
        ax.set_title(p["label"], fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        d = lt - lf
        axd.bar(c, d, width=0.15 * c, color=np.where(np.abs(d) <= (tolerance_dB or np.inf), "C2", "C3"))
        axd.fill_between(c, ci[:, 0], ci[:, 1], color="C0", alpha=0.15, step="mid", label="time-domain 95 % CI")
        if tolerance_dB:
            axd.axhspan(-tolerance_dB, tolerance_dB, xmin=0, xmax=1, color="0.9", zorder=0,
                        label=f"±{tolerance_dB:g} dB (bars green inside, red outside)")
        axd.axvspan(check_band_Hz[0] / 10 ** 0.05, check_band_Hz[1] * 10 ** 0.05, color="0.95", zorder=-1,
                    label=f"checked bands {check_band_Hz[0]:g}-{check_band_Hz[1]:g} Hz")
        if np.isfinite(exact).any():
            axd.plot(c, exact - lf, "kx", ms=4, label="exact-period - freq")
        axd.axhline(0, color="k", lw=0.6)
        axd.set_ylabel("time - freq [dB]")
        axd.grid(True, which="both", alpha=0.3)
        axd.legend(fontsize=7, loc="lower left")
    axes[-1, 0].set_xlabel("1/3-octave band centre [Hz]")
    fig.suptitle(title, fontsize=10)
    save(fig, path)
