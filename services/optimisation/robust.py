"""The robust part of a design's demise half: its tanks flown through the N sampled re-entries
of the scenario's uncertainty block, and the statistics over them.

Every design meets the same N samples (common random numbers, :mod:`.uncertainty`), so what
the samples share is computed once per scenario and process (:func:`sample_flights`): each
sample's values applied to the scenario's spacecraft configuration as a campaign applies them
(:func:`services.analyses.campaign.paths.apply_values`), its material table, its parent phase
to main break-up (:func:`models.demise.simulation.simulate_parent`, which does not depend on
the tanks) and the population density its debris meets. A design then costs one compiled tank
trajectory per sample (:func:`models.demise.simulation.fly_fragment_cached`, as
:func:`~models.demise.simulation.simulate` flies a released component), so sample k of a design
is the tank of sample k of a campaign of its re-entry configuration
(:func:`.design_reentry.design_reentry_document`) with the same uncertainties and seed, bit for
bit.

Statistics (:func:`robust_demise`), over the N samples:

* ``demise_probability``: the fraction in which every tank demises (the n tanks are identical
  and share one trajectory: the tank fragment is demised), with its 95 % Wilson interval
  (:func:`services.analyses.campaign.statistics.wilson_interval`);
* ``casualty_expectation``: the tanks' E_c (their casualty area times the sample's effective
  population density, 0 when they demise): mean, median, 95th percentile (linear
  interpolation, :func:`services.analyses.campaign.statistics.summary`), min, max;
  ``casualty_expectation_p95`` with its distribution-free 95 % interval (order statistics
  x_(r) <= q_0.95 < x_(s), r and s the binomial(N, 0.95) 2.5 % and 97.5 % quantiles; the upper
  end is None when N is too small to bound it, below 72 samples); the probability that E_c
  exceeds 1e-4 with its Wilson interval;
* ``liquid_mass_fraction``: the summary of the tanks' LMF;
* ``outcome_probabilities``: per outcome of the tank fragment (models.demise.simulation:
  ``demised``, ``lands_harmless`` below the 15 J threshold at the ground, ``lands_harmful``;
  ``undetermined`` when a flight ended aloft on a limit) the fraction of samples with its
  Wilson interval; ``counts`` says which outcome each statistic counts: the demise probability
  counts ``demised``, E_c ``lands_harmful`` (the only outcome with a casualty area).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy import stats

from models.casualty.assessment import casualty_expectation, effective_density_per_km2
from models.casualty.population import PopulationGrid
from models.demise import coefficients as C
from models.demise.simulation import (OUTCOMES, UNDETERMINED, FlightContext, ParentPhase,
                                     fly_fragment_cached, simulate_parent)
from models.materials import Material
from models.tanks import TankLayout
from services.analyses.campaign import statistics as S
from services.analyses.campaign.run import EC_LIMIT
from services.analyses.campaign.paths import apply_values
from services.analyses.casualty.risk import band_population, impact_latitudes
from services.analyses.reentry.run import build_spacecraft
from services.analyses.reentry.schema import ObjectIn, ReentryConfig
from services.optimisation.design import Design
from services.optimisation.design_reentry import spacecraft_reentry_document, tank_object
from services.optimisation.scenario import Scenario
from services.optimisation.uncertainty import checked_inputs, sampled_values


@dataclass
class SampleFlight:
    """What every design shares of one sample (module docstring)."""

    materials: Mapping[str, Material]  # the table with the sample's material values
    flight: FlightContext  # the sample's options and coefficients
    phase: ParentPhase  # the parent to main break-up
    density_per_km2: float  # sum_b p_b rho_b of the sample's orbit and year


def sample_flights(scenario: Scenario, materials: Mapping[str, Material],
                   grid: PopulationGrid) -> list[SampleFlight]:
    """The N samples of the scenario's uncertainty block, flown to main break-up."""
    inputs, groups = checked_inputs(scenario, materials)
    values = sampled_values(scenario.uncertainty, inputs, groups)
    base = spacecraft_reentry_document(scenario)
    out = []
    for row in values:
        doc, table = apply_values(base, materials, inputs, row)
        config = ReentryConfig.model_validate(doc)
        options = config.options.to_model(record=False)
        flight = FlightContext(options, None)
        phase = simulate_parent(build_spacecraft(config, table),
                                config.initial_state.to_model(), options, context=flight)
        density = effective_density_per_km2(impact_latitudes(config)[0],
                                            band_population(grid, config.reentry_year)[0])
        out.append(SampleFlight(table, flight, phase, density))
    return out


def fly_tanks(sample: SampleFlight, design: Design, layout: TankLayout):
    """The design's tanks released at the sample's main break-up (a models.demise
    ObjectResult, per tank)."""
    tank = ObjectIn.model_validate(tank_object(design, layout)).to_component(
        sample.materials[design.material])
    flight = sample.flight
    flight.fragment_cache.clear()  # every design its own tank
    return fly_fragment_cached(tank, sample.phase.breakup_time_s, sample.phase.breakup_state.copy(),
                               flight.coef[C.T_INITIAL], False, tank.quantity, [], flight, [])[0]


def quantile_interval(values: np.ndarray, q: float = 0.95, level: float = 0.95
                      ) -> list[float | None]:
    """The distribution-free interval [x_(r), x_(s)] of the q-quantile (module docstring)."""
    n = len(values)
    ordered = np.sort(values)
    tail = (1.0 - level) / 2.0
    r = int(stats.binom.ppf(tail, n, q))  # P(B < r) <= tail: x_(r) is below q_0.95
    s = int(stats.binom.ppf(1.0 - tail, n, q)) + 1
    return [float(ordered[r - 1]) if r >= 1 else None,
            float(ordered[s - 1]) if s <= n else None]


def sample_statistics(demised: np.ndarray, ec: np.ndarray, lmf: np.ndarray) -> dict:
    """The statistics over N samples (module docstring) of the demise flags (the event the
    demise probability counts), the E_c and the LMF of each sample: the tank problem's and a
    spacecraft design's (:mod:`.spacecraft_design.robust`) alike."""
    n = len(ec)
    k = int(np.count_nonzero(demised))
    above = int((ec > EC_LIMIT).sum())
    ec_summary = S.summary(ec)
    return {"samples": n, "demise_probability": k / n,
            "demise_probability_interval": list(S.wilson_interval(k, n)),
            "casualty_expectation": ec_summary,
            "casualty_expectation_p95": ec_summary["p95"],
            "casualty_expectation_p95_interval": quantile_interval(ec),
            "casualty_expectation_limit": EC_LIMIT,
            "probability_above_limit": above / n,
            "probability_above_limit_interval": list(S.wilson_interval(above, n)),
            "liquid_mass_fraction": S.summary(lmf)}


def robust_demise(samples: list[SampleFlight], design: Design, layout: TankLayout) -> dict:
    """The design's statistics over the samples (module docstring)."""
    n = len(samples)
    demised = np.zeros(n, dtype=bool)
    ec = np.zeros(n)
    lmf = np.zeros(n)
    outcomes = dict.fromkeys(OUTCOMES + (UNDETERMINED,), 0)
    for k, sample in enumerate(samples):
        r = fly_tanks(sample, design, layout)
        demised[k] = r.demised
        outcomes[r.outcome] += 1
        ec[k] = casualty_expectation(r.quantity * r.casualty_area_m2, sample.density_per_km2)
        lmf[k] = 1.0 - r.final_mass_kg / r.initial_mass_kg
    return sample_statistics(demised, ec, lmf) | {
        "all_tanks_demised": int(demised.sum()),
        "outcome_probabilities": {
            name: {"probability": c / n, "samples": c,
                   "interval": list(S.wilson_interval(c, n))}
            for name, c in outcomes.items()},
        "counts": {"demise_probability": "demised",
                   "casualty_expectation": "lands_harmful",
                   "probability_above_limit": "lands_harmful"}}
