"""A scenario's uncertainty block as a campaign: its checked inputs, its samples and its checks.
Imports no model kernel: the gateway validates with it.

The block's ``uncertainties``, ``correlations``, ``samples``, ``seed`` and ``method`` are a
campaign's (:class:`services.analyses.campaign.schema.CampaignConfig`) over the scenario's
spacecraft configuration (:func:`.design_reentry.spacecraft_reentry_document`), so the
campaign's checks apply as they are (paths, distribution parameters, physical ranges, the
configuration at each input's support ends), named ``uncertainty.<field>``; and the samples
are the campaign's (:func:`services.analyses.campaign.sampling.sample_values`): sample k's
inputs depend only on (seed, k) (the Latin hypercube's also on N), the same for every design of
every generation (common random numbers).

Paths name the re-entry part of the scenario only (:data:`PATH_PREFIXES`): the tanks are the
design's variables and the structure is fixed by the scenario, so ``objects[...]`` paths are
refused; a ``materials.<name>`` path must name the wall's material or one of the design space.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from models.casualty.population import PopulationGrid
from models.materials import Material
from services.analyses.campaign.sampling import sample_values
from services.analyses.campaign.schema import (CampaignConfig, Input, check_campaign_config,
                                               correlation_groups)
from services.analyses.campaign.schema import checked_inputs as campaign_inputs
from services.analyses.casualty.risk import check_casualty_inputs
from services.optimisation.design_reentry import spacecraft_reentry_document
from services.optimisation.scenario import Scenario, UncertaintySpec, robust_without_uncertainty
from services.platform.errors import InputError

#: what an uncertain path of a tank scenario may start with (module docstring)
PATH_PREFIXES = ("initial_state.", "options.breakup_altitude_km", "options.coefficients.",
                 "materials.", "orbit.inclination_deg", "reentry_year")


def campaign_config(scenario: Scenario, document: dict | None = None) -> CampaignConfig:
    """The uncertainty block as a campaign of ``document`` (default: the scenario's spacecraft
    configuration; a design's, :func:`.design_reentry.design_reentry_document`, for a direct
    campaign of that design)."""
    spec = scenario.uncertainty
    doc = spacecraft_reentry_document(scenario) if document is None else document
    return CampaignConfig.model_validate(doc | spec.model_dump(mode="json"))


def path_errors(spec: UncertaintySpec, used: set[str], materials: Mapping[str, Material],
                variables: str, used_words: str) -> list[tuple[tuple, str]]:
    """The block's paths outside the re-entry part (:data:`PATH_PREFIXES`), or naming a
    material no design uses (``used``, ``used_words`` in the message), at
    ``uncertainty.uncertainties[i].path``; ``variables`` says what the design's variables are
    (why ``objects[...]`` is refused)."""
    errors = []
    for i, u in enumerate(spec.uncertainties):
        where = ("uncertainty", "uncertainties", i, "path")
        if not u.path.startswith(PATH_PREFIXES):
            errors.append((where, f"{u.path!r} is not a field of the scenario's re-entry part "
                                  "(initial_state.<field>, options.breakup_altitude_km, "
                                  "options.coefficients.<NAME>, materials.<name>.<property>, "
                                  f"orbit.inclination_deg, reentry_year); {variables}"))
        elif u.path.startswith("materials."):
            name = u.path[len("materials."):].rpartition(".")[0]
            if name in materials and name not in used:  # an unknown one: the campaign's rule
                errors.append((where, f"material {name!r} is {used_words}: it would never "
                                      "be used"))
    return errors


def check_uncertainty(scenario: Scenario, materials: Mapping[str, Material],
                      max_samples: int | None, grid: PopulationGrid) -> None:
    """Every rule of the uncertainty block and of the robust objectives and constraints; raises
    InputError naming ``uncertainty.<field>``, ``objectives.demise`` or
    ``constraints.<name>``."""
    spec = scenario.uncertainty
    if spec is None:
        errors = robust_without_uncertainty(scenario)
        if errors:
            raise InputError(errors)
        return
    errors = path_errors(spec, {scenario.spacecraft.wall.material,
                                *scenario.design_space.materials}, materials,
                         "the tanks are the design's variables",
                         "neither the wall's nor one of the design space")
    if errors:
        raise InputError(errors)
    check_block(campaign_config(scenario), materials,
                max_samples if max_samples is not None else spec.samples, grid)


def check_block(config: CampaignConfig, materials: Mapping[str, Material], max_samples: int,
                grid: PopulationGrid) -> None:
    """A campaign's rules of an uncertainty block as ``config`` (a design's re-entry
    configuration with the block: distributions, physical ranges, the configuration and its
    casualty inputs at each input's support ends, at most ``max_samples``), InputError
    naming ``uncertainty.<field>``."""
    try:
        check_campaign_config(config, materials, max_samples,
                              lambda c, _materials: check_casualty_inputs(c, grid))
    except InputError as exc:
        raise InputError([(("uncertainty", *loc), _setting(loc, msg))
                          for loc, msg in exc.errors]) from None


def _setting(loc: tuple, message: str) -> str:
    return (message.replace("DEMISURV_MAX_CAMPAIGN_SAMPLES", "DEMISURV_MAX_ROBUST_SAMPLES")
            if loc == ("samples",) else message)


def checked_inputs(scenario: Scenario, materials: Mapping[str, Material]
                   ) -> tuple[list[Input], list]:
    """The block's inputs and correlated groups, as a campaign checks them (the gateway has
    checked the rest)."""
    config = campaign_config(scenario)
    inputs = campaign_inputs(config, materials)
    return inputs, correlation_groups(config, inputs)


def sampled_values(spec: UncertaintySpec, inputs: list[Input], groups: list) -> np.ndarray:
    """The (N, d) input values of samples 0 .. N - 1 (module docstring)."""
    return sample_values(spec.method, spec.seed, spec.samples, 0, spec.samples, inputs, groups)
