"""The fatigue study's files: damage tables (CSV, JSON) and figures."""
from __future__ import annotations

import csv

from metro_exudyn.analysis import fatigue as fa
from metro_exudyn.analysis import ride_fatigue as rfat
from metro_exudyn.output.files import write_json
from metro_exudyn.output.headers import stress_case_title


def write_outputs(d, a: dict, rs: rfat.RideStress, sn, full: dict) -> dict:
    """Damage tables (CSV), the rainflow matrix, the figures and ``full`` as fatigue_summary.json."""
    files = {}
    cols = {"axle_box": "axle_box", "spring": "spring", "end": "end", "coils_from_end": "coils_from_end",
            "mean_stress_MPa": "mean_stress_MPa", "rms_dynamic_MPa": "rms_dynamic_MPa",
            **{f"damage_{m}_per_km": f"damage_per_km_{m}" for m in ("rainflow",) + fa.SPECTRAL_METHODS},
            "life_km": "life_km", "life_years": "life_years"}
    with open(d / "fatigue_locations.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(cols))
        for r in a["records"]:
            w.writerow([r[k] for k in cols.values()])
    files["locations_csv"] = "fatigue_locations.csv"
    with open(d / "damage_along_spring.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["axle_box", "spring", "coils_from_bottom", "element_low_coils_from_bottom",
                    "element_high_coils_from_bottom", "damage_rainflow_per_km", "damage_dirlik_per_km"])
        for s in a["along"]:
            for i, c in enumerate(s.coils_from_bottom):
                w.writerow([s.axle_box, s.spring, f"{c:.6g}", f"{s.element_from_bottom[i, 0]:.6g}",
                            f"{s.element_from_bottom[i, 1]:.6g}", f"{s.damage_per_km_rainflow[i]:.9g}",
                            f"{s.damage_per_km_dirlik[i]:.9g}"])
    files["along_csv"] = "damage_along_spring.csv"
    m = rfat.rainflow_matrix(a["cycles"])
    with open(d / "rainflow_matrix.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(m))
        for row in zip(*m.values()):
            w.writerow([f"{v:.9g}" for v in row])
    files["matrix_csv"] = "rainflow_matrix.csv"
    files.update(write_figures(d, a, rs))
    full["files"] = files
    write_json(d / "fatigue_summary.json", full)
    files["summary"] = "fatigue_summary.json"
    return files


def write_figures(d, a: dict, rs: rfat.RideStress) -> dict:
    """Damage per km along the springs (critical axle box) and the rainflow matrix of the worst location."""
    from metro_exudyn.output.figures.fatigue import DamageCurve, plot_damage_along_spring, plot_rainflow_matrix
    files = {}
    c = a["critical"]
    curves = [DamageCurve(f"{s.spring}, {label}", s.coils_from_bottom, getattr(s, f"damage_per_km_{method}"),
                          s.total_coils)
              for s in a["along"] if s.axle_box == c.axle_box
              for method, label in (("rainflow", "rainflow"), ("dirlik", "Dirlik (Welch PSD)"))]
    plot_damage_along_spring(d / "damage_along_spring.png", curves,
                             f"Damage per km along the springs, axle box {c.axle_box}\n{stress_case_title(rs)}",
                             critical=(c.coils_from_bottom, c.damage_per_km))
    files["along_plot"] = "damage_along_spring.png"
    key = a["matrix_location"]
    cy = a["cycles"]
    plot_rainflow_matrix(d / "rainflow_matrix.png", cy.ranges_Pa, cy.means_Pa, cy.counts,
                         f"Rainflow cycles, axle box {key[0]}, {key[1]} spring, 1.2 coils from the {key[2]}\n"
                         f"{stress_case_title(rs)}", static_mean_Pa=rs.static_Pa[key])
    files["matrix_plot"] = "rainflow_matrix.png"
    return files
