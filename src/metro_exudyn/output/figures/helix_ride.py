"""Chain against helix in the same ride: stress PSDs at 1.2 coils, rms along the wire."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from metro_exudyn.output.figures import save


def helix_vs_chain_figure(path, helix: dict, helix_psd: dict, chain: dict, chain_psd: dict, title: str,
                          field_band=(1.0, 1.6), f_max: float = 200.0) -> None:
    """Left: inner-fibre shear PSD at 1.2 coils from the bottom, both springs, both models.
    Right: rms dynamic stress along the wire (chain: per element; helix: inner fibre, every element)."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 5))
    colors = {"inner": "tab:red", "outer": "tab:blue"}
    f = np.asarray(helix_psd["frequency_Hz"])
    band = (f >= 1.0) & (f <= f_max)
    top = max(float(np.max(np.asarray(helix_psd[f"stress_axle1_{n}_bottom_Pa2_per_Hz"])[band])) for n in colors) / 1e12
    for n, c in colors.items():
        key = f"stress_axle1_{n}_bottom_Pa2_per_Hz"
        a.semilogy(helix_psd["frequency_Hz"], np.asarray(helix_psd[key]) / 1e12, color=c, lw=1.0, label=f"{n}, helix")
        a.semilogy(chain_psd["frequency_Hz"], np.asarray(chain_psd[key]) / 1e12, color=c, lw=1.0, ls="--",
                   label=f"{n}, chain")
        h = helix["stress_along_spring"][n]
        b.plot(h["coils_from_bottom"], h["rms_dynamic_inner_fibre_shear_MPa"], color=c, lw=1.2, label=f"{n}, helix (inner fibre)")
        ch = chain["stress_along_spring"][n]
        b.plot(ch["coils_from_bottom"], ch["rms_dynamic_MPa"], color=c, ls="--", marker="o", ms=3, label=f"{n}, chain")
    a.set_xlim(0, f_max)
    a.set_ylim(top * 1e-7, top * 3)
    a.set_xlabel("frequency [Hz]")
    a.set_ylabel("dynamic shear stress PSD [MPa²/Hz]")
    a.set_title("1.2 coils from the bottom end, axle box 1")
    a.legend(fontsize=8)
    total = helix["stress_along_spring"]["inner"]["coils_from_bottom"][-1]
    for lo, hi in (field_band, (total - field_band[1], total - field_band[0])):
        b.axvspan(lo, hi, color="grey", alpha=0.2, label="inner: field fractures 1.0-1.6 coils (paper §2.1)" if lo == field_band[0] else None)
    b.set_xlabel("position along the wire [coils from the bottom end]")
    b.set_ylabel("rms dynamic stress [MPa]")
    b.set_title("rms dynamic stress along the wire")
    b.legend(fontsize=8)
    fig.suptitle(title)
    save(fig, path)
