"""The EN 13906-1 strength model (models/materials/spring_steel_en13906.toml).

Source of every expected value: EN 13906-1:2013, fatigue strength diagram of hot-coiled springs of
EN 10089 steel, ground and shot-peened (the standard's figure number was not verified: its text
was not at hand), upper-stress limit against lower stress in corrected shear stress, as digitised
in GitHub BrettMcS/SpringDesign helicoil.py; lines for N = 1e5 and N = 2e6 cycles.  The diagrams'
survival probability is assumed to be P_s = 90 % (the file's scatter.survival_probability).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from metro_exudyn.analysis import fatigue as fa
from metro_exudyn.analysis import ride_fatigue as rfat
from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.duty import load_duty, loaded_vehicle
from metro_exudyn.parts.materials import FatigueDiagram, SNCurve, load_sn_curve

INNER_WIRE_M = 21.4e-3            # models/springs/primary_set.toml, inner.wire_diameter
MPA = 1e6
# the digitisation's table, d = 10 / 15 / 25 / 35 / 50 mm (restated here, not read from the file)
D_MM = [10, 15, 25, 35, 50]
CAP = [890, 830, 780, 740, 690]
U0_2E6, KNEE_2E6 = [645, 555, 475, 405, 325], [390, 410, 440, 460, 490]
U0_1E5, KNEE_1E5 = [760, 670, 590, 515, 430], [225, 262, 305, 335, 393]


def _diagram_upper(lower_MPa, d_mm, u0, knee):
    """The diagram read by hand: linear in d, rising from U_0 to the cap, flat beyond [MPa]."""
    u, c, k = (np.interp(d_mm, D_MM, v) for v in (u0, CAP, knee))
    return np.where(lower_MPa < k, u + (c - u) * lower_MPa / k, c)


def _amplitude_on_diagram(mean_MPa, d_mm, u0, knee):
    """Solve mean = (upper + lower) / 2 on the hand-read line for the amplitude (upper - lower) / 2."""
    lo, hi = -1000.0, 1000.0
    for _ in range(200):          # bisection: upper + lower rises with lower
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if (_diagram_upper(mid, d_mm, u0, knee) + mid) / 2 < mean_MPa else (lo, mid)
    lower = 0.5 * (lo + hi)
    return float((_diagram_upper(lower, d_mm, u0, knee) - lower) / 2)


def _static_stress_Pa(load_case: str, spring: str = "inner") -> float:
    """Static (preload) stress at 1.2 coils, the larger over axle boxes and ends, of a duty load case."""
    from metro_exudyn.analysis.records import coils_from_bottom
    from metro_exudyn.parts.spring import chain_layout, stress_at
    from metro_exudyn.solvers.vehicle_response import static_loads
    from metro_exudyn.studies.sweep.case import base_vehicle
    duty = load_duty("example_line")
    v = loaded_vehicle(base_vehicle(duty.vehicle), duty.load_case(load_case))
    seg = static_loads(v).segment_forces
    s = v.spring_set.spring(spring)
    return max(float(stress_at(chain_layout(s), seg[(a, spring)], coils_from_bottom(s.total_coils, end, 1.2)))
               for a in range(4) for end in ("bottom", "top"))


@pytest.fixture(scope="module")
def diagram() -> FatigueDiagram:
    return load_sn_curve("spring_steel_en13906")


@pytest.fixture(scope="module")
def inner(diagram) -> SNCurve:
    return diagram.for_wire(INNER_WIRE_M)


def test_inner_wire_reproduces_the_digitised_diagram_at_zero_lower_stress_and_the_crush_mean(inner):
    """EN 13906-1:2013 hot-coiled, ground, shot-peened diagram, N = 2e6, assumed P_s = 90 %, d = 21.4 mm:
    upper limit 503.8 MPa at zero lower stress (555 - 0.64 (555 - 475)), and the issue's ~236 MPa
    amplitude at the tare mean 334 MPa and ~200 MPa at the crush mean 531 MPa, each within 2 %."""
    line = inner.mean_stress_line
    assert line.cycles == 2e6 and inner.survival_probability == 0.90
    assert float(line.upper_limit_Pa(0.0)) / MPA == pytest.approx(503.8, rel=0.02)
    # zero lower stress: amplitude = mean = upper / 2
    assert float(line.permissible_amplitude_Pa(503.8e6 / 2)) / MPA == pytest.approx(503.8 / 2, rel=0.02)
    crush, tare = _static_stress_Pa("crush"), _static_stress_Pa("tare")
    assert crush / MPA == pytest.approx(531, abs=5) and tare / MPA == pytest.approx(334, abs=5)
    assert float(line.permissible_amplitude_Pa(crush)) / MPA == pytest.approx(200, rel=0.02)
    assert float(line.permissible_amplitude_Pa(tare)) / MPA == pytest.approx(236, rel=0.02)
    # on that line the S-N curve gives its knee: 2e6 cycles at the diagram's own P_s
    for mean in (503.8e6 / 2, tare, crush):
        a = line.permissible_amplitude_Pa(mean)
        assert float(inner.cycles_to_failure(inner.equivalent_amplitude(a, mean))) == pytest.approx(2e6, rel=1e-9)


@pytest.mark.parametrize("load_case", ["tare", "seated", "crush"])
@pytest.mark.parametrize("wire_mm", [21.4, 30.7])
def test_mean_stress_line_is_the_diagrams_own_at_each_load_case(diagram, load_case, wire_mm):
    """The permissible amplitude at each load case's static stress (inner and outer wire) is the
    point of the hand-read diagram (N = 2e6 and 1e5) with that mean, within 0.1 %."""
    spring = "inner" if wire_mm == 21.4 else "outer"
    mean = _static_stress_Pa(load_case, spring)
    for which, u0, knee in (("high", U0_2E6, KNEE_2E6), ("low", U0_1E5, KNEE_1E5)):
        line = diagram.line(wire_mm * 1e-3, which)
        expected = _amplitude_on_diagram(mean / MPA, wire_mm, u0, knee)
        assert float(line.permissible_amplitude_Pa(mean)) / MPA == pytest.approx(expected, rel=1e-3)


def test_beyond_the_cap_only_the_cap_is_permitted(inner):
    """Past the knee of the diagram the upper stress stays at the cap (798 MPa at 21.4 mm), so the
    amplitude falls one to one with the mean and nothing is permitted at the cap."""
    line = inner.mean_stress_line
    cap = 830 - 0.64 * 50
    assert line.upper_cap_Pa / MPA == pytest.approx(cap, rel=1e-9)
    assert float(line.permissible_amplitude_Pa(700e6)) / MPA == pytest.approx(cap - 700, rel=1e-9)
    assert float(line.permissible_amplitude_Pa(cap * MPA)) == 0.0
    assert np.isinf(inner.equivalent_amplitude(10e6, cap * MPA))


def test_sn_curve_slope_comes_from_the_1e5_and_2e6_lines(diagram, inner):
    """Knee at 2e6 and the 2e6 line's fully reversed amplitude; slope m = ln 20 / ln(A_0(1e5) / A_0(2e6)),
    so the curve meets the 1e5 line exactly at zero mean and within 3 % in amplitude at the load cases."""
    lo, hi = diagram.line(INNER_WIRE_M, "low"), inner.mean_stress_line
    assert inner.knee_cycles == 2e6 and inner.knee_amplitude_Pa == hi.fully_reversed_amplitude_Pa
    assert inner.exponent == pytest.approx(np.log(20) / np.log(lo.fully_reversed_amplitude_Pa / hi.fully_reversed_amplitude_Pa))
    assert 10 < inner.exponent < 14          # hand: ln 20 / ln(382.2 / 298.9) = 12.2
    assert float(inner.amplitude_at(1e5)) == pytest.approx(lo.fully_reversed_amplitude_Pa, rel=1e-9)
    for case in ("tare", "crush"):
        mean = _static_stress_Pa(case)
        on_curve = float(inner.amplitude_at(1e5)) / float(inner.mean_stress_factor(mean))
        assert on_curve == pytest.approx(float(lo.permissible_amplitude_Pa(mean)), rel=0.03)
    assert inner.below_knee == "haibach" and inner.below_knee_exponent == 2 * inner.exponent - 1


def test_closed_form_damage_equals_pylife_woehler_curve_and_miner(inner):
    """Rainflow-type collective on the curve (Haibach below the knee) against pyLife 2.3's public
    WoehlerCurve / Fatigue.damage (miner_haibach), at the curve's P_s and, above the knee, at 97.5 %."""
    import pylife.strength.fatigue  # noqa: F401  (registers the 'fatigue' accessor)
    rng = np.random.default_rng(7)
    amps = rng.uniform(0.3, 1.6, 400) * inner.knee_amplitude_Pa
    counts = rng.integers(1, 50, amps.size).astype(float)
    wc = pd.Series({"k_1": inner.exponent, "ND": inner.knee_cycles, "SD": inner.knee_amplitude_Pa,
                    "TS": inner.strength_scatter_range, "failure_probability": 1 - inner.survival_probability})
    collective = pd.DataFrame({"amplitude": amps, "cycles": counts})
    ours = fa.miner_damage(fa.Cycles(2 * amps, np.zeros_like(amps), counts, "half"), inner, mean_correction="none")
    theirs = float(wc.woehler.miner_haibach().to_pandas().fatigue.damage(collective).sum())
    assert ours == pytest.approx(theirs, rel=1e-10)
    above = amps[amps > 1.2 * inner.knee_amplitude_Pa]   # above both conventions' knees
    at_design = inner.at_survival(0.975)
    assert at_design.cycles_to_failure(above) == pytest.approx(
        wc.woehler.cycles(above, failure_probability=0.025), rel=1e-9)


def test_spectral_damage_applies_the_diagram_factor_to_the_amplitudes(inner):
    """Dirlik about the crush mean equals Dirlik without mean correction of the PSD scaled by the
    line's factor squared (every amplitude times A_0 / tau_a,perm)."""
    f = np.linspace(0.5, 100, 400)
    p = 2e13 * np.exp(-((f - 20) / 8) ** 2)
    mean = _static_stress_Pa("crush")
    k = float(inner.mean_stress_factor(mean))
    assert k == pytest.approx(inner.knee_amplitude_Pa / float(inner.mean_stress_line.permissible_amplitude_Pa(mean)))
    with_line = fa.spectral_damage(f, p, 100.0, mean, inner, "dirlik")
    scaled = fa.spectral_damage(f, p * k**2, 100.0, 0.0, inner, "dirlik", mean_correction="none")
    assert with_line == pytest.approx(scaled, rel=1e-9) and with_line > 0


def test_a_single_curve_file_keeps_its_goodman_line_bit_for_bit():
    """spring_steel.toml: the curve's mean-stress dispatch is the Goodman expression it always was."""
    sn = load_sn_curve("spring_steel")
    assert sn.mean_stress_line is None and sn.for_wire(INNER_WIRE_M) is sn
    a, m = np.linspace(0, 400e6, 9), np.linspace(-900e6, 1200e6, 9)
    assert np.array_equal(sn.equivalent_amplitude(a, m), fa.goodman_amplitude(a, m, sn.ultimate_shear_strength_Pa))


def test_a_wire_outside_the_diagram_and_a_curve_without_a_wire_are_one_line_errors(diagram):
    with pytest.raises(ModelError, match=r"spring_steel_en13906.toml: diagram.wire_diameter: .*60 mm.*allowed: 0.01 to 0.05 m"):
        diagram.for_wire(60e-3)
    with pytest.raises(ModelError, match=r"depends on the wire diameter.*allowed: for_wire"):
        diagram.knee_amplitude_Pa
    rs = rfat.RideStress(fs_Hz=100.0, speed_m_per_s=10.0, locations={}, segments={}, segment_coils_from_bottom={},
                         static_Pa={}, total_coils={}, active_coils={}, provenance={"spring_set": "a test ride"})
    with pytest.raises(ModelError, match=r"a test ride records none for the inner spring.*allowed"):
        rfat.spring_curve(diagram, rs, "inner")
    assert rfat.spring_curve(diagram, rfat.RideStress(**{**rs.__dict__, "wire_diameter": {"inner": INNER_WIRE_M}}),
                             "inner") == diagram.for_wire(INNER_WIRE_M)


def test_diagram_file_errors_name_file_key_and_what_is_allowed(tmp_path):
    src = (load_sn_curve("spring_steel_en13906").source)
    text = open(src, encoding="utf-8").read()
    bad = tmp_path / "short.toml"
    bad.write_text(text.replace("upper_cap = { values = [890e6, 830e6, 780e6, 740e6, 690e6]",
                                "upper_cap = { values = [890e6, 830e6, 780e6, 740e6]"), encoding="utf-8")
    with pytest.raises(ModelError, match=r"short.toml: diagram.upper_cap: 4 values for 5 wire diameters \(allowed"):
        load_sn_curve(bad)
    crossed = tmp_path / "crossed.toml"
    crossed.write_text(text.replace("upper_at_zero_lower = { values = [760e6,", "upper_at_zero_lower = { values = [900e6,"),
                       encoding="utf-8")
    with pytest.raises(ModelError, match=r"crossed.toml: diagram.low_cycles.upper_at_zero_lower: .*not below .*allowed"):
        load_sn_curve(crossed)


def test_permissible_solid_stress_is_the_digitised_table(diagram):
    """EN 13906-1 permissible uncorrected stress at solid length: 874 / 840 / 813 MPa at 15 / 20 / 25 mm."""
    for d_mm, tau in ((15, 874), (20, 840), (25, 813)):
        assert diagram.permissible_solid_stress_Pa(d_mm * 1e-3) / MPA == pytest.approx(tau, rel=1e-3)
    assert np.isnan(diagram.permissible_solid_stress_Pa(70e-3))


# --- one survival probability: the file's P_s is the curve's, converted once ----------------------

def test_the_files_survival_probability_is_read_as_the_curves(tmp_path):
    """spring_steel.toml's 97.5 % (FKM) and the EN 13906 file's 90 % (assumed) are the P_s of the
    curves themselves; a design P_s the file leaves out is the curve's."""
    fkm = load_sn_curve("spring_steel")
    assert fkm.survival_probability == 0.975 and fkm.design_survival_probability == 0.975
    assert load_sn_curve("spring_steel_en13906").for_wire(INNER_WIRE_M).survival_probability == 0.90
    text = open(fkm.source, encoding="utf-8").read().replace("survival_probability = { value = 0.975",
                                                             "survival_probability = { value = 0.8")
    other = tmp_path / "p80.toml"
    other.write_text(text, encoding="utf-8")
    sn = load_sn_curve(other)
    assert sn.survival_probability == sn.design_survival_probability == 0.8
    assert sn.life_factor(0.8) == 1.0 and sn.at_survival(0.8) == sn


@pytest.mark.parametrize("name", ["spring_steel", "spring_steel_en13906"])
def test_life_at_the_curves_own_ps_is_the_curve_and_no_second_shift(name):
    """assess's lower bound at the curve's P_s is 1 / the damage on the curve, exactly (the old
    assess shifted it once more, by 10^(-1.96 s_N) = 0.255 for spring_steel); the median is the one
    conversion up from it, and another P_s the same conversion down."""
    from metro_exudyn.studies.service_life.assess import life_bounds
    sn = load_sn_curve(name).for_wire(INNER_WIRE_M)
    damage_per_year = 2.5e-3
    b = life_bounds([damage_per_year], sn, sn.survival_probability)
    assert b["lower"] == b["sn_only_lower"] == 1.0 / damage_per_year          # == the curve, no shift
    u_curve = {"spring_steel": 1.959964, "spring_steel_en13906": 1.281552}[name]
    assert b["median"] == pytest.approx(10 ** (u_curve * sn.log10_life_std) / damage_per_year, rel=1e-6)
    design = life_bounds([damage_per_year], sn, 0.975)["lower"]
    assert design == pytest.approx(10 ** (-(1.959964 - u_curve) * sn.log10_life_std) / damage_per_year, rel=1e-6)
    # the curve's own cycles at its P_s, and the shifted curve agrees with the conversion
    amps = np.array([0.8, 1.0, 1.5]) * sn.knee_amplitude_Pa
    assert np.array_equal(sn.at_survival(sn.survival_probability).cycles_to_failure(amps), sn.cycles_to_failure(amps))
    assert sn.at_survival(0.5).cycles_to_failure(amps) == pytest.approx(
        sn.cycles_to_failure(amps) * b["median"] * damage_per_year, rel=1e-12)
