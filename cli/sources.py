"""The data the local commands compute with, read from the settings as the workers read it
(the CLI does not read the service's database)."""

from __future__ import annotations

from cli.io import BadInput


def materials():
    """Built-in and file materials."""
    from models.materials import material_table
    from services.platform.materials import file_materials
    from services.platform.settings import get_settings

    return material_table(file_materials(get_settings()))


def population():
    """The population grid of the casualty expectation (DEMISURV_POPULATION_GRID_FILE)."""
    from services.analyses.casualty.risk import deployment_population
    from services.platform.settings import get_settings

    try:
        return deployment_population(get_settings())
    except (OSError, ValueError) as exc:
        raise BadInput([f"DEMISURV_POPULATION_GRID_FILE: {exc}"]) from None


def scenario(path: str):
    """An optimisation scenario from a file, checked against the materials: (scenario, table)."""
    from cli.io import read_json, validate
    from services.optimisation.scenario import Scenario
    from services.optimisation.scenario_checks import check_scenario

    checked = validate(Scenario, read_json(path))
    table = materials()
    check_scenario(checked, table)
    return checked, table
