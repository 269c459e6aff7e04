"""Dynamic stiffness of each spring: helical-wire model against the chain (paper Fig. 3 (a), (b))."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from metro_exudyn.output.figures import save


def helix_dynamic_stiffness_figure(path, block: dict, spring_set) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(13, 5), sharey=True)
    f = np.asarray(block["frequency_Hz"])
    for ax, name in zip(axes, ("inner", "outer")):
        for model, ls in (("helix", "-"), ("chain", "--")):
            d = block[name][model]
            ax.semilogy(f, d["k11_abs_N_per_m"], ls=ls, color="tab:red", lw=1.0, label=f"|k11| {model}")
            ax.semilogy(f, d["k12_abs_N_per_m"], ls=ls, color="tab:blue", lw=1.0, label=f"|k12| {model}")
        s = spring_set.spring(name)
        for j, fm in enumerate(s.paper.modes_fixed_fixed):
            ax.axvline(fm, color="k", ls="--", lw=0.6, alpha=0.6, label="paper fixed-fixed" if j == 0 else None)
        for j, fm in enumerate(s.paper.modes_fixed_free):
            ax.axvline(fm, color="k", ls=":", lw=0.8, alpha=0.6, label="paper fixed-free" if j == 0 else None)
        ax.set_xlim(0, f[-1])
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"{name} spring, steel loss factor {s.loss_factor:g}")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("dynamic stiffness magnitude [N/m]")
    fig.suptitle("Dynamic stiffness: helical-wire model (solid) against the chain (dashed)")
    save(fig, path)
