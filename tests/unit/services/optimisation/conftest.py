import pytest
from tank_fixtures import REFERENCE_SCENARIO

from models.materials import material_table
from services.optimisation.problem import problem_context
from services.optimisation.scenario import Scenario


@pytest.fixture(scope="module")
def materials():
    return material_table()


@pytest.fixture(scope="module")
def scenario():
    return Scenario.model_validate(REFERENCE_SCENARIO)


@pytest.fixture(scope="module")
def ctx(scenario, materials):
    return problem_context(scenario, materials)
