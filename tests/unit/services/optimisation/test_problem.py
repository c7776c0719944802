"""The tank design problem (MODELS.md section 6): scenario, genes, sizing, evaluation."""

import json
import math
import random

import pytest
from pydantic import ValidationError

import services.optimisation.problem as tp
from models.materials import material_table
from models.mission import cube_side_m
from models.tanks import tank_positions
from services.optimisation.design import (Design, decode, design_space, encode, parse_design,
                                          variable_bounds)
from services.optimisation.problem import combine, design_layout, evaluate_design, problem_context
from services.optimisation.scenario import Scenario, check_scenario, scenario_key
from services.platform.errors import InputError


def evaluate_demise(ctx, design):
    return tp.evaluate_demise(ctx, design, design_layout(ctx, design))


def evaluate_survivability(ctx, design):
    return tp.evaluate_survivability(ctx, design, design_layout(ctx, design))


def gene_space(scenario):
    """The optimiser's gene bounds: integer variables widened by 0.5 on each side."""
    lower, upper, integer = variable_bounds(scenario)
    return ([lo - 0.5 if i else lo for lo, i in zip(lower, integer)],
            [hi + 0.5 if i else hi for hi, i in zip(upper, integer)], integer)


def dominates(a, b):
    return a[0] >= b[0] and a[1] >= b[1] and tuple(a) != tuple(b)

#: The reference scenario of MODELS.md 6 (2000 kg, 10 years, at most 3 tanks).
ISSUE_SCENARIO = {
    "spacecraft": {"mass_kg": 2000, "density_kg_m3": 100,
                   "wall": {"material": "Al-6061-T6", "thickness_mm": 3, "type": "single"}},
    "orbit": {"altitude_km": 800, "inclination_deg": 98},
    "mission": {"lifetime_years": 10},
    "design_space": {"materials": ["Al-6061-T6", "Ti-6Al-4V", "A316"],
                     "tanks": {"min": 1, "max": 3}, "thickness_mm": {"min": 0.5, "max": 5},
                     "shapes": ["sphere", "cylinder"]},
    "optimiser": {"population": 80, "generations": 60, "crossover_probability": 0.9,
                  "mutation_probability": 0.05, "seed": 1},
}
EVALUATE_FIELDS = {"feasible", "liquid_mass_fraction", "probability_of_no_penetration",
                   "tank_mass_kg", "propellant_mass_kg", "mass_ratio", "max_pressure_mpa",
                   "impact_energy_j", "casualty_area_m2"}
#: A dense small spacecraft (2000 kg at 2000 kg/m^3: a 1 m cube) where only one tank fits.
DENSE = {"spacecraft": {"density_kg_m3": 2000}}


@pytest.fixture(scope="module")
def materials():
    return material_table()


@pytest.fixture(scope="module")
def scenario():
    return Scenario.model_validate(ISSUE_SCENARIO)


@pytest.fixture(scope="module")
def ctx(scenario, materials):
    return problem_context(scenario, materials)


def _with(base: dict, **blocks) -> Scenario:
    data = json.loads(json.dumps(base))
    for name, value in blocks.items():
        data.setdefault(name, {}).update(value)
    return Scenario.model_validate(data)


# ------------------------------------------------------------------------------------------
# scenario


def test_issue_example_scenario_is_the_default_scenario(scenario):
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
        _with({}, design_space={block: field})
    assert exc.value.errors()[0]["loc"] == ("design_space", block)


@pytest.mark.parametrize("population", [2, 0, 10])
def test_population_below_4_or_not_a_multiple_of_4_is_refused(population):
    # DEAP's selTournamentDCD(pop, len(pop)) needs len(pop) % 4 == 0
    with pytest.raises(ValidationError) as exc:
        _with({}, optimiser={"population": population})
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
        _with({}, **blocks)
    assert exc.value.errors()[0]["loc"] == loc


def test_reference_scenario_passes_the_semantic_checks(scenario, materials):
    check_scenario(scenario, materials)


def test_unknown_material_is_named_by_its_index(materials):
    sc = _with({}, design_space={"materials": ["Al-6061-T6", "Unobtainium"]})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert exc.value.errors[0][0] == ("design_space", "materials", 1)


def test_unknown_wall_material_is_named(materials):
    sc = _with({}, spacecraft={"wall": {"material": "Balsa"}})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert ("spacecraft", "wall", "material") in [loc for loc, _ in exc.value.errors]


def test_tanks_that_cannot_fit_at_any_thickness_are_refused(materials):
    # a 1 m cube: one tank fits, two to six never do, even at the minimum thickness
    sc = _with(DENSE, design_space={"tanks": {"min": 2, "max": 6}})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert exc.value.errors[0][0] == ("design_space", "tanks")
    check_scenario(_with(DENSE, design_space={"tanks": {"min": 1, "max": 6}}), materials)


def test_breakup_above_the_initial_altitude_is_refused(materials):
    sc = _with({}, reentry={"breakup_altitude_km": 130})
    with pytest.raises(InputError) as exc:
        check_scenario(sc, materials)
    assert exc.value.errors[0][0] == ("reentry", "breakup_altitude_km")


def test_scenario_key_ignores_the_optimiser_and_the_design_space(scenario, materials):
    key = scenario_key(scenario, materials)
    assert key == scenario_key(_with(ISSUE_SCENARIO, optimiser={"seed": 7, "population": 40}),
                               materials)
    assert key == scenario_key(_with(ISSUE_SCENARIO, design_space={"tanks": {"min": 1, "max": 6}}),
                               materials)
    assert key != scenario_key(_with(ISSUE_SCENARIO, orbit={"altitude_km": 700}), materials)
    assert key != scenario_key(_with(ISSUE_SCENARIO, constraints={"max_mass_ratio": 0.2}),
                               materials)
    assert len(key) == 64 and key == scenario_key(Scenario(), materials)


# ------------------------------------------------------------------------------------------
# genes


def test_variable_bounds_are_the_first_and_last_choice_of_each_variable(scenario):
    assert variable_bounds(scenario) == ([0.0, 1.0, 0.5, 0.0], [2.0, 3.0, 5.0, 1.0],
                                         [True, True, False, True])


def test_gene_bounds_widen_integer_genes_by_half_a_step(scenario):
    # MODELS.md 6.5: integer variables real-coded, bounds widened by 0.5 on each side
    from services.optimisation.optimiser import Bounds

    bounds = Bounds(*variable_bounds(scenario))
    lower, upper, integer = bounds.gene_lower, bounds.gene_upper, bounds.is_integer
    assert lower == [-0.5, 0.5, 0.5, -0.5]
    assert upper == [2.5, 3.5, 5.0, 1.5]
    assert integer == [True, True, False, True]


def test_decode_rounds_integer_genes(scenario):
    assert decode(scenario, [0.49, 1.5, 2.0, 0.5]) == Design("Al-6061-T6", 2, 2.0, "cylinder")
    assert decode(scenario, [1.51, 2.49, 2.0, 0.49]) == Design("A316", 2, 2.0, "sphere")


def test_decode_clamps_every_gene_to_its_bounds(scenario):
    lower, upper, _ = gene_space(scenario)
    assert decode(scenario, lower) == Design("Al-6061-T6", 1, 0.5, "sphere")
    assert decode(scenario, upper) == Design("A316", 3, 5.0, "cylinder")
    assert decode(scenario, [-9, -9, -9, -9]) == Design("Al-6061-T6", 1, 0.5, "sphere")
    assert decode(scenario, [9, 9, 9, 9]) == Design("A316", 3, 5.0, "cylinder")


def test_each_choice_gets_an_equal_share_of_the_widened_gene_range(scenario):
    lower, upper, _ = gene_space(scenario)
    counts = {}
    n = 3000
    for i in range(n):
        g = lower[1] + (upper[1] - lower[1]) * (i + 0.5) / n
        k = decode(scenario, [0, g, 1, 0]).tanks
        counts[k] = counts.get(k, 0) + 1
    assert counts == {1: 1000, 2: 1000, 3: 1000}


def test_decode_refuses_non_finite_genes(scenario):
    with pytest.raises(ValueError):
        decode(scenario, [0, 1, math.nan, 0])


def test_encode_decode_round_trip(scenario):
    for d in design_space(scenario, 3):
        assert decode(scenario, encode(scenario, d)) == d


def test_equal_decoded_designs_share_a_key(scenario):
    a = decode(scenario, [0, 1, 1.5, 0])
    b = decode(scenario, [0.2, 1.3, 1.5 + 1e-12, -0.4])
    assert a == b and a.key() == b.key() and hash(a) == hash(b)
    assert a.to_dict() == {"material": "Al-6061-T6", "tanks": 1, "thickness_mm": 1.5,
                           "shape": "sphere"}
    assert parse_design(a.to_dict()) == a


def test_a_design_reads_back_from_its_key_exactly(scenario):
    rng = random.Random(11)
    lower, upper, _ = gene_space(scenario)
    for _ in range(2000):
        d = decode(scenario, [rng.uniform(a, b) for a, b in zip(lower, upper)])
        back = Design.from_key(d.key())
        assert back == d and back.thickness_mm == d.thickness_mm and back.key() == d.key()
    odd = Design("Al|Li 2195", 3, 0.1 + 0.2, "cylinder")  # a user material named with a bar
    assert Design.from_key(odd.key()) == odd


def test_design_space_is_the_full_grid(scenario):
    designs = design_space(scenario, 5)
    assert len(designs) == 3 * 2 * 3 * 5
    assert len({d.key() for d in designs}) == len(designs)
    assert {d.thickness_mm for d in designs} == {0.5, 1.625, 2.75, 3.875, 5.0}


# ------------------------------------------------------------------------------------------
# sizing and placement


@pytest.mark.parametrize("mass_kg, side_m", [(500, 1.7), (1000, 2.15), (2000, 2.7), (4000, 3.4)])
def test_cube_sides_of_the_spacecraft_classes(mass_kg, side_m, materials):
    # MODELS.md 6.1: L = (m_s / 100 kg/m^3)^(1/3): 1.7, 2.15, 2.7, 3.4 m (rounded there)
    sc = Scenario.model_validate({"spacecraft": {"mass_kg": mass_kg}})
    ctx = problem_context(sc, materials)
    assert ctx.side_m == pytest.approx(side_m, rel=0.01)
    assert ctx.side_m == pytest.approx(cube_side_m(mass_kg, 100.0), rel=1e-12)
    assert ctx.cross_section_m2 == pytest.approx(ctx.side_m ** 2)


@pytest.mark.parametrize("shape", ["sphere", "cylinder"])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_tank_radius_holds_the_volume_share(ctx, shape, n):
    # MODELS.md 6.3: the volume split equally; cylinder inner height = inner diameter
    s = design_layout(ctx, Design("Al-6061-T6", n, 1.2, shape))
    r_i = s.inner_radius_m
    inner = 4 / 3 * math.pi * r_i ** 3 if shape == "sphere" else math.pi * r_i ** 2 * 2 * r_i
    assert n * inner == pytest.approx(ctx.tank_volume_m3, rel=1e-12)
    assert s.outer_radius_m - r_i == pytest.approx(1.2e-3)
    assert s.length_m == (2 * s.outer_radius_m if shape == "cylinder" else 0.0)


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_tank_centres_form_a_regular_polygon_of_side_2_r_k2(n):
    # MODELS.md 6.3: polygon side l = 2 r_t K2, K2 = 1.2, centred, first vertex on +x
    r = 0.3
    p = tank_positions(n, r)
    sides = [math.dist(p[k], p[(k + 1) % n]) for k in range(n)]
    assert sides[0] == pytest.approx(2 * r * 1.2)
    assert max(sides) == pytest.approx(min(sides))
    assert p.mean(axis=0) == pytest.approx([0, 0, 0], abs=1e-12)
    assert p[0][1] == 0 and p[0][0] > 0 and not p[:, 2].any()


def test_one_tank_sits_at_the_centre_and_other_planes_rotate_the_layout():
    assert not tank_positions(1, 0.4).any()
    p = tank_positions(3, 0.3, plane="yz")
    assert not p[:, 0].any() and p[0][1] > 0


def test_placement_agrees_with_the_survivability_analysis(ctx, materials):
    # default plane and K2: the same PNP as the survivability analysis of the same layout
    from services.analyses.survivability import run_survivability
    from services.analyses.survivability_schema import ComponentSpec, SurvivabilityRequest
    from services.optimisation.scenario import survivability_request

    for d in (Design("Ti-6Al-4V", 3, 2.0, "cylinder"), Design("A316", 2, 1.0, "sphere")):
        s = design_layout(ctx, d)
        base = survivability_request(ctx.scenario).model_dump()
        comps = [ComponentSpec(id=str(k), shape=d.shape, position_m=list(p),
                               material=d.material, thickness_mm=d.thickness_mm,
                               radius_m=s.outer_radius_m, length_m=s.length_m or None,
                               axis=s.axis or (0.0, 0.0, 1.0)).model_dump()
                 for k, p in enumerate(s.positions_m)]
        options = ctx.scenario.survivability.model_dump()  # the problem's circle method
        request = base | {"components": comps, "options": options}
        ref = run_survivability(SurvivabilityRequest.model_validate(request), materials)
        assert evaluate_survivability(ctx, d)["probability_of_no_penetration"] == \
            pytest.approx(ref["probability_of_no_penetration"], rel=1e-9)


def test_cylinder_pressure_is_the_hoop_stress_formula(ctx, materials):
    # MODELS.md 6.4: cylinder p_max = sigma_u t / (r_i SF), SF = 1.5
    d = Design("Al-6061-T6", 2, 3.0, "cylinder")
    s = design_layout(ctx, d)
    assert s.max_pressure_mpa == pytest.approx(310.0 * 3e-3 / (s.inner_radius_m * 1.5), rel=1e-12)


def test_sphere_pressure_is_twice_the_cylinder_formula(ctx):
    # MODELS.md 6.4: sphere p_max = 2 sigma_u t / (r_i SF), Ti-6Al-4V sigma_u = 950 MPa
    s = design_layout(ctx, Design("Ti-6Al-4V", 1, 2.0, "sphere"))
    assert s.max_pressure_mpa == pytest.approx(2 * 950.0 * 2e-3 / (s.inner_radius_m * 1.5),
                                               rel=1e-12)


def test_safety_factor_is_a_setting(materials):
    a = problem_context(Scenario(), materials)
    b = problem_context(_with({}, sizing={"safety_factor": 3.0}), materials)
    d = Design("A316", 1, 2.0, "sphere")
    assert design_layout(b, d).max_pressure_mpa == pytest.approx(design_layout(a, d).max_pressure_mpa / 2)


def test_typical_design_has_a_mass_ratio_of_10_to_20_percent(ctx):
    # MODELS.md 6.4: tank mass / propellant mass typically 10-20 %, storage pressure 2-4 MPa
    r = evaluate_design(ctx.scenario, ctx.materials, Design("Al-6061-T6", 2, 3.0, "cylinder"))
    assert 0.10 <= r["mass_ratio"] <= 0.20
    assert 2.0 <= r["max_pressure_mpa"] <= 4.0
    assert r["mass_ratio"] == pytest.approx(r["tank_mass_kg"] / r["propellant_mass_kg"])


def test_high_pressure_design_has_a_mass_ratio_up_to_about_50_percent(ctx):
    # MODELS.md 6.4: "up to 50 % for high pressures"
    s = design_layout(ctx, Design("A316", 1, 5.0, "sphere"))
    assert 0.3 < s.mass_ratio <= 0.5 and s.max_pressure_mpa > 8


def test_tank_mass_is_the_demise_models_mass_times_n(ctx):
    d = Design("Ti-6Al-4V", 3, 1.0, "cylinder")
    s = design_layout(ctx, d)
    from models.demise.tanks import tank_design_demise
    r = tank_design_demise(2000, ctx.materials[d.material], d.shape, s.outer_radius_m,
                           s.thickness_m, d.tanks)
    assert s.tank_mass_kg == pytest.approx(3 * r.tank_mass_kg, rel=1e-12)


def test_propellant_comes_from_the_mission_budget(ctx):
    from models.mission import mission_budget
    b = mission_budget(2000, ctx.side_m ** 2, 800, 10)
    assert ctx.propellant_mass_kg == b.propellant_mass_kg
    assert ctx.tank_volume_m3 == pytest.approx(1.4 * b.propellant_mass_kg / 1020)


# ------------------------------------------------------------------------------------------
# evaluation


def test_evaluate_returns_the_issue_fields_the_variables_and_the_fitness(ctx):
    d = Design("A316", 2, 1.5, "cylinder")
    r = evaluate_design(ctx.scenario, ctx.materials, d)
    assert set(r) == EVALUATE_FIELDS | {"material", "tanks", "thickness_mm", "shape",
                                        "objectives", "constraint_violation"}
    assert r["feasible"] is True and r["constraint_violation"] == 0.0
    # LMF is ranked on the 1e-3 grid of the demise model's convergence (MODELS.md 3.9)
    assert r["objectives"] == [round(r["liquid_mass_fraction"] / 1e-3) * 1e-3,
                               r["probability_of_no_penetration"]]
    assert 0 <= r["liquid_mass_fraction"] <= 1 and r["probability_of_no_penetration"] <= 1
    json.dumps(r, allow_nan=False)


def test_combine_of_the_halves_equals_evaluate_design(ctx):
    for d in (Design("Al-6061-T6", 1, 0.8, "sphere"), Design("Ti-6Al-4V", 3, 4.0, "cylinder")):
        dem = json.loads(json.dumps(evaluate_demise(ctx, d)))  # as through a queue
        sur = json.loads(json.dumps(evaluate_survivability(ctx, d)))
        assert combine(ctx, d, dem, sur) == evaluate_design(ctx.scenario, ctx.materials, d)


def test_infeasible_layout_is_reported_and_never_evaluated(materials, monkeypatch):
    sc = _with(DENSE)
    ctx = problem_context(sc, materials)
    d = Design("A316", 3, 1.0, "sphere")

    def boom(*a, **k):
        raise AssertionError("a model ran on an infeasible design")

    monkeypatch.setattr(tp, "tank_design_demise", boom)
    monkeypatch.setattr(tp, "component_penetration", boom)
    dem, sur = evaluate_demise(ctx, d), evaluate_survivability(ctx, d)
    assert dem["feasible"] is False and sur["feasible"] is False
    r = combine(ctx, d, dem, sur)
    assert r["feasible"] is False and r["constraint_violation"] > 0
    assert r["liquid_mass_fraction"] is None and r["probability_of_no_penetration"] is None
    assert r["objectives"] == [0.0, 0.0]
    assert r["tank_mass_kg"] > 0 and r["max_pressure_mpa"] > 0  # geometry is still reported


def test_a_worse_protrusion_has_a_larger_violation(materials):
    ctx = problem_context(_with(DENSE, design_space={"tanks": {"min": 1, "max": 6}}), materials)
    cv = [design_layout(ctx, Design("Al-6061-T6", n, 1.0, "sphere")).layout_violation
          for n in (1, 3, 6)]
    assert cv[0] == 0.0 < cv[1] < cv[2]


def test_thicker_walls_demise_less_survive_more_and_weigh_more(ctx):
    rows = [evaluate_design(ctx.scenario, ctx.materials, Design("Al-6061-T6", 1, t, "sphere"))
            for t in (0.5, 2.0, 5.0)]
    lmf = [r["liquid_mass_fraction"] for r in rows]
    pnp = [r["probability_of_no_penetration"] for r in rows]
    mass = [r["tank_mass_kg"] for r in rows]
    assert lmf[0] > lmf[1] > lmf[2]
    assert pnp[0] < pnp[1] < pnp[2]
    assert mass[0] < mass[1] < mass[2]


def test_aluminium_demises_more_than_titanium_and_steel(ctx):
    lmf = {m: evaluate_design(ctx.scenario, ctx.materials,
                              Design(m, 2, 1.5, "sphere"))["liquid_mass_fraction"]
           for m in ("Al-6061-T6", "Ti-6Al-4V", "A316")}
    assert lmf["Al-6061-T6"] > 0.9
    assert lmf["Al-6061-T6"] > lmf["A316"] and lmf["Al-6061-T6"] > lmf["Ti-6Al-4V"]


def test_surviving_tanks_report_impact_energy_and_casualty_area(ctx):
    r = evaluate_design(ctx.scenario, ctx.materials, Design("Ti-6Al-4V", 2, 2.0, "sphere"))
    assert r["liquid_mass_fraction"] == 0.0
    assert r["impact_energy_j"] > 15 and r["casualty_area_m2"] > 0


def test_a_harmless_remnant_is_at_most_the_harm_threshold(ctx):
    d = evaluate_demise(ctx, Design("Al-6061-T6", 3, 0.5, "sphere"))
    if d["end"] == "harmless":
        assert d["impact_energy_j"] <= 15.0
    assert d["casualty_area_m2"] == 0.0


def test_constraint_violation_grows_with_the_violation(materials):
    sc = _with({}, constraints={"max_mass_ratio": 0.15})
    ctx = problem_context(sc, materials)
    rows = [evaluate_design(sc, materials, Design("A316", 1, t, "sphere")) for t in (1, 3, 5)]
    cv = [r["constraint_violation"] for r in rows]
    assert rows[0]["feasible"] and cv[0] == 0.0
    assert 0.0 < cv[1] < cv[2]
    assert cv[2] == pytest.approx(rows[2]["mass_ratio"] / 0.15 - 1)
    assert not rows[2]["feasible"]
    assert ctx.key != problem_context(Scenario(), materials).key


def test_pressure_and_impact_energy_constraints(materials):
    sc = _with({}, constraints={"min_pressure_mpa": 2.0, "max_impact_energy_j": 15.0})
    thin_al = evaluate_design(sc, materials, Design("Al-6061-T6", 1, 0.5, "sphere"))
    assert thin_al["max_pressure_mpa"] < 2.0
    assert thin_al["constraint_violation"] == pytest.approx(1 - thin_al["max_pressure_mpa"] / 2.0)
    ti = evaluate_design(sc, materials, Design("Ti-6Al-4V", 1, 2.0, "sphere"))
    assert ti["max_pressure_mpa"] > 2.0
    assert ti["constraint_violation"] == pytest.approx(ti["impact_energy_j"] / 15.0 - 1)
    assert not ti["feasible"]


def test_unknown_design_material_names_the_field(scenario, materials):
    with pytest.raises(InputError) as exc:
        evaluate_design(scenario, materials, Design("Wood", 1, 1.0, "sphere"))
    assert exc.value.errors[0][0] == ("design", "material")


def test_context_is_cached_per_scenario(scenario, materials):
    assert problem_context(scenario, materials) is problem_context(Scenario(), materials)
    other = problem_context(_with({}, optimiser={"seed": 5}), materials)
    assert other is problem_context(scenario, materials)  # the optimiser block does not count


# ------------------------------------------------------------------------------------------
# examples

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[4] / "examples" / "optimisation"


def test_reference_example_is_the_issue_scenario():
    assert json.loads((EXAMPLES / "reference.json").read_text()) == ISSUE_SCENARIO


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


def test_objectives_are_exact_when_the_resolution_is_zero():
    from services.optimisation.problem import Design, Scenario, evaluate_design

    scenario = Scenario.model_validate({"objectives": {"lmf_resolution": 0}})
    r = evaluate_design(scenario, None, Design("A316", 2, 1.5, "cylinder"))
    assert r["objectives"] == [r["liquid_mass_fraction"], r["probability_of_no_penetration"]]


def test_fully_melting_tanks_rank_equal_in_lmf_so_the_thicker_one_dominates():
    # Thin aluminium tanks all melt to a remnant of grams: their exact LMF differ by ~1e-6,
    # below the model's 1e-3 convergence; ranked on that grid the thicker, safer one dominates.
    scenario = Scenario()
    thin, thick = (evaluate_design(scenario, None, Design("Al-6061-T6", 3, t, "sphere"))
                   for t in (0.6, 1.5))
    assert thin["liquid_mass_fraction"] > 0.999 and thick["liquid_mass_fraction"] > 0.999
    assert thin["objectives"][0] == thick["objectives"][0]
    assert dominates(thick["objectives"], thin["objectives"])
