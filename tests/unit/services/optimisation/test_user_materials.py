"""User materials (a deployment's file or database entries) reach every model of the tank
problem: the tank, the demise wall and the survivability wall take the table's Material, never
a built-in looked up by name."""

from dataclasses import replace

import pytest
from tank_fixtures import REFERENCE_SCENARIO

from models.materials import material_table
from services.optimisation.design import Design
from services.optimisation.problem import evaluate_design
from services.optimisation.scenario import Scenario
from services.optimisation.scenario_checks import check_scenario

BUILTIN = material_table()
#: Ti-6Al-4V's values under a name no built-in has: the models must give its results exactly.
TI_COPY = replace(BUILTIN["Ti-6Al-4V"], name="Titanium copy (user)",
                  source="test: Ti-6Al-4V renamed")
#: Al-6061-T6 melting 200 K lower: a thick tank of it must demise more.
LOW_MELT_AL = replace(BUILTIN["Al-6061-T6"], name="Low-melting Al (user)",
                      melting_temperature_k=667.0, source="test: Al-6061-T6, T_m - 200 K")
USER_TABLE = material_table([TI_COPY, LOW_MELT_AL])


def scenario(wall: str, tank_materials: list[str]) -> Scenario:
    data = {**REFERENCE_SCENARIO,
            "spacecraft": {**REFERENCE_SCENARIO["spacecraft"],
                           "wall": {"material": wall, "thickness_mm": 3, "type": "single"}},
            "design_space": {**REFERENCE_SCENARIO["design_space"], "materials": tank_materials}}
    return Scenario.model_validate(data)


def test_a_user_wall_and_tank_material_pass_the_checks_and_evaluate():
    sc = scenario(TI_COPY.name, [LOW_MELT_AL.name])
    check_scenario(sc, USER_TABLE)
    row = evaluate_design(sc, USER_TABLE, Design(LOW_MELT_AL.name, 1, 3.0, "sphere"))
    assert row["liquid_mass_fraction"] is not None and row["probability_of_no_penetration"] > 0


def test_a_user_wall_with_built_in_values_gives_the_built_in_result_exactly():
    design = Design("A316", 2, 1.0, "sphere")
    copy = evaluate_design(scenario(TI_COPY.name, ["A316"]), USER_TABLE, design)
    ti = evaluate_design(scenario("Ti-6Al-4V", ["A316"]), USER_TABLE, design)
    keys = ("liquid_mass_fraction", "probability_of_no_penetration", "impact_energy_j")
    assert [copy[k] for k in keys] == [ti[k] for k in keys]


def test_the_wall_material_changes_both_halves():
    # the wall is the bumper of the tanks' ballistic limit (its density and sound speed enter
    # the SRL equation and the ejecta cones), and in the demise half a titanium wall does not
    # detach (T_m 1943 K): the parent keeps its mass, so the break-up state and the tanks'
    # demise differ
    design = Design("A316", 1, 1.0, "sphere")
    ti = evaluate_design(scenario(TI_COPY.name, ["A316"]), USER_TABLE, design)
    al = evaluate_design(scenario("Al-6061-T6", ["A316"]), USER_TABLE, design)
    assert ti["probability_of_no_penetration"] != al["probability_of_no_penetration"]
    assert ti["liquid_mass_fraction"] != al["liquid_mass_fraction"]


def test_a_lower_melting_user_tank_material_demises_more():
    sc = scenario("Al-6061-T6", ["Al-6061-T6", LOW_MELT_AL.name])
    low = evaluate_design(sc, USER_TABLE, Design(LOW_MELT_AL.name, 1, 5.0, "sphere"))
    al = evaluate_design(sc, USER_TABLE, Design("Al-6061-T6", 1, 5.0, "sphere"))
    assert low["liquid_mass_fraction"] > al["liquid_mass_fraction"]
    assert low["tank_mass_kg"] == pytest.approx(al["tank_mass_kg"])  # same density


def test_the_built_in_table_does_not_know_a_user_material():
    from services.platform.errors import InputError

    with pytest.raises(InputError) as exc:
        check_scenario(scenario(TI_COPY.name, ["Al-6061-T6"]), BUILTIN)
    assert exc.value.errors[0][0] == ("spacecraft", "wall", "material")
