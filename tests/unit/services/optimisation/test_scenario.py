"""The scenario of the tank problem (MODELS.md 6.1): schema, field rules, checks, cache key and
the example scenarios."""

import json
from pathlib import Path

import pytest
from pydantic import ValidationError
from tank_fixtures import DENSE, REFERENCE_SCENARIO, with_blocks

from services.optimisation.scenario import Scenario, scenario_key
from services.optimisation.scenario_checks import check_scenario
from services.platform.errors import InputError


def test_the_reference_scenario_is_the_default_scenario(scenario):
    assert scenario == Scenario()
    assert Scenario.model_validate({}) == scenario


def test_scenario_rejects_unknown_fields():
    with pytest.raises(ValidationError) as exc:
        Scenario.model_validate({"spacecraft": {"mass": 2000}})
    assert exc.value.errors()[0]["loc"] == ("spacecraft", "mass")


@pytest.mark.parametrize("block, field", [("tanks", {"min": 3, "max": 2}),
                                          ("thickness_mm", {"min": 5, "max": 0.5})])
def test_reversed_bounds_are_an_error_on_the_field(block, field):
    with pytest.raises(ValidationError) as exc:
        with_blocks({}, design_space={block: field})
    assert exc.value.errors()[0]["loc"] == ("design_space", block)


@pytest.mark.parametrize("population", [2, 0, 10])
def test_population_below_4_or_not_a_multiple_of_4_is_refused(population):
    # DEAP's selTournamentDCD(pop, len(pop)) needs len(pop) % 4 == 0
    with pytest.raises(ValidationError) as exc:
        with_blocks({}, optimiser={"population": population})
    assert exc.value.errors()[0]["loc"] == ("optimiser", "population")


@pytest.mark.parametrize("blocks, loc", [
    ({"design_space": {"tanks": {"min": 1, "max": 7}}}, ("design_space", "tanks", "max")),
    ({"design_space": {"thickness_mm": {"min": 0, "max": 5}}},
     ("design_space", "thickness_mm", "min")),
    ({"design_space": {"materials": ["A316", "A316"]}}, ("design_space", "materials")),
    ({"design_space": {"shapes": ["sphere", "sphere"]}}, ("design_space", "shapes")),
    ({"optimiser": {"generations": 0}}, ("optimiser", "generations")),
    ({"placement": {"k2": 0.9}}, ("placement", "k2")),
])
def test_field_rules_name_the_field(blocks, loc):
    with pytest.raises(ValidationError) as exc:
        with_blocks({}, **blocks)
    assert exc.value.errors()[0]["loc"] == loc


def test_reference_scenario_passes_the_semantic_checks(scenario, materials):
    check_scenario(scenario, materials)


def test_unknown_material_is_named_by_its_index(materials):
    sc = with_blocks({}, design_space={"materials": ["Al-6061-T6", "Unobtainium"]})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert exc.value.errors[0][0] == ("design_space", "materials", 1)


def test_unknown_wall_material_is_named(materials):
    sc = with_blocks({}, spacecraft={"wall": {"material": "Balsa"}})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert ("spacecraft", "wall", "material") in [loc for loc, _ in exc.value.errors]


def test_tanks_that_cannot_fit_at_any_thickness_are_refused(materials):
    # a 1 m cube: one tank fits, two to six never do, even at the minimum thickness
    sc = with_blocks(DENSE, design_space={"tanks": {"min": 2, "max": 6}})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert exc.value.errors[0][0] == ("design_space", "tanks")
    check_scenario(with_blocks(DENSE, design_space={"tanks": {"min": 1, "max": 6}}), materials)


def test_breakup_above_the_initial_altitude_is_refused(materials):
    sc = with_blocks({}, reentry={"breakup_altitude_km": 130})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert exc.value.errors[0][0] == ("reentry", "breakup_altitude_km")


def test_demise_coefficients_are_a_scenario_setting_checked_by_name_and_range(materials):
    sc = with_blocks(REFERENCE_SCENARIO, reentry={"coefficients": {"KLETT_B": 0.3}})
    check_scenario(sc, materials)
    assert sc.reentry.overrides() == {"KLETT_B": 0.3}
    paper = with_blocks(REFERENCE_SCENARIO, reentry={"box_equivalent_diameter": "paper"})
    assert paper.reentry.overrides() == {"BOX_DEQ_FACTOR": 2.0}
    bad = with_blocks({}, reentry={"coefficients": {"KLETT_B": -1, "KLETT_Q": 1}})
    with pytest.raises(InputError) as exc:
        check_scenario(bad, materials)
    assert {loc for loc, _ in exc.value.errors} == {("reentry", "coefficients", "KLETT_B"),
                                                   ("reentry", "coefficients", "KLETT_Q")}


def test_scenario_key_ignores_the_optimiser_and_the_design_space(scenario, materials):
    key = scenario_key(scenario, materials)
    assert key == scenario_key(with_blocks(REFERENCE_SCENARIO, optimiser={"seed": 7, "population": 40}),
                               materials)
    assert key == scenario_key(with_blocks(REFERENCE_SCENARIO, design_space={"tanks": {"min": 1, "max": 6}}),
                               materials)
    assert key != scenario_key(with_blocks(REFERENCE_SCENARIO, orbit={"altitude_km": 700}), materials)
    assert key != scenario_key(with_blocks(REFERENCE_SCENARIO, constraints={"max_mass_ratio": 0.2}),
                               materials)
    assert len(key) == 64 and key == scenario_key(Scenario(), materials)


EXAMPLES = Path(__file__).resolve().parents[4] / "examples" / "optimisation"


def test_the_reference_example_is_the_reference_scenario():
    assert json.loads((EXAMPLES / "reference.json").read_text()) == REFERENCE_SCENARIO


def test_every_example_scenario_is_valid(materials):
    files = sorted(EXAMPLES.glob("sc*.json"))
    assert len(files) == 4 * 4 * 3
    for path in files:
        sc = Scenario.model_validate_json(path.read_text())
        check_scenario(sc, materials)
        mass, years, tanks = path.stem.split("_")
        assert sc.spacecraft.mass_kg == int(mass[2:])
        assert sc.mission.lifetime_years == int(years[:-1])
        assert sc.design_space.tanks.max == int(tanks[:-5])
