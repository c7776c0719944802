"""The robust part of a spacecraft design's demise half: the design's whole re-entry flown
through the N sampled re-entries of the input's uncertainty block (:mod:`.uncertainty`), and the
statistics over them, those of the tank problem
(:func:`services.optimisation.robust.sample_statistics`).

Every design meets the same N samples (common random numbers): the inputs are parsed once per
problem and process (:func:`samples_of`), their values are the campaign sampler's for the
block's seed, and so is what a sample's fragments meet on the ground, the effective population
density of its orbit and year (the design's variables change neither). A design's sample k is
its re-entry configuration with sample k's values applied as a campaign applies them
(:func:`services.analyses.campaign.paths.apply_values`), checked and simulated
(:func:`services.analyses.reentry.run.simulated`), its E_c the casualty areas at the sample's
harm rule times that density: sample k of a campaign of the design's configuration (the
exported document's) with the same block, bit for bit. The leaf fragments a sample's designs
share (the structure's panels, released where the same parent phase releases them) fly once
per sample and process (models.demise.simulation ``_FLOWN``, pure caching), so a design costs
its own components' flights per sample.

Statistics (:func:`robust_demise`), over the N samples:

* ``demise_probability``: the fraction in which every component of interest demises (the
  objects the document's liquid mass fraction counts, ``reentry.lmf_component_ids``, by
  default every component but the structure: the tank problem's tanks), each released and
  melted away (a component carried to the ground inside a container that lands has not
  demised), with its 95 % Wilson interval; ``all_components_demised`` the count;
* ``casualty_expectation``: the spacecraft's E_c (all its fragments): mean, median, 95th
  percentile, min, max; ``casualty_expectation_p95`` with its distribution-free 95 % interval,
  and the probability that E_c exceeds 1e-4 with its Wilson interval;
* ``liquid_mass_fraction``, ``casualty_area_m2``, ``harmful_copies`` (copies landing with
  15 J or more): their summaries.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from models.casualty.assessment import (casualty_areas, casualty_expectation,
                                        effective_density_per_km2)
from models.casualty.population import PopulationGrid
from services.analyses.campaign import statistics as S
from services.analyses.campaign.paths import apply_values
from services.analyses.campaign.schema import Input, correlation_groups
from services.analyses.campaign.schema import checked_inputs as campaign_inputs
from services.analyses.casualty.risk import band_population, harm_rule, impact_latitudes
from services.analyses.reentry.run import simulated
from services.analyses.reentry.schema import ReentryConfig
from services.optimisation.robust import sample_statistics
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.optimisation.spacecraft_design.uncertainty import campaign_config, configuration_of
from services.optimisation.uncertainty import sampled_values
from services.platform.errors import InputError, format_error


@dataclass(frozen=True)
class Samples:
    """What every design shares of the N samples (module docstring)."""

    inputs: tuple[Input, ...]
    values: np.ndarray  # (N, d): sample k's value of each input
    density_per_km2: tuple[float, ...]  # sum_b p_b rho_b of sample k's orbit and year


def samples_of(request: SpacecraftOptimisation, materials: Mapping, grid: PopulationGrid,
               configuration: dict) -> Samples:
    """The block's N samples, parsed against ``configuration`` (a design's: the paths name no
    object, so any design's gives the same keys, values and densities)."""
    config = campaign_config(request, configuration)
    inputs = campaign_inputs(config, materials)
    values = sampled_values(request.uncertainty, inputs, correlation_groups(config, inputs))
    base = config.reentry_document()
    densities = []
    for row in values:
        sample = ReentryConfig.model_validate(apply_values(base, materials, inputs, row)[0])
        densities.append(effective_density_per_km2(
            impact_latitudes(sample)[0], band_population(grid, sample.reentry_year)[0]))
    return Samples(tuple(inputs), values, tuple(densities))


def problem_samples(request: SpacecraftOptimisation, materials: Mapping,
                    grid: PopulationGrid | None = None) -> Samples:
    """:func:`samples_of` parsed against the configuration the gateway checked the block
    against (:func:`.uncertainty.reference_configuration`); ``grid`` default: the default
    population grid."""
    from models.casualty.population import default_grid
    from services.optimisation.spacecraft_design.space import design_space
    from services.optimisation.spacecraft_design.uncertainty import reference_configuration

    ds = design_space(request, materials)
    return samples_of(request, materials, grid or default_grid(),
                      reference_configuration(request, ds, materials))


def components_of_interest(run) -> set:
    """The object ids the run's liquid mass fraction counts (its ``lmf_object_ids``, else every
    object of the tree it marks as counted: not the structure, nor its panels)."""
    if run.lmf_ids is not None:
        return set(run.lmf_ids)
    craft = run.craft
    out, stack = set(), [*craft.components, *(a for p in craft.panels for a in p.attached)]
    while stack:
        c = stack.pop()
        if c.in_lmf:
            out.add(c.id)
        stack.extend(c.children)
    return out


def robust_demise(samples: Samples, configuration: dict, materials: Mapping) -> dict:
    """A design's statistics over the samples (module docstring), of its re-entry
    ``configuration`` (:func:`.uncertainty.configuration_of`)."""
    n = len(samples.values)
    demised, ec, lmf = np.zeros(n, dtype=bool), np.zeros(n), np.zeros(n)
    area, harmful = np.zeros(n), np.zeros(n)
    interest = None
    for k, row in enumerate(samples.values):
        doc, table = apply_values(configuration, materials, samples.inputs, row)
        try:
            config = ReentryConfig.model_validate(doc)
            run = simulated(config, table)
        except InputError as exc:  # as a campaign's sample reports it
            raise ValueError(f"sample {k} breaks a rule of the re-entry model: "
                             + "; ".join(format_error(loc, m) for loc, m in exc.errors)) from None
        rows = casualty_areas(run.document["objects"], *harm_rule(config))
        area[k] = sum(r["casualty_area_m2"] for r in rows)
        ec[k] = casualty_expectation(area[k], samples.density_per_km2[k])
        harmful[k] = sum(r["quantity"] for r in rows if r["outcome"] == "lands_harmful")
        if interest is None:  # the same tree in every sample
            interest = components_of_interest(run)
        demised[k] = interest <= {r.id for r in run.result.objects if r.demised}
        value = run.document["liquid_mass_fraction"]
        lmf[k] = np.nan if value is None else value
    return sample_statistics(demised, ec, lmf) | {
        "all_components_demised": int(demised.sum()),
        "components_of_interest": len(interest or ()),
        "casualty_area_m2": S.summary(area), "harmful_copies": S.summary(harmful),
        "counts": {"demise_probability": "every component of interest demised",
                   "casualty_expectation": "lands_harmful",
                   "probability_above_limit": "lands_harmful"}}


def design_statistics(samples: Samples, doc: dict, materials: Mapping, expansion=None) -> dict:
    """:func:`robust_demise` of a decoded document that passed its check (``expansion``: its
    checked expansion)."""
    return robust_demise(samples, configuration_of(doc, materials, expansion), materials)
