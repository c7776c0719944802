"""The spacecraft design space (issue 24): validation against the document, decoding, each
constraint kind binding, the search and a reproducible local run whose exported documents
re-analyse to the same scores."""

from __future__ import annotations

import copy
import csv
import io
import json

import pytest
from pydantic import ValidationError

from models.materials import material_table
from services.optimisation.spacecraft_design import evaluate, search, space
from services.optimisation.spacecraft_design.local import run_local, search_of
from services.optimisation.spacecraft_design.results import front_csv, front_document
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.platform.errors import InputError
from spacecraft_fixtures import example, request_of

MATERIALS = material_table()


def checked(data: dict) -> space.DesignSpace:
    return space.design_space(request_of(data), MATERIALS)


def test_the_papers_28_variables_are_12_discrete_and_16_continuous():
    ds = checked(example())
    assert ds.counts == {"discrete": 12, "continuous": 16}
    lower, upper, integer = ds.bounds()
    assert len(lower) == 28
    assert lower[:5] == [0.0, 1.0, 0.0, 0.5, -0.9] and upper[:5] == [2.0, 3.0, 1.0, 5.0, 0.9]


@pytest.mark.parametrize("variable, says", [
    ({"path": "components[nope].material", "choices": ["A316"]}, "no component 'nope'"),
    ({"path": "components[tank1].colour", "choices": ["A316"]}, "not a variable path"),
    ({"path": "components[tank1].material", "choices": ["A316", "Unobtainium"]},
     "'Unobtainium' is not in the material table"),
    ({"path": "components[tank1].shape", "choices": ["box"]}, "not a tank shape"),
    ({"path": "components[tank1].thickness_mm", "min": 0.5, "max": 600}, "outside the schema"),
    ({"path": "components[tank1].position_m", "min": [0, 0, 0]}, "needs max"),
    ({"path": "components[tank1].quantity", "min": 3, "max": 2, "spacing_m": [0, 0, 1]},
     "min exceeds max"),
    ({"path": "components[tank1].quantity", "min": 1, "max": 2}, "needs spacing_m"),
    ({"path": "components[tank1].thickness_mm", "min": 0.5}, "needs max"),
    ({"path": "components[tank1].mass_kg", "min": 1, "max": 2}, "a tank component has no mass_kg"),
    ({"path": "components[tank1].volume_m3", "min": 0, "max": 0.1}, "outside the schema's bounds (0"),
])
def test_a_bad_variable_is_refused_naming_it(variable, says):
    data = example()
    data["variables"] = [data["variables"][5], variable]  # tank2.material, then the bad one
    with pytest.raises(InputError) as exc:
        checked(data)
    (loc, message), = exc.value.errors
    assert loc == ("variables", 1, "path")
    assert message.startswith(variable["path"]) and says in message


def test_a_position_box_outside_the_schema_is_refused_by_the_schema():
    data = example()
    data["variables"][4]["max"] = [1, 1, 200]
    with pytest.raises(ValidationError) as exc:
        request_of(data)
    assert any(e["loc"][:3] == ("variables", 4, "max") for e in exc.value.errors())


def test_decoding_is_canonical_and_places_the_copies():
    ds = checked(example())
    genes = [0.0, 1.0, 0.0, 3.0, 0.0, 0.0, 0.0] * 4
    genes[0:7] = [1.4, 2.6, 0.7, 2.1234567891234, 0.25, -0.1, 0.3]  # Ti, 3 copies, cylinder
    doc = space.decode(ds, genes)
    tank = doc["spacecraft"]["components"][0]
    assert (tank["material"], tank["quantity"], tank["shape"]) == ("Ti-6Al-4V", 3, "cylinder")
    assert tank["wall"]["thickness_mm"] == 2.123456789
    assert tank["positions_m"] == [[0.25, -0.1, -0.3], [0.25, -0.1, 0.3], [0.25, -0.1, 0.9]]
    assert tank["position_m"] is None
    # genes past the bounds clamp; the same design has the same key whatever the genes
    again = list(genes)
    again[0], again[4] = 0.6, 0.25
    assert space.document_key(space.decode(ds, again)) == space.document_key(doc)
    assert space.document_key(space.decode(ds, [*genes[:3], 2.2, *genes[4:]])) \
        != space.document_key(doc)
    design = space.Design(space.values_of(ds, genes))
    assert space.variable_values(ds, design)["components[tank1].position_m"] == [0.25, -0.1, 0.3]
    assert space.document_of(ds, design.values) == doc
    assert design.key() == space.Design(space.values_of(ds, again)).key()


def _small(constraints: list[dict], **tank) -> tuple[SpacecraftOptimisation, dict]:
    """One sphere tank at the centre, its document modified by ``tank``."""
    data = example(constraints=constraints)
    comps = data["document"]["spacecraft"]["components"]
    comps[0].update(**({"position_m": [0, 0, 0]} | tank))
    data["document"]["spacecraft"]["components"] = comps[:1]
    data["document"]["reentry"]["lmf_component_ids"] = ["tank1"]
    data["variables"] = data["variables"][:5]
    request = request_of(data)
    return request, space.decode(space.design_space(request, MATERIALS),
                                 [0, 1, 0, tank.get("wall", {"thickness_mm": 3})["thickness_mm"],
                                  *(tank.get("position_m") or [0, 0, 0])])


def test_mass_limit_binds():
    request, doc = _small([{"type": "mass", "max_kg": 5, "component_kind": "tank"}])
    check = evaluate.check_design(request, doc, MATERIALS)
    mass = check["mass_by_kind_kg"]["tank"]
    # a sphere of 0.0692 m^3 inside (r_i 0.2548 m), 3 mm of Al: 4 pi r^2 t rho, about 6.7 kg
    assert mass == pytest.approx(4 * 3.14159 * 0.2563 ** 2 * 3e-3 * 2700, rel=0.01)
    assert check["violations"]["mass:tank"] == pytest.approx(mass / 5 - 1)
    loose, doc = _small([{"type": "mass", "max_kg": 100}])
    assert evaluate.check_design(loose, doc, MATERIALS)["violations"]["mass"] == 0.0


def test_centre_of_mass_box_binds():
    box = [{"type": "centre_of_mass", "min_m": [-0.001] * 3, "max_m": [0.001] * 3}]
    request, centred = _small(box)
    assert evaluate.check_design(request, centred, MATERIALS)["violations"]["centre_of_mass"] == 0
    request, moved = _small(box, position_m=[0.8, 0, 0])
    check = evaluate.check_design(request, moved, MATERIALS)
    x = check["centre_of_mass_m"][0]
    assert x == pytest.approx(0.8 * 6.71 / 2000, rel=0.02)  # the tank's moment over the total
    side = request.document.spacecraft.structure.size_m[0]
    assert check["violations"]["centre_of_mass"] == pytest.approx((x - 0.001) / side)


def test_placement_out_of_the_structure_is_a_violation_and_runs_no_model():
    request, doc = _small([], position_m=[0.9, 0.9, 0.7])
    doc["spacecraft"]["components"][0]["positions_m"] = [[1.3, 0, 0]]
    row = evaluate.evaluate_design(request, doc, MATERIALS)
    assert not row["feasible"] and row["objectives"] == [None, None]
    assert row["violations"] == {"placement": 1.0}
    assert row["demise"] is None and "beyond the structure" in row["check"]["errors"][0]


def test_the_placement_violation_grows_with_the_copies_out_of_place():
    # the search is led back inside: two copies of a tank through the wall violate more than
    # one (each copy's error counts, not the component once)
    request = request_of(example())
    doc = json.loads(json.dumps(example()["document"]))
    tank = doc["spacecraft"]["components"][0]
    del tank["position_m"]
    tank["quantity"] = 3
    inside = [[-0.6, -0.6, -0.6], [-0.6, -0.6, 0.0], [-0.6, -0.6, 0.6]]
    violation = []
    for out in (1, 2, 3):
        tank["positions_m"] = [[1.6, y, z] if k < out else [x, y, z]
                               for k, (x, y, z) in enumerate(inside)]
        check = evaluate.check_design(request, doc, MATERIALS)
        assert not check["ok"]
        violation.append(check["violations"]["placement"])
    assert 0 < violation[0] < violation[1] < violation[2] <= 1


def test_tank_pressure_at_yield_binds_where_the_ultimate_rule_accepts():
    # Al-6061-T6 sphere, r_i ~ 0.2548 m, 2 MPa x 1.5: ultimate (310) 1.23 mm, yield (276) 1.39 mm
    request, doc = _small([{"type": "tank_pressure"}], wall={"thickness_mm": 1.3})
    check = evaluate.check_design(request, doc, MATERIALS)
    assert check["ok"]
    t_min = 1.5 * 2.0 * (0.2548 + 0.0013 - 0.0013) / (2 * 276)
    assert check["violations"]["tank_pressure:tank1"] == pytest.approx(1 - 1.3e-3 / t_min,
                                                                        abs=2e-3)
    request, thick = _small([{"type": "tank_pressure"}], wall={"thickness_mm": 1.5})
    assert evaluate.check_design(request, thick, MATERIALS)["violations"][
        "tank_pressure:tank1"] == 0.0
    request, thin = _small([{"type": "tank_pressure"}], wall={"thickness_mm": 1.0})
    assert evaluate.check_design(request, thin, MATERIALS)["violations"] == {"refused": 1.0}


def test_casualty_constraints_bind():
    request = request_of(example(constraints=[{"type": "casualty_expectation", "max": 1e-4},
                                              {"type": "harmful_fragments", "max": 2}]))
    out = evaluate.casualty_violations(request, {"casualty_expectation": 3e-4,
                                                 "harmful_copies": 5})
    assert out == {"casualty_expectation": pytest.approx(2.0),
                   "harmful_fragments": pytest.approx(1.5)}
    assert set(evaluate.casualty_violations(request, {"casualty_expectation": 1e-5,
                                                      "harmful_copies": 2}).values()) == {0.0}


def test_hypervolume_in_the_unit_square_and_cube():
    assert search.hypervolume([(0.5, 0.5, 0.0), (1.0, 0.2, 0.0), (0.9, 0.9, 1.0)]) \
        == pytest.approx(0.25 + 0.5 * 0.2)
    cube = search.hypervolume([(0.5, 0.5, 0.5, 0.0), (1.0, 1.0, 0.2, 0.0)])
    assert cube == pytest.approx(0.2 + 0.25 * 0.3)


def test_three_objectives_use_nsga3_reproducibly():
    data = example(objectives=["casualty_expectation", "probability_of_no_penetration",
                               "total_mass_kg"], optimiser={"population": 12, "generations": 3})
    request = request_of(data)
    algo = search_of(request, checked(data))
    assert algo.reference_points.shape == (91, 3)
    genes, state = algo.first()

    def scores(gs):  # a synthetic trade-off: the first three genes' shares, one infeasible
        return [(g[3] / 5, 1 - g[3] / 5, (g[4] + 0.9) / 1.8, 0.0 if g[1] < 2.5 else 0.3)
                for g in gs]

    a = algo.next(genes, scores(genes), [], [], state)
    b = algo.next(genes, scores(genes), [], [], state)
    assert a.offspring == b.offspring and a.population == b.population
    assert len(a.offspring) == 12 and a.offspring != genes
    chosen = algo.final(a.population, a.fitness, a.offspring, scores(a.offspring))
    assert len(set(chosen)) == 12


@pytest.fixture(scope="module")
def small_run():
    data = example(optimiser={"population": 4, "generations": 2, "seed": 7})
    return data, run_local(request_of(data), MATERIALS, 1)


def test_a_local_run_is_reproducible_from_its_seed_whatever_the_processes(small_run):
    data, first = small_run
    second = run_local(request_of(copy.deepcopy(data)), MATERIALS, 2)
    assert first["front"] and first["evaluations"] + first["cache_hits"] == 8
    assert [r["design_key"] for r in first["front"]] == [r["design_key"] for r in second["front"]]
    assert [r["objectives"] for r in first["front"]] == [r["objectives"] for r in second["front"]]
    assert first["hypervolume"] == second["hypervolume"] > 0


def test_a_front_design_exported_and_re_analysed_scores_the_same(small_run):
    data, result = small_run
    request = request_of(data)
    for k, row in enumerate(result["front"]):
        exported = json.loads(json.dumps(front_document(row, k, "a test")))
        assert exported["spacecraft"]["components"][0]["material"] == \
            row["variables"]["components[tank1].material"]
        again = evaluate.evaluate_design(request, exported, MATERIALS)
        assert again["objectives"] == pytest.approx(row["objectives"], rel=1e-12)
        assert again["constraint_violation"] == row["constraint_violation"] == 0.0


def test_a_front_design_scores_what_the_services_own_analyses_give_its_document(small_run):
    # The search scores a design from one re-entry simulation and the components' half of
    # the survivability analysis, on the expansion its check made; the analyses a user runs
    # on the exported document (casualty, survivability) must give the same figures, and the
    # front row the step-halving check the re-entry analysis reports.
    from services.analyses.reentry.run import run_reentry
    from services.analyses.survivability.run import run_survivability
    from services.spacecraft.checks import reentry_inputs, survivability_inputs

    _, result = small_run
    for k, row in enumerate(result["front"]):
        exported = json.loads(json.dumps(front_document(row, k, "a test")))
        _, config = reentry_inputs(exported, MATERIALS, casualty=True)
        reentry = run_reentry(config, MATERIALS)
        risk = reentry["casualty_risk"]
        assert row["demise"]["casualty_expectation"] == pytest.approx(
            risk["casualty_expectation"], rel=1e-12, abs=1e-300)
        assert row["demise"]["liquid_mass_fraction"] == pytest.approx(
            reentry["liquid_mass_fraction"], rel=1e-12)
        assert row["demise"]["harmful_copies"] == risk["outcomes"]["lands_harmful"]
        assert row["demise_convergence"] == reentry["provenance"]["integration"]["step_halving"]
        _, req = survivability_inputs(exported, MATERIALS)
        assert row["survivability"]["probability_of_no_penetration"] == pytest.approx(
            run_survivability(req, dict(MATERIALS))["probability_of_no_penetration"], rel=1e-12)


def test_the_front_csv_has_every_variable_and_score(small_run):
    _, result = small_run
    rows = list(csv.DictReader(io.StringIO(front_csv(result["front"]))))
    assert len(rows) == len(result["front"])
    assert "components[tank4].position_m.z" in rows[0] and "casualty_expectation" in rows[0]
    first = rows[0]
    assert first["design"] == result["front"][0]["design_key"]
    assert float(first["objective_1"]) == pytest.approx(result["front"][0]["objectives"][0])


def test_the_gateway_check_names_what_the_analyses_need():
    from services.optimisation.spacecraft_design.checks import check_request

    data = example()
    del data["document"]["reentry"]["reentry_year"]
    data["variables"][0]["choices"] = ["Kryptonite"]
    with pytest.raises(InputError) as exc:
        check_request(request_of(data), MATERIALS)
    locs = [loc for loc, _ in exc.value.errors]
    assert locs == [("document", "reentry", "reentry_year"), ("variables", 0, "path")]


def test_the_mixed_example_is_a_three_objective_space_over_the_eo_satellite():
    data = example("spacecraft-mixed")
    request = request_of(data)
    ds = space.design_space(request, MATERIALS)
    # 7 materials and shapes, 3 attachments; the wheel rw-1 along its face: 2 genes, not 3
    assert ds.counts == {"discrete": 10, "continuous": 18}
    assert [v.path for v in ds.variables if v.field == "attachment"] == [
        "components[rw-1].attachment", "components[obc].attachment",
        "components[telescope].attachment"]
    assert len(request.objectives) == 3 and search_of(request, ds).reference_points is not None
    # the decoded document moves the tank pair with its centroid, keeping their 0.9 m apart
    lower, upper, _ = ds.bounds()
    doc = space.decode(ds, [(a + b) / 2 for a, b in zip(lower, upper)])
    tank = next(c for c in doc["spacecraft"]["components"] if c["id"] == "tank")
    assert tank["positions_m"] == [[0.0, 0.45, 0.6], [0.0, -0.45, 0.6]]


def test_the_cache_key_holds_the_document_and_materials_not_the_optimiser():
    from models.casualty.population import default_grid
    from services.optimisation.spacecraft_design.engine import problem_key

    data = example("spacecraft-mixed")  # solar arrays too
    key = problem_key(request_of(data), MATERIALS, default_grid())
    data["optimiser"]["seed"] = 99
    assert problem_key(request_of(data), MATERIALS, default_grid()) == key
    data["document"]["spacecraft"]["mass_kg"] += 1
    assert problem_key(request_of(data), MATERIALS, default_grid()) != key


def test_a_sized_dimension_is_a_continuous_variable():
    data = example()
    data["variables"] = [*data["variables"][:5],
                         {"path": "components[tank1].volume_m3", "min": 0.03, "max": 0.1},
                         {"path": "components[tank1].length_m", "min": 0.4, "max": 1.0}]
    ds = checked(data)
    assert ds.counts == {"discrete": 3, "continuous": 6}
    cylinder = space.decode(ds, [0, 1, 1, 3.0, 0, 0, 0, 0.05, 0.6])["spacecraft"]["components"][0]
    assert (cylinder["volume_m3"], cylinder["length_m"], cylinder["shape"]) == (0.05, 0.6, "cylinder")
    # a sphere tank drops the length, whatever sets it: the kind refuses a sphere's length
    sphere = space.decode(ds, [0, 1, 0, 3.0, 0, 0, 0, 0.05, 0.6])["spacecraft"]["components"][0]
    assert sphere["length_m"] is None
    request = request_of(data)
    check = evaluate.check_design(request, space.decode(ds, [0, 1, 1, 3.0, 0, 0, 0, 0.05, 0.6]),
                                  MATERIALS)
    assert check["ok"] and check["mass_by_kind_kg"]["tank"] > 0


def _sampled(data: dict, n: int = 16, seed: int = 4) -> list[dict]:
    """``n`` feasible, evaluated designs of the space (no constraint but the document's
    rules), each with its document."""
    import random

    request = request_of(data)
    ds = space.design_space(request, MATERIALS)
    lower, upper, integer = ds.bounds()
    rng = random.Random(seed)
    rows = []
    while len(rows) < n:
        genes = [rng.uniform(a - 0.5 * i, b + 0.5 * i) for a, b, i in zip(lower, upper, integer)]
        doc = space.decode(ds, genes)
        row = evaluate.evaluate_design(request, doc, MATERIALS)
        if row["feasible"]:
            rows.append(row | {"document": doc, "design_key": space.document_key(doc)})
    return rows


@pytest.fixture(scope="module")
def sampled_rows():
    """Sixteen feasible designs of the 28-variable space."""
    data = example(constraints=[])
    return data, _sampled(data)


WHEEL = {"kind": "reaction_wheel", "id": "rw", "name": "Momentum wheel",
         "material": "Al-6061-T6", "rotor_material": "A316", "angular_momentum_nms": 12,
         "max_speed_rpm": 20000, "radius_m": 0.15, "length_m": 0.1, "axis": [0, 0, 1],
         "position_m": [-0.4, -0.4, 0], "critical": True}


def wheel_example(**changes) -> dict:
    """The reference cube with one tank and a 12 N m s, 20 000 rpm momentum wheel (an A316
    disc: the kind's allowable, 415 / 1.1 MPa, limits its radius to 0.160 m), the wheel's
    housing radius (0.08 to 0.3 m) and position the variables; the demisability index and PNP
    the objectives (a larger, lighter rotor demises more of the spacecraft; a larger housing
    is hit more)."""
    data = example(constraints=[], objectives=["demisability_index",
                                               "probability_of_no_penetration"])
    doc = data["document"]
    tank = doc["spacecraft"]["components"][0] | {"position_m": [0.6, 0.6, 0.0]}
    doc["spacecraft"]["components"] = [tank, copy.deepcopy(WHEEL)]
    del doc["reentry"]["lmf_component_ids"]  # every component but the structure
    data["variables"] = [{"path": "components[rw].radius_m", "min": 0.08, "max": 0.3},
                         {"path": "components[rw].position_m", "min": [-0.8, -0.8, -0.8],
                          "max": [0, 0, 0.8]}]
    data.update(changes)
    return data


@pytest.fixture(scope="module")
def wheel_rows():
    """Sixteen feasible designs of the wheel's space."""
    data = wheel_example()
    return data, _sampled(data)


def _front_under(data, rows, constraint) -> tuple[list[dict], list[dict]]:
    """The front of the same designs with one constraint (its violations recomputed), and
    every design so rescored."""
    from services.optimisation.spacecraft_design.local import front_rows

    request = request_of(data | {"constraints": [constraint]})
    out = []
    for row in rows:
        check = evaluate.check_design(request, row["document"], MATERIALS)
        violations = check["violations"] | evaluate.casualty_violations(request, row["demise"])
        v = sum(violations.values())
        out.append(row | {"feasible": v == 0.0, "constraint_violation": v, "check": check})
    return front_rows(out), out


def _candidates(kind: str, rows: list[dict], best: dict) -> list[dict]:
    """Settings of a constraint kind, loosest first, from what the sampled designs score."""
    if kind == "mass":
        return [{"type": "mass", "max_kg": best["check"]["mass_kg"] * 0.999}]
    if kind == "centre_of_mass":
        h = max(abs(x) for x in best["check"]["centre_of_mass_m"]) * 0.999
        return [{"type": "centre_of_mass", "min_m": [-h] * 3, "max_m": [h] * 3}]
    if kind == "tank_pressure":
        return [{"type": "tank_pressure", "safety_factor": sf}
                for sf in (1.5, 2, 2.5, 3, 4, 5, 6, 8, 10)]
    if kind == "casualty_expectation":  # just below the riskiest design's
        worst = max(r["demise"]["casualty_expectation"] for r in rows)
        return [{"type": "casualty_expectation", "max": worst * f} for f in (0.999, 0.9, 0.7)]
    if kind == "wheel_rotor":
        return [{"type": "wheel_rotor", "safety_factor": sf} for sf in (1.2, 1.5, 2, 3, 5, 10)]
    if kind == "clearance":  # just above the best design's smallest gap
        from services.spacecraft.clearance import smallest_gap
        from services.spacecraft.expand import expand

        gap = smallest_gap(expand(best["document"], MATERIALS).parts).gap_m
        return [{"type": "clearance", "min_m": max(gap * f, 1e-3)} for f in (1.001, 1.2)]
    most = max(r["demise"]["harmful_copies"] for r in rows)
    return [{"type": "harmful_fragments", "max": n} for n in range(most - 1, -1, -1)]


@pytest.mark.parametrize("sample, kind", [
    *(("sampled_rows", k) for k in ("mass", "centre_of_mass", "tank_pressure",
                                    "casualty_expectation", "harmful_fragments", "clearance")),
    ("wheel_rows", "wheel_rotor")])
def test_each_constraint_kind_binds_and_changes_the_front(request, sample, kind):
    from services.optimisation.spacecraft_design.local import front_rows

    data, rows = request.getfixturevalue(sample)
    free = front_rows(rows)
    best = free[0]  # the front's best first objective (the lowest E_c)
    keys = [r["design_key"] for r in free]
    for constraint in _candidates(kind, rows, best):
        constrained, rescored = _front_under(data, rows, constraint)
        if constrained and [r["design_key"] for r in constrained] != keys:
            break
    else:
        pytest.fail(f"no {kind} setting changed the front and left it designs")
    # it binds: the front moved, every design on it holds the constraint, and some design that
    # was feasible without it is not
    assert all(r["constraint_violation"] == 0.0 for r in constrained)
    assert any(not r["feasible"] for r in rescored) and all(r["feasible"] for r in rows)


def _wheel_design(radius_m: float, constraints: list[dict], **changes):
    data = wheel_example(constraints=constraints, **changes)
    request = request_of(data)
    return request, space.decode(space.design_space(request, MATERIALS),
                                 [radius_m, -0.4, -0.4, 0.0])


def test_wheel_rotor_is_the_disc_stress_at_the_yield_over_the_factor():
    # A316 at 20 000 rpm: the kind sizes the disc to 0.160 m (its allowable 415 / 1.1 MPa);
    # at 415 / 2 MPa the largest disc is b_max = sqrt(8 sigma / ((3 + nu) rho omega^2)) =
    # 0.1188 m, and r_min = b^2 / b_max: the violation is 1 - b_max / b
    from models.components.reaction_wheel import max_disc_radius_m, rpm_to_rad_s

    rho, omega = MATERIALS["A316"].density_kg_m3, rpm_to_rad_s(20000)
    b_max = max_disc_radius_m(415.0 / 2, omega, rho, 0.342)
    assert b_max == pytest.approx(0.1188, abs=1e-4)
    for housing in (0.1, 0.14, 0.25):
        request, doc = _wheel_design(housing, [{"type": "wheel_rotor", "safety_factor": 2}])
        check = evaluate.check_design(request, doc, MATERIALS)
        wheel = check["wheel_rotors"]["rw"]
        b = min(housing - 1.5e-3 - 5e-3, max_disc_radius_m(415.0 / 1.1, omega, rho, 0.342))
        assert wheel["radius_m"] == pytest.approx(b, rel=1e-9)
        assert wheel["minimum_radius_m"] == pytest.approx(b ** 2 / b_max, rel=1e-9)
        assert check["violations"]["wheel_rotor:rw"] == pytest.approx(max(0.0, 1 - b_max / b),
                                                                      rel=1e-9, abs=1e-12)
    assert check["violations"]["wheel_rotor:rw"] == pytest.approx(1 - 0.1188 / 0.1602, abs=1e-3)


def test_clearance_is_the_smallest_gap_over_the_limit():
    # three spheres holding 0.0692 m^3 between them (r_i 0.1766 m, 3 mm wall: r_o 0.1796 m),
    # the closest two 0.6 m apart: a gap of 0.6 - 2 r_o = 0.2408 m
    request, doc = _small([{"type": "clearance", "min_m": 0.3}])
    doc["spacecraft"]["components"][0]["quantity"] = 3
    doc["spacecraft"]["components"][0]["positions_m"] = [[0, 0, -0.6], [0, 0, 0], [0, 0, 0.7]]
    doc["spacecraft"]["components"][0]["position_m"] = None
    check = evaluate.check_design(request, doc, MATERIALS)
    r_o = (3 * 0.0692 / 3 / (4 * 3.141592653589793)) ** (1 / 3) + 3e-3
    assert r_o == pytest.approx(0.1796, abs=1e-4)
    assert check["smallest_gap"]["gap_m"] == pytest.approx(0.6 - 2 * r_o, rel=1e-9)
    assert check["smallest_gap"]["between"] == ["tank1 (copy 1)", "tank1 (copy 2)"]
    assert check["violations"]["clearance"] == pytest.approx(1 - (0.6 - 2 * r_o) / 0.3)
    loose, _ = _small([{"type": "clearance", "min_m": 0.24}])
    assert evaluate.check_design(loose, doc, MATERIALS)["violations"]["clearance"] == 0.0


def test_the_new_objectives_score_what_the_re_entry_analysis_reports():
    # harmful_fragments: 1 / (1 + n), n the copies the analysis lands with 15 J or more;
    # demisability_index: what the objects lost over the mass the placement check describes
    # (the components' and the structure walls': none is carried to the ground unreleased)
    from services.analyses.reentry.run import run_reentry
    from services.spacecraft.checks import reentry_inputs
    from services.spacecraft.expand import expand
    from services.spacecraft.placement import check_placement

    data = example(objectives=["harmful_fragments", "demisability_index",
                               "liquid_mass_fraction"], constraints=[])
    request = request_of(data)
    ds = space.design_space(request, MATERIALS)
    doc = space.decode(ds, [0, 1, 0, 3.0, -0.6, -0.6, 0] + [0, 1, 0, 3.0, 0.6, 0.6, 0]
                       + [2, 1, 1, 2.0, -0.6, 0.6, -0.3] + [1, 1, 0, 1.0, 0.6, -0.6, 0])
    row = evaluate.evaluate_design(request, doc, MATERIALS)
    assert row["feasible"]
    _, config = reentry_inputs(doc, MATERIALS, casualty=True)
    reentry = run_reentry(config, MATERIALS)
    objects = reentry["objects"]
    harmful = sum(o["quantity"] for o in objects if o["outcome"] == "lands_harmful")
    assert harmful == row["demise"]["harmful_copies"] > 0
    lost = sum(o["quantity"] * (o["initial_mass_kg"] - o["final_mass_kg"]) for o in objects)
    expansion = expand(doc, MATERIALS)
    placement = check_placement(expansion.document, expansion.parts, MATERIALS)
    described = row["check"]["mass_kg"] + placement.structure_wall_mass_kg
    assert row["objectives"][0] == pytest.approx(1 / (1 + harmful), rel=1e-12)
    assert row["objectives"][1] == pytest.approx(lost / described, rel=1e-9)
    # the whole spacecraft's index counts the structure walls the document's LMF leaves out
    assert row["objectives"][2] == pytest.approx(reentry["liquid_mass_fraction"], rel=1e-12)
    assert abs(row["objectives"][1] - row["objectives"][2]) > 0.05
    assert evaluate.OBJECTIVE_SCORES["harmful_fragments"].startswith("1 / (1 + ")


def test_a_landed_container_counts_its_unreleased_parts_as_landed():
    # a 6 mm titanium housing survives with its rotor and hub inside: they are no object of
    # the re-entry's, yet the index counts them in the flown mass, lost nothing
    from models.demise.casualty import flown_mass_kg
    from services.optimisation.spacecraft_design.evaluate import _reentry

    request, doc = _wheel_design(0.12, [])
    wheel = doc["spacecraft"]["components"][1]
    wheel.update(material="Ti-6Al-4V", wall={"thickness_mm": 6.0})
    demise = evaluate.evaluate_demise(doc, MATERIALS, None)
    _, run = _reentry(doc, MATERIALS)
    ids = {str(o.id) for o in run.result.objects}
    assert "rw" in ids and "rw/rotor" not in ids  # the housing landed with them
    landed = next(o for o in run.result.objects if str(o.id) == "rw")
    assert landed.outcome != "demised"
    flown = flown_mass_kg(run.craft)
    lost = sum(o.quantity * (o.initial_mass_kg - o.final_mass_kg) for o in run.result.objects)
    released = sum(o.quantity * o.initial_mass_kg for o in run.result.objects)
    inside = run.craft.components[1].carried_mass()
    assert flown == pytest.approx(released + inside, rel=1e-12) and inside > 0.1
    assert demise["demisability_index"] == pytest.approx(lost / flown, rel=1e-12)


@pytest.mark.parametrize("constraint, loc, says", [
    ({"type": "wheel_rotor", "safety_factor": 2}, ("constraints", 0, "type"),
     "no reaction_wheel component"),
    ({"type": "clearance", "min_m": 0.05}, ("constraints", 0, "type"),
     "no gap to constrain"),
])
def test_a_constraint_no_design_could_bind_is_refused_naming_it(constraint, loc, says):
    from services.optimisation.spacecraft_design.checks import check_request

    data = example(constraints=[constraint])
    comps = data["document"]["spacecraft"]["components"]
    data["document"]["spacecraft"]["components"] = comps[:1]  # one tank, one copy
    data["document"]["reentry"]["lmf_component_ids"] = ["tank1"]
    data["variables"] = [v for v in data["variables"] if "tank1" in v["path"]
                         and not v["path"].endswith("quantity")]
    with pytest.raises(InputError) as exc:
        check_request(request_of(data), MATERIALS)
    (where, message), = exc.value.errors
    assert where == loc and says in message
    # a quantity variable gives the tank copies: then there are gaps to constrain
    if constraint["type"] == "clearance":
        data["variables"].append(example()["variables"][1])
        check_request(request_of(data), MATERIALS)


def test_a_wheel_rotor_factor_the_kind_already_holds_is_refused():
    from services.optimisation.spacecraft_design.checks import check_request

    with pytest.raises(InputError) as exc:
        check_request(request_of(wheel_example(constraints=[
            {"type": "wheel_rotor", "safety_factor": 1.1}])), MATERIALS)
    (where, message), = exc.value.errors
    assert where == ("constraints", 0, "safety_factor") and "must exceed 1.1" in message
    check_request(request_of(wheel_example(constraints=[
        {"type": "wheel_rotor", "safety_factor": 1.2}])), MATERIALS)


def test_the_engine_scores_the_new_objectives_from_the_cache_columns_as_locally():
    # the service path: the demise half's design-cache columns, read back as the tasks report
    # them (design_cache.score_of), give the objectives evaluate_design gives
    from services.optimisation.design_cache import score_of
    from services.optimisation.spacecraft_design.engine import SpacecraftJobProblem

    data = wheel_example(objectives=["harmful_fragments", "demisability_index",
                                     "total_mass_kg"],
                         constraints=[{"type": "wheel_rotor", "safety_factor": 2},
                                      {"type": "clearance", "min_m": 0.05}])
    p = object.__new__(SpacecraftJobProblem)  # the engine's problem without its job record
    p.request, p.materials, p.population = request_of(data), MATERIALS, None
    p.space = space.design_space(p.request, MATERIALS)
    p._designs, p._check = {}, p._check_of_key
    genes = [0.2, -0.4, -0.4, 0.0]
    key = p.designs([genes])[0].key()
    _, _, demise = p.evaluate_half("demise", key)
    _, _, surv = p.evaluate_half("survivability", key)
    assert demise["harmful_copies"] > 0 and demise["demisability_index"] > 0
    score = score_of("demise", demise)
    assert score[3:5] == [None, None] and len(score) == 7
    fitness = p.fitness_of_scores(score, score_of("survivability", surv), key)
    row = evaluate.evaluate_design(p.request, space.decode(p.space, genes), MATERIALS)
    assert fitness[:-1] == pytest.approx(row["objectives"], rel=1e-12)
    assert fitness[-1] == pytest.approx(row["constraint_violation"]) and fitness[-1] > 0


# -- each front design's margins to its constraints (spacecraft_design/margins.py) -----------

def _margins_of(data, row, constraint):
    from services.optimisation.spacecraft_design.margins import design_margins

    return design_margins(request_of(data | {"constraints": [constraint]}), row, MATERIALS)


@pytest.mark.parametrize("sample, kind", [
    *(("sampled_rows", k) for k in ("mass", "centre_of_mass", "tank_pressure",
                                    "casualty_expectation", "harmful_fragments", "clearance")),
    ("wheel_rows", "wheel_rotor")])
def test_margins_agree_with_the_violations_where_each_constraint_binds_and_holds(
        request, sample, kind):
    from services.optimisation.spacecraft_design.local import front_rows

    data, rows = request.getfixturevalue(sample)
    best = front_rows(rows)[0]
    seen = {"binds": 0, "holds": 0}
    for constraint in _candidates(kind, rows, best):
        _, rescored = _front_under(data, rows, constraint)
        for row in rescored:
            request = request_of(data | {"constraints": [constraint]})
            violations = (evaluate.check_design(request, row["document"], MATERIALS)["violations"]
                          | evaluate.casualty_violations(request, row["demise"]))
            margins = {m["constraint"]: m for m in _margins_of(data, row, constraint)}
            assert set(margins) == set(violations)  # one margin per violation, by its key
            for key, m in margins.items():
                assert (m["margin"] >= 0.0) == (violations[key] == 0.0), (key, m, violations)
                seen["binds" if m["margin"] < 0 else "holds"] += 1
                if kind != "centre_of_mass":  # past the limit, the margin is minus the violation
                    assert m["margin"] == pytest.approx(-violations[key]) or m["margin"] >= 0
                assert m["means"] and m["unit"]
    assert seen["binds"] and seen["holds"], seen


def test_the_mass_margin_is_the_share_of_the_limit_to_spare():
    from services.optimisation.spacecraft_design.margins import mass_margin
    from services.optimisation.spacecraft_design.schema import MassLimit

    m = mass_margin(MassLimit(type="mass", max_kg=120), 104.2)
    assert m["margin"] == pytest.approx(15.8 / 120) and round(m["margin"], 3) == 0.132
    assert (m["value"], m["limit"], m["unit"]) == (104.2, 120, "kg")
    assert "104.2 kg of at most 120 kg" in m["means"] and "13.2% of the limit to spare" in m["means"]
    over = mass_margin(MassLimit(type="mass", max_kg=100, component_kind="tank"), 110.0)
    assert over["constraint"] == "mass:tank" and over["margin"] == pytest.approx(-0.1)
    assert "over it" in over["means"]


def test_the_tank_pressure_margin_is_the_wall_over_the_thin_wall_minimum_at_yield():
    # Al-6061-T6 sphere, r_i = (3 V / 4 pi)^(1/3) = 0.2548 m whatever the wall, 2 MPa x 1.5 at
    # the yield strength 276 MPa: t_min = SF p r_i / (2 sigma_y) = 1.385 mm
    from services.optimisation.spacecraft_design.margins import design_margins

    t_min_mm = 1.5 * 2.0 * (3 * 0.0692 / (4 * 3.141592653589793)) ** (1 / 3) / (2 * 276) * 1e3
    for t_mm in (1.3, 1.5):
        request, doc = _small([{"type": "tank_pressure"}], wall={"thickness_mm": t_mm})
        check = evaluate.check_design(request, doc, MATERIALS)
        (m,) = design_margins(request, {"check": check, "document": doc}, MATERIALS)
        assert m["constraint"] == "tank_pressure:tank1" and m["unit"] == "mm"
        assert m["value"] == pytest.approx(t_mm) and m["limit"] == pytest.approx(t_min_mm,
                                                                                  rel=1e-3)
        assert m["margin"] == pytest.approx(t_mm / t_min_mm - 1, rel=1e-3)
        assert (m["margin"] >= 0) == (check["violations"]["tank_pressure:tank1"] == 0) \
            == (t_mm > t_min_mm)
        assert "276 MPa" in m["means"] and "safety factor 1.5" in m["means"]


def test_the_centre_of_mass_margin_is_the_nearest_face_over_the_structure_size():
    from services.optimisation.spacecraft_design.margins import design_margins

    for half, inside in ((0.01, True), (0.001, False)):
        box = [{"type": "centre_of_mass", "min_m": [-half] * 3, "max_m": [half] * 3}]
        request, moved = _small(box, position_m=[0.8, 0, 0])
        check = evaluate.check_design(request, moved, MATERIALS)
        (m,) = design_margins(request, {"check": check, "document": moved}, MATERIALS)
        x = check["centre_of_mass_m"][0]  # 0.8 m x 6.7 kg / 2000 kg: 2.7 mm, toward +x
        side = request.document.spacecraft.structure.size_m[0]
        assert m["margin"] == pytest.approx((half - x) / side)
        assert (m["margin"] >= 0) is inside is (check["violations"]["centre_of_mass"] == 0)
        assert "upper x face" in m["means"]
        assert ("inside" if inside else "outside") in m["means"]


def test_casualty_margins_are_the_share_of_the_limit_to_spare():
    from services.optimisation.spacecraft_design.margins import design_margins

    request = request_of(example(constraints=[{"type": "casualty_expectation", "max": 1e-4},
                                              {"type": "harmful_fragments", "max": 2}]))
    for demise, expected in (({"casualty_expectation": 3e-4, "harmful_copies": 5}, [-2, -1.5]),
                             ({"casualty_expectation": 2.5e-5, "harmful_copies": 1}, [0.75, 0.5]),
                             ({"casualty_expectation": 1e-4, "harmful_copies": 2}, [0, 0])):
        got = design_margins(request, {"check": {}, "demise": demise}, MATERIALS)
        assert [m["margin"] for m in got] == pytest.approx(expected)
        assert [m["constraint"] for m in got] == ["casualty_expectation", "harmful_fragments"]
        violations = evaluate.casualty_violations(request, demise)
        assert all((m["margin"] >= 0) == (violations[m["constraint"]] == 0) for m in got)


def test_the_wheel_rotor_and_clearance_margins_are_the_ratios_the_violations_use():
    from services.optimisation.spacecraft_design.margins import design_margins

    constraints = [{"type": "wheel_rotor", "safety_factor": 2}, {"type": "clearance",
                                                                 "min_m": 0.5}]
    for housing in (0.1, 0.14):
        request, doc = _wheel_design(housing, constraints)
        check = evaluate.check_design(request, doc, MATERIALS)
        rotor, gap = design_margins(request, {"check": check, "document": doc}, MATERIALS)
        wheel = check["wheel_rotors"]["rw"]
        assert rotor["constraint"] == "wheel_rotor:rw" and rotor["unit"] == "m"
        assert rotor["margin"] == pytest.approx(wheel["radius_m"] / wheel["minimum_radius_m"] - 1)
        assert (rotor["margin"] >= 0) == (check["violations"]["wheel_rotor:rw"] == 0) \
            == (housing < 0.12)  # the 0.1188 m disc at 415 / 2 MPa, plus 6.5 mm
        assert "A316 disc rotor" in rotor["means"] and "415 MPa / 2" in rotor["means"]
        assert gap["value"] == pytest.approx(check["smallest_gap"]["gap_m"])
        assert gap["margin"] == pytest.approx(check["smallest_gap"]["gap_m"] / 0.5 - 1)
        assert "between tank1 and rw" in gap["means"]


def test_every_front_row_has_a_margin_per_constraint_and_the_csv_its_columns(small_run):
    _, result = small_run
    table = list(csv.DictReader(io.StringIO(front_csv(result["front"]))))
    for row, columns in zip(result["front"], table):
        margins = row["margins"]
        assert [m["constraint"] for m in margins] == [
            "tank_pressure:tank1", "tank_pressure:tank2", "tank_pressure:tank3",
            "tank_pressure:tank4", "mass:tank", "centre_of_mass"]
        assert set(row["violations"]) >= {m["constraint"] for m in margins}
        assert all(m["margin"] >= 0 for m in margins)  # the front is feasible
        mass = next(m for m in margins if m["constraint"] == "mass:tank")
        assert mass["value"] == row["check"]["mass_by_kind_kg"]["tank"] and mass["limit"] == 120
        assert float(columns["mass:tank.margin"]) == pytest.approx(mass["margin"])
        assert float(columns["mass:tank.value_kg"]) == pytest.approx(mass["value"])
        assert float(columns["tank_pressure:tank1.limit_mm"]) == pytest.approx(margins[0]["limit"])
        assert float(columns["centre_of_mass.limit_m.max.z"]) == 0.1
        assert float(columns["centre_of_mass.value_m.x"]) == pytest.approx(
            row["check"]["centre_of_mass_m"][0])


# -- the front's variables in parallel coordinates (spacecraft_design/plots.py) --------------

@pytest.fixture(scope="module")
def wider_run():
    """A run whose front has several designs (three, for this seed)."""
    data = example(optimiser={"population": 8, "generations": 3, "seed": 11})
    return data, run_local(request_of(data), MATERIALS, 1)


def test_the_variables_plot_has_an_axis_per_gene_and_a_line_per_front_design(wider_run):
    from matplotlib.colors import to_rgba

    from services.optimisation.spacecraft_design.plots import (build_variables_figure,
                                                               front_variables_files)

    data, result = wider_run
    request = request_of(data)
    ds = space.design_space(request, MATERIALS)
    front = result["front"]
    fig = build_variables_figure(front, ds, request.objectives, "the reference cube")
    host = next(a for a in fig.axes if a.get_label() == "designs")
    axes = [a for a in fig.axes if a.get_label().startswith("gene ")]
    assert len(axes) == len(ds.bounds()[0]) == 28
    assert len(host.lines) == len(front) > 1
    names = [a.get_label()[5:] for a in axes]
    assert names[:7] == ["components[tank1].material", "components[tank1].quantity",
                         "components[tank1].shape", "components[tank1].thickness_mm",
                         "components[tank1].position_m.x", "components[tank1].position_m.y",
                         "components[tank1].position_m.z"]
    labels = [t.get_text() for t in host.get_xticklabels()]
    assert labels[3] == "tank1\nwall thickness (mm)" and labels[4] == "tank1\nposition x (m)"
    scores = [r["objectives"][0] for r in front]
    for line, row in zip(host.lines, front):
        assert line.get_label() == row["design_key"]
        for i, (ax, height) in enumerate(zip(axes, line.get_ydata())):
            lo, hi = ax.get_ylim()
            at = lo + height * (hi - lo)  # the line's value read on the gene's own axis
            path, _, axis = names[i].partition("].position_m.")
            value = row["variables"][names[i]] if not axis else \
                row["variables"][path + "].position_m"]["xyz".index(axis)]
            ticks = [t.get_text() for t in ax.get_yticklabels()]
            if isinstance(value, str):  # categorical: it meets the tick naming its choice
                assert ticks[round(at)] == value
            else:
                assert at == pytest.approx(value, abs=1e-9)
        # coloured by the first objective: the best design at the colour map's top, the
        # worst at its bottom
        cmap = fig.axes[1].collections[0].cmap
        if row["objectives"][0] in (max(scores), min(scores)):
            top = row["objectives"][0] == max(scores)
            assert to_rgba(line.get_color()) == pytest.approx(cmap(1.0 if top else 0.0))
    material = axes[0]
    assert [t.get_text() for t in material.get_yticklabels()] == \
        data["variables"][0]["choices"]
    quantity = axes[1]
    assert all(float(t).is_integer() for t in quantity.get_yticks()
               if quantity.get_ylim()[0] <= t <= quantity.get_ylim()[1])
    cbar = next(a for a in fig.axes if a is not host and a not in axes)
    assert "casualty score 1 / (1 + E_c / 1e-4)" in cbar.get_ylabel()
    assert fig._suptitle.get_text().startswith("the reference cube:")
    files = front_variables_files(front, ds, request.objectives, "the reference cube")
    assert files["front-variables.png"][1][:4] == b"\x89PNG"
    assert b"<svg" in files["front-variables.svg"][1][:600]


@pytest.mark.parametrize("changes, loc, says", [
    # a second limit of the same kind would be kept instead of the first: refused
    ({"constraints": [{"type": "tank_pressure"}, {"type": "tank_pressure", "safety_factor": 2}]},
     ("constraints", 1, "type"), "repeats constraints[0] (tank_pressure)"),
    ({"constraints": [{"type": "mass", "max_kg": 120, "component_kind": "tank"},
                      {"type": "mass", "max_kg": 90, "component_kind": "tank"}]},
     ("constraints", 1, "type"), "repeats constraints[0] (mass:tank)"),
    ({"objectives": ["probability_of_no_penetration", "probability_of_no_penetration"]},
     ("objectives", 1), "repeats objectives[0]"),
])
def test_an_objective_or_constraint_given_twice_is_refused_naming_it(changes, loc, says):
    from services.optimisation.spacecraft_design.checks import check_request

    with pytest.raises(InputError) as exc:
        check_request(request_of(example(**changes)), MATERIALS)
    (where, message), = exc.value.errors
    assert where == loc and says in message


def test_mass_limits_of_different_kinds_and_the_total_are_distinct_constraints():
    from services.optimisation.spacecraft_design.checks import check_request

    check_request(request_of(example(constraints=[
        {"type": "mass", "max_kg": 120, "component_kind": "tank"},
        {"type": "mass", "max_kg": 400}])), MATERIALS)
