"""No reported probability, index or fraction leaves [0, 1] (issue 10, MODELS.md 4.5): a
property test over the whole reference design space and over random scenarios."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tank_fixtures import REFERENCE_SCENARIO

from models.materials import material_table
from services.optimisation.design import Design
from services.optimisation.problem import design_layout, evaluate_design, evaluate_survivability, problem_context
from services.optimisation.scenario import Scenario
from services.optimisation.scenario_checks import check_scenario

MATERIALS = material_table()
REFERENCE = Scenario.model_validate(REFERENCE_SCENARIO)
SPACE = REFERENCE.design_space


def designs(space=SPACE):
    return st.builds(Design, st.sampled_from(space.materials),
                     st.integers(space.tanks.min, space.tanks.max),
                     st.floats(space.thickness_mm.min, space.thickness_mm.max),
                     st.sampled_from(space.shapes))


def _unit(value, what):
    assert value is not None and math.isfinite(value) and 0.0 <= value <= 1.0, f"{what} = {value}"


def check_record(ctx, design):
    row = evaluate_design(ctx.scenario, ctx.materials, design)
    if row["liquid_mass_fraction"] is None:  # the layout does not fit: nothing is reported
        assert row["feasible"] is False and row["probability_of_no_penetration"] is None
        return
    _unit(row["liquid_mass_fraction"], "LMF")
    _unit(row["probability_of_no_penetration"], "PNP")
    half = evaluate_survivability(ctx, design, design_layout(ctx, design))
    for p in half["penetration_probability"]:
        _unit(p, "P_p,k")
    for name, values in half["by_population"].items():
        for p in values:
            _unit(p, f"P_p,k ({name})")
    for value in row["objectives"]:
        _unit(value, "objective")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs())
def test_every_reference_design_reports_probabilities(design):
    check_record(problem_context(REFERENCE, MATERIALS), design)


@st.composite
def scenarios(draw):
    doc = {
        "spacecraft": {"mass_kg": draw(st.sampled_from([500.0, 1000.0, 2000.0, 4000.0]))},
        "orbit": {"altitude_km": draw(st.floats(600, 900)),
                  "inclination_deg": draw(st.floats(0, 180))},
        "mission": {"lifetime_years": draw(st.floats(0.5, 25))},
        "design_space": {"tanks": {"min": 1, "max": 6}},
        "environment": {"year": draw(st.floats(1995, 2030))},
        "survivability": {"formulation": draw(st.sampled_from(["poisson", "trisolini2018"])),
                          "pnp": draw(st.sampled_from(["product", "paper_sum"]))},
    }
    return Scenario.model_validate(doc)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios(), st.data())
def test_random_scenarios_report_probabilities(scenario, data):
    check_scenario(scenario, MATERIALS)
    ctx = problem_context(scenario, MATERIALS)
    for _ in range(3):
        check_record(ctx, data.draw(designs(scenario.design_space)))
