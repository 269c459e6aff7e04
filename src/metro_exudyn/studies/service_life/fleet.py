"""Fleet numbers from a spring's life distribution: the probability of fracture within the design
life, the expected fractures a year in a fleet, and the inspection interval at a target probability.

The life of a spring is log-normal: log10 L ~ Normal(log10 L_50, s) with
s = sqrt(s_N^2 + s_seed^2 / n), the S-N life scatter and the uncertainty of the n-seed mean of the
annual damage (:func:`metro_exudyn.studies.service_life.assess.life_bounds`; no seed term with one
seed or in the frequency domain).  Then::

    P(L < T)            = Phi((log10 T - log10 L_50) / s)
    fractures a year    = n_springs P(L < 1 year)          (renewal: see RENEWAL)
    inspection interval = L_50 10^(s Phi^-1(p_target))     (the T at which P(L < T) = p_target)

An uncertainty study (``metro-exudyn uncertainty``) samples the model's inputs on its own cases,
not on a duty cycle: its spread does not enter here.
"""
from __future__ import annotations

import math
from statistics import NormalDist

from metro_exudyn.parts.duty import Fleet

RENEWAL = ("every spring of the fleet taken as new: the first year's expected fractures, n P(L < 1 year) "
           "(a fractured spring is replaced by a new one, the survivors' damage is not carried over); a fleet "
           "of mixed age tends to the renewal rate n / E[L] (fractures_per_year_renewal)")
SCATTER_SOURCES = "S-N life scatter and the seed scatter of the annual damage (where >= 2 seeds); not the uncertainty study"


def life_log10_std(bounds: dict) -> float:
    """s = sqrt(s_N^2 + s_seed^2 / n) of a :func:`~metro_exudyn.studies.service_life.assess.life_bounds` result."""
    seed = bounds.get("seed_log10_std")
    seed_term = 0.0 if seed is None else seed / math.sqrt(bounds["n_seeds"])
    return math.hypot(bounds["sn_log10_life_std"], seed_term)


def fracture_probability(median_years: float, log10_std: float, years: float) -> float:
    """P(L < T) of a log-normal life (a step at the median without scatter)."""
    if not median_years > 0 or math.isinf(median_years):
        return 0.0 if math.isinf(median_years) else 1.0
    z = math.log10(years) - math.log10(median_years)
    if log10_std == 0:
        return 1.0 if z >= 0 else 0.0
    return 0.5 * math.erfc(-z / log10_std / math.sqrt(2.0))     # Phi, without erf's cancellation in the far tail


def interval_at_probability(median_years: float, log10_std: float, probability: float) -> float:
    """The T at which P(L < T) reaches ``probability`` [years]."""
    return median_years * 10.0 ** (log10_std * NormalDist().inv_cdf(probability))


def spring_fleet(median_years: float, log10_std: float, n_springs: int, fleet: Fleet, basis: str) -> dict:
    """Fleet numbers of one spring (inner or outer) of which the fleet has ``n_springs``."""
    mean_life = median_years * math.exp(0.5 * (log10_std * math.log(10.0)) ** 2)
    return {"basis": basis, "n_springs": n_springs, "median_life_years": median_years, "log10_std": log10_std,
            "fracture_probability_design_life": fracture_probability(median_years, log10_std, fleet.design_life_years),
            "fractures_per_year": n_springs * fracture_probability(median_years, log10_std, 1.0),
            "fractures_per_year_renewal": n_springs / mean_life if mean_life > 0 else math.inf,
            "inspection_interval_years": interval_at_probability(median_years, log10_std,
                                                                 fleet.inspection_target_probability)}


def fleet_numbers(fleet: Fleet | None, life: dict, status: dict) -> dict | None:
    """The fleet numbers of an assessment (None without a [fleet] table in the duty file).

    Parameters
    ----------
    fleet : Fleet or None
        Cars, spring sets (axle boxes) per car, design life and the inspection target probability.
    life : dict
        spring -> :func:`~metro_exudyn.studies.service_life.assess.life_bounds` over every condition.
    status : dict
        spring -> :func:`~metro_exudyn.studies.service_life.assess.validity_status`: a spring without a
        valid life is counted on its valid conditions' life, said in ``basis`` (it leaves out the invalid
        conditions' damage: fewer fractures than the line may cause).
    """
    if fleet is None:
        return None
    n = fleet.cars * fleet.spring_sets_per_car      # each axle box: one inner and one outer spring
    springs = {}
    for sp, lf in life.items():
        st = status[sp]
        if st["status"] == "valid":
            springs[sp] = spring_fleet(lf["median"], life_log10_std(lf), n, fleet, "all conditions")
        elif st["valid_only"] is not None:
            springs[sp] = spring_fleet(st["valid_only"]["median"], st["valid_only"]["log10_std"], n, fleet,
                                       "valid conditions only (no valid life over all: the invalid conditions' "
                                       "damage is left out, so these numbers are not conservative)")
        else:
            springs[sp] = None
    counted = [v for v in springs.values() if v is not None]
    return {"cars": fleet.cars, "spring_sets_per_car": fleet.spring_sets_per_car,
            "design_life_years": fleet.design_life_years,
            "inspection_target_probability": fleet.inspection_target_probability,
            "fracture_probability_design_life": max((v["fracture_probability_design_life"] for v in counted), default=None),
            "fractures_per_year": sum(v["fractures_per_year"] for v in counted) if counted else None,
            "inspection_interval_years": min((v["inspection_interval_years"] for v in counted), default=None),
            "springs": springs, "renewal": RENEWAL, "scatter": SCATTER_SOURCES}
