"""Uncertainty and sensitivity of the paper's conclusions over the reconstructed model values.

The paper (Zhou et al. 2019) omits its Table 1 (spring geometry) and Table 3 (vehicle); the values
standing in for them, and a few literature values, carry plausible ranges in
models/uncertainty/ranges.toml.  Over that space: Morris screening of every ranged value
(:mod:`design`), Sobol first- and total-order indices with bootstrap confidence intervals on the
top ones, the probability of each of the paper's conclusions with its binomial confidence interval
and the 5 / 50 / 95 % values of the quantities it argues with (:mod:`answers`), evaluated with the
frequency-domain model (:mod:`evaluate`) and spot-checked by time-domain rides (:mod:`spot`).
Samples that break a plausibility constraint (:func:`space.plausibility_violations`) are counted
and left out.  Each evaluated sample is stored, so an interrupted run resumes (:mod:`run`).
"""
from metro_exudyn.studies.uncertainty.run import UncertaintyResult, UncertaintySettings, run_uncertainty

__all__ = ["UncertaintyResult", "UncertaintySettings", "run_uncertainty"]
