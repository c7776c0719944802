"""The gateway's semantic check of each job kind's request, against the material table of the
caller's key and this deployment's limits: ``check(settings, body, materials)`` raises
InputError (422). Named by the kinds' declarations (services.job_kinds); each imports its rules
when first called."""

from __future__ import annotations

from collections.abc import Mapping

from models.materials import Material
from services.platform.settings import Settings


def check_reentry(settings: Settings, body, materials: Mapping[str, Material],
                  casualty: bool = False) -> None:
    """The configuration's rules and the casualty inputs' (orbit, year in the population
    model's range, latitude distribution) against this deployment's population: a re-entry
    analysis and a casualty assessment alike. A spacecraft document is expanded first
    (services.spacecraft.checks, where the placement checks run) and its refusals name the
    document's fields."""
    from services.analyses.casualty.risk import check_casualty_inputs, deployment_population
    from services.analyses.reentry.schema import check_reentry_config
    from services.spacecraft.checks import reentry_inputs
    from services.spacecraft.document import SpacecraftDocument

    if isinstance(body, SpacecraftDocument):
        _, body = reentry_inputs(body, materials, casualty=casualty)
    else:
        check_reentry_config(body, materials)
    check_casualty_inputs(body, deployment_population(settings))


def check_casualty(settings: Settings, body, materials: Mapping[str, Material]) -> None:
    """A re-entry configuration's rules with the orbit and re-entry year required."""
    check_reentry(settings, body, materials, casualty=True)


def check_survivability(_settings: Settings, body, materials: Mapping[str, Material]) -> None:
    from services.analyses.survivability.schema import check_survivability_request
    from services.spacecraft.checks import survivability_inputs
    from services.spacecraft.document import SpacecraftDocument

    if isinstance(body, SpacecraftDocument):
        survivability_inputs(body, materials)
    else:
        check_survivability_request(body, materials)


def check_campaign(settings: Settings, body, materials: Mapping[str, Material]) -> None:
    """The campaign's rules (paths, distributions, bounds, N) and, for the nominal
    configuration and each input at its support's ends, the re-entry and casualty rules."""
    from services.analyses.campaign.schema import check_campaign_config
    from services.analyses.casualty.risk import check_casualty_inputs, deployment_population
    from services.spacecraft.checks import campaign_inputs
    from services.spacecraft.document import SpacecraftDocument

    grid = deployment_population(settings)

    def casualty(config, _materials):
        check_casualty_inputs(config, grid)
    if isinstance(body, SpacecraftDocument):  # refusals located in its campaign block
        campaign_inputs(body, materials, settings.max_campaign_samples, casualty)
    else:
        check_campaign_config(body, materials, settings.max_campaign_samples, casualty)


def check_scenario(settings: Settings, scenario, materials: Mapping[str, Material]) -> None:
    """A tank scenario, with this deployment's limit of samples per design and population (its
    uncertainty block)."""
    from services.analyses.casualty.risk import deployment_population
    from services.optimisation.scenario_checks import check_scenario as check

    check(scenario, materials, settings.max_robust_samples, deployment_population(settings))


def check_optimisation(settings: Settings, body, materials: Mapping[str, Material]) -> None:
    """A tank scenario (:func:`check_scenario`) or a spacecraft optimisation input, its design
    space checked against its document and the materials."""
    if getattr(body, "kind", None) == "spacecraft":
        from services.analyses.casualty.risk import deployment_population
        from services.optimisation.spacecraft_design.checks import check_request

        check_request(body, materials, settings.max_robust_samples,
                      deployment_population(settings))
        return
    check_scenario(settings, body, materials)


def check_design_sweep(settings: Settings, body, materials: Mapping[str, Material]) -> None:
    check_scenario(settings, body.scenario, materials)
