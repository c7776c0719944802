"""A spacecraft optimisation input's uncertainty block (robust design) as a campaign over each
design's re-entry configuration: the configuration its paths are checked against, its campaign,
and the gateway's checks. Imports no model kernel: the gateway validates with it.

The block is the tank problem's (:class:`services.optimisation.scenario.UncertaintySpec`) and so
are its rules (:mod:`services.optimisation.uncertainty`): ``uncertainties`` and
``correlations`` are a campaign's, with the campaign's checks (distribution parameters,
physical ranges, the configuration and its casualty inputs at each input's support ends), named
``uncertainty.<field>``; the paths name the re-entry part of a design's configuration
(:data:`services.optimisation.uncertainty.PATH_PREFIXES`: ``initial_state.<field>``,
``options.breakup_altitude_km``, ``options.coefficients.<NAME>``,
``materials.<name>.<property>``, ``orbit.inclination_deg``, ``reentry_year``). An
``objects[<row>]`` path is refused: the components are the design's variables, and a row of
the configuration is not the same object in every design. A material path must name a material
of the document or of a variable's choices.

The paths are checked against a decoded design's configuration (:func:`reference_configuration`):
the design at the centre of the genes' bounds, else at their lower, else at their upper bounds,
else the document as given, the first that expands. They name no object, so their keys and the
samples' values are the same for every design: sample k's values depend only on (seed, k) (the
Latin hypercube's also on N), the campaign sampler's common random numbers.
"""

from __future__ import annotations

from collections.abc import Mapping

from models.casualty.population import PopulationGrid
from services.analyses.campaign.schema import CampaignConfig
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.optimisation.spacecraft_design.space import DesignSpace, decode
from services.optimisation.uncertainty import check_block, path_errors
from services.platform.errors import InputError

#: the objectives and constraint types that read the statistics over the samples
ROBUST_OBJECTIVES = ("demise_probability", "casualty_expectation_p95")
ROBUST_CONSTRAINTS = ("casualty_expectation_p95",)


def robust_without_uncertainty(request: SpacecraftOptimisation) -> list[tuple[tuple, str]]:
    """A robust objective or constraint asked for without an uncertainty block to sample."""
    if request.uncertainty is not None:
        return []
    need = "a statistic over sampled re-entries: give an uncertainty block"
    return ([(("objectives", i), f"{name!r} is {need}")
             for i, name in enumerate(request.objectives) if name in ROBUST_OBJECTIVES]
            + [(("constraints", i, "type"), f"{c.type!r} is {need}")
               for i, c in enumerate(request.constraints) if c.type in ROBUST_CONSTRAINTS])


def configuration_of(doc, materials: Mapping, expansion=None) -> dict:
    """A document's re-entry configuration as a campaign's document
    (:meth:`services.analyses.campaign.schema.CampaignConfig.reentry_document`: every field
    written); InputError when the document does not expand or breaks a rule. ``expansion``:
    the document's, already checked (not expanded again)."""
    from services.spacecraft.checks import reentry_inputs

    _, config = reentry_inputs(doc, materials, casualty=True, expansion=expansion)
    return config.model_dump(mode="json")


def reference_configuration(request: SpacecraftOptimisation, ds: DesignSpace,
                            materials: Mapping) -> dict:
    """The configuration the block's paths are checked against (module docstring)."""
    lower, upper, _ = ds.bounds()
    candidates = [decode(ds, [(a + b) / 2 for a, b in zip(lower, upper)]), decode(ds, lower),
                  decode(ds, upper), ds.base]
    last = None
    for doc in candidates:
        try:
            return configuration_of(doc, materials)
        except InputError as exc:
            last = exc
    raise InputError([(("uncertainty",), "no design to check the paths against: neither the "
                       "designs at the centre and the ends of the variables' bounds nor the "
                       "document give a re-entry configuration (" + "; ".join(
                           str(m) for _, m in last.errors[:2]) + ")")])


def campaign_config(request: SpacecraftOptimisation, configuration: dict) -> CampaignConfig:
    """The uncertainty block as a campaign of a design's re-entry configuration: what each
    design's samples are, and what a direct campaign of its exported document would run."""
    return CampaignConfig.model_validate(configuration
                                         | request.uncertainty.model_dump(mode="json"))


def used_materials(request: SpacecraftOptimisation, configuration: dict) -> set[str]:
    """The materials some design may fly: the configuration's and the variables' choices."""
    names = {o["material"] for o in configuration["objects"]}
    return names | {x for v in request.variables if v.path.endswith(".material")
                    for x in v.choices or ()}


def uncertainty_errors(request: SpacecraftOptimisation, ds: DesignSpace | None,
                       materials: Mapping, max_samples: int | None,
                       grid: PopulationGrid | None) -> list[tuple[tuple, str]]:
    """(loc, message) of every rule of the block and of the robust objectives and constraints
    (module docstring); ``max_samples`` the deployment's DEMISURV_MAX_ROBUST_SAMPLES (None: the
    block's own N), ``grid`` its population (None: the default grid)."""
    spec = request.uncertainty
    if spec is None:
        return robust_without_uncertainty(request)
    if ds is None:  # the variables are wrong: their errors say so, and no design decodes
        return []
    try:
        configuration = reference_configuration(request, ds, materials)
    except InputError as exc:
        return list(exc.errors)
    errors = path_errors(spec, used_materials(request, configuration), materials,
                         "the components are the design's variables",
                         "neither the document's nor one of a variable's choices")
    if errors:
        return errors
    if grid is None:
        from models.casualty.population import default_grid

        grid = default_grid()
    try:
        check_block(campaign_config(request, configuration), materials,
                    max_samples if max_samples is not None else spec.samples, grid)
    except InputError as exc:
        return list(exc.errors)
    return []
