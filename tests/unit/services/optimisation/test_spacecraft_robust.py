"""Robust design of a whole spacecraft (issue 24 items 2 and 4): each design's demise half also
flies its whole re-entry through the N samples of the input's uncertainty block, every design
meets the same N samples, and its statistics are those of a campaign of the exported design
document with the same uncertainties and seed; the robust objectives and the E_c p95 constraint
read them."""

from __future__ import annotations

import json

import numpy as np
import pytest

from models.casualty.population import default_grid
from models.materials import material_table
from services.analyses.campaign import run as campaign
from services.analyses.campaign.statistics import wilson_interval
from services.optimisation.design_cache import score_of
from services.optimisation.problem import casualty_score
from services.optimisation.spacecraft_design import evaluate, robust, space
from services.optimisation.spacecraft_design.checks import check_request
from services.optimisation.spacecraft_design.engine import SpacecraftJobProblem, problem_key
from services.optimisation.spacecraft_design.local import front_rows, run_local
from services.optimisation.spacecraft_design.margins import design_margins
from services.optimisation.spacecraft_design.results import front_csv, front_document
from services.platform.errors import InputError
from services.spacecraft.checks import campaign_inputs
from services.spacecraft.document import SpacecraftDocument
from spacecraft_fixtures import example, request_of

MATERIALS = material_table()
#: genes of the example's space: per tank material (Al, Ti, A316), copies, shape (sphere,
#: cylinder), wall (mm). The first demises in some samples only, the second never, the third
#: (thin aluminium spheres) in most
DESIGNS = {"partial": [0, 1, 1, 3.214951091, 0, 2, 1, 4.919004373],
           "titanium": [1, 1, 0, 3.7, 1, 1, 0, 3.7],
           "thin": [0, 2, 0, 2.0, 0, 1, 0, 1.5]}


def robust_example(**changes) -> dict:
    return example("spacecraft-robust", **changes)


@pytest.fixture(scope="module")
def request_():
    return request_of(robust_example())


@pytest.fixture(scope="module")
def samples(request_):
    return robust.problem_samples(request_, MATERIALS)


@pytest.fixture(scope="module")
def rows(request_, samples):
    ds = space.design_space(request_, MATERIALS)
    return {name: evaluate.evaluate_design(request_, space.decode(ds, genes), MATERIALS, None,
                                           samples) | {"document": space.decode(ds, genes)}
            for name, genes in DESIGNS.items()}


def _document_path(path: str) -> str:
    """A re-entry configuration's path as the spacecraft document's campaign block names it
    (services.spacecraft.campaign)."""
    for head, out in (("options.", "reentry.options."), ("initial_state.", "reentry.initial_state."),
                      ("reentry_year", "reentry.reentry_year")):
        if path.startswith(head):
            return out + path[len(head):]
    return path


@pytest.mark.parametrize("name", DESIGNS)
def test_the_statistics_equal_a_campaign_of_the_exported_design_document(request_, rows, name):
    row = rows[name]
    stats = row["robust"]
    # the front design exported as a user gets it, with the same uncertainties and seed as its
    # own campaign block (document paths), run as POST /v1/reentry-campaigns runs it
    exported = front_document(row, 0, "the test")
    block = request_.uncertainty.model_dump(mode="json")
    block["uncertainties"] = [u | {"path": _document_path(u["path"])}
                              for u in block["uncertainties"]]
    doc = SpacecraftDocument.model_validate(exported | {"campaign": block})
    _, config, _ = campaign_inputs(doc, MATERIALS)
    prepared = campaign.prepare(config, MATERIALS, default_grid(), 10 ** 6)
    records, _ = campaign.run_local_records(prepared, 64)
    result = campaign.result_document(prepared, records, "fixed")
    n = result["samples"]
    assert n == stats["samples"] == 16
    ec = result["casualty_expectation"]  # the spacecraft's E_c over all its fragments
    assert stats["casualty_expectation_p95"] == pytest.approx(ec["p95"], rel=1e-12, abs=0)
    assert stats["casualty_expectation"]["mean"] == pytest.approx(ec["mean"], rel=1e-12, abs=0)
    assert stats["casualty_expectation"]["max"] == ec["max"]
    assert stats["probability_above_limit"] == ec["probability_above_limit"]
    # every component of interest (the document's lmf_component_ids) released and demised
    interest = set(config.lmf_object_ids)
    demised = sum(interest <= {f[0] for f in r["fragments"] if f[2]} for r in records)
    assert stats["all_components_demised"] == demised
    assert stats["demise_probability"] == demised / n
    assert stats["demise_probability_interval"] == list(wilson_interval(demised, n))
    assert stats["counts"]["casualty_expectation"] == "lands_harmful"


def test_the_cases_include_partial_demise(rows):
    # the comparison above is a real test: one design demises in some samples only
    p = {name: row["robust"]["demise_probability"] for name, row in rows.items()}
    assert 0 < p["partial"] < 1 and p["titanium"] == 0.0 and p["thin"] > p["partial"]


def test_every_design_meets_the_same_samples(request_, samples, monkeypatch):
    seen: dict[str, list] = {}
    apply = robust.apply_values

    def spy(doc, materials, inputs, values):
        seen.setdefault(json.dumps([o["material"] for o in doc["objects"]]), []).append(
            tuple(float(v) for v in values))
        return apply(doc, materials, inputs, values)

    monkeypatch.setattr(robust, "apply_values", spy)
    ds = space.design_space(request_, MATERIALS)
    for name in ("partial", "titanium"):
        robust.design_statistics(samples, space.decode(ds, DESIGNS[name]), MATERIALS)
    first, second = seen.values()
    assert len(first) == len(second) == 16 and first == second
    assert len(set(first)) == 16  # ... and the samples differ from one another


def test_the_same_design_gets_the_same_statistics_after_others_and_in_a_fresh_process(
        request_, rows):
    from concurrent.futures import ProcessPoolExecutor

    from services.optimisation.spacecraft_design.local import _evaluate, _init

    doc = rows["partial"]["document"]
    again = evaluate.evaluate_design(request_, doc, MATERIALS)  # samples made afresh
    assert again["robust"] == rows["partial"]["robust"]
    with ProcessPoolExecutor(1, initializer=_init,
                             initargs=(request_.model_dump(mode="json", by_alias=True),
                                       dict(MATERIALS), None)) as pool:
        assert pool.submit(_evaluate, doc).result()["robust"] == rows["partial"]["robust"]


def test_a_local_run_is_the_same_with_one_or_two_processes():
    data = robust_example(optimiser={"population": 8, "generations": 2, "seed": 3})
    data["uncertainty"] = data["uncertainty"] | {"samples": 4}
    request = request_of(data)
    one, two = (run_local(request, MATERIALS, k) for k in (1, 2))
    assert [r["design_key"] for r in one["front"]] == [r["design_key"] for r in two["front"]]
    assert [r["robust"] for r in one["front"]] == [r["robust"] for r in two["front"]]
    assert one["uncertainty"]["seed"] == 1 and one["uncertainty"]["samples"] == 4
    assert "common_random_numbers" in one["uncertainty"]


@pytest.mark.parametrize("objective", ["demise_probability", "casualty_expectation_p95"])
def test_a_robust_objective_scores_its_statistic(rows, samples, objective):
    request = request_of(robust_example(objectives=[objective, "probability_of_no_penetration"]))
    for row in rows.values():
        value = row["robust"][objective]
        scored = evaluate.evaluate_design(request, row["document"], MATERIALS, None, samples)
        expected = value if objective == "demise_probability" else casualty_score(value)
        assert scored["objectives"][0] == expected and 0.0 <= expected <= 1.0


def test_the_p95_constraint_is_a_relative_violation_that_binds_and_changes_the_front(
        rows, samples):
    # E_c here is mostly the structure's panels, which land in every sample; the tanks that
    # survive add to it, so a limit between the designs' p95 separates them
    p95 = {name: row["robust"]["casualty_expectation_p95"] for name, row in rows.items()}
    assert p95["thin"] <= p95["partial"] < p95["titanium"]
    limit = (p95["partial"] + p95["titanium"]) / 2
    free = request_of(robust_example(objectives=["casualty_expectation", "probability_of_no_penetration"],
                              constraints=[{"type": "tank_pressure"}]))
    capped = request_of(robust_example(objectives=["casualty_expectation",
                                            "probability_of_no_penetration"],
                                constraints=[{"type": "tank_pressure"},
                                             {"type": "casualty_expectation_p95", "max": limit}]))

    def front(request):
        out = []
        for name, row in rows.items():
            r = evaluate.evaluate_design(request, row["document"], MATERIALS, None, samples)
            out.append(r | {"design_key": name, "document": row["document"]})
        return out, {r["design_key"] for r in front_rows(out)}

    free_rows, free_front = front(free)
    capped_rows, capped_front = front(capped)
    assert "titanium" in free_front  # the most survivable: best PNP
    assert "titanium" not in capped_front and capped_front  # the cap removes it
    ti = next(r for r in capped_rows if r["design_key"] == "titanium")
    assert ti["violations"]["casualty_expectation_p95"] == pytest.approx(p95["titanium"] / limit - 1)
    assert ti["feasible"] is False
    ok = next(r for r in capped_rows if r["design_key"] == "partial")
    assert ok["violations"]["casualty_expectation_p95"] == 0.0
    # and the margin is read from the same ratio: negative exactly where it is violated
    for r in capped_rows:
        margin = next(m for m in design_margins(capped, r, MATERIALS)
                      if m["constraint"] == "casualty_expectation_p95")
        assert margin["margin"] == pytest.approx(1 - r["robust"]["casualty_expectation_p95"] / limit)
        assert (margin["margin"] < 0) == (r["violations"]["casualty_expectation_p95"] > 0)
        assert "95th percentile" in margin["means"]


def test_the_front_csv_carries_the_robust_statistics(rows):
    row = rows["partial"] | {"design_key": "k", "variables": {}, "margins": []}
    header, line = front_csv([row]).splitlines()
    values = dict(zip(header.split(","), line.split(",")))
    stats = row["robust"]
    assert float(values["demise_probability"]) == stats["demise_probability"]
    assert float(values["demise_probability_low"]) == stats["demise_probability_interval"][0]
    assert float(values["casualty_expectation_p95"]) == stats["casualty_expectation_p95"]
    assert values["casualty_expectation_p95_high"] == ""  # 16 samples cannot bound it above
    assert values["robust_samples"] == "16"
    json.dumps(row["robust"], allow_nan=False)


def test_the_engine_scores_the_robust_objectives_from_the_cache_columns_as_locally(samples):
    data = robust_example(objectives=["demise_probability", "casualty_expectation_p95"])
    p = object.__new__(SpacecraftJobProblem)  # the engine's problem without its job record
    p.request, p.materials, p.population = request_of(data), MATERIALS, None
    p.space = space.design_space(p.request, MATERIALS)
    p._designs, p._check, p._samples = {}, p._check_of_key, samples
    key = p.designs([DESIGNS["partial"]])[0].key()
    _, value, demise = p.evaluate_half("demise", key)
    _, _, surv = p.evaluate_half("survivability", key)
    assert value["robust"]["samples"] == 16
    score = score_of("demise", demise)
    assert score[3:5] == [value["robust"]["demise_probability"],
                          value["robust"]["casualty_expectation_p95"]]
    fitness = p.fitness_of_scores(score, score_of("survivability", surv), key)
    row = evaluate.evaluate_design(p.request, space.decode(p.space, DESIGNS["partial"]),
                                   MATERIALS, None, samples)
    assert fitness[:-1] == row["objectives"] and fitness[-1] == row["constraint_violation"]
    components = len(p.request.document.spacecraft.components) + 1  # and the structure
    assert p.halves_s({"spacecraft_demise_component_s": 0.002,
                       "spacecraft_survivability_circle_component_s": 0.001,
                       "spacecraft_survivability_polygon_component_s": 0.025})["demise"] == \
        pytest.approx(17 * components * 0.002)


def test_the_uncertainty_block_is_part_of_the_design_cache_key():
    key = problem_key(request_of(robust_example()), MATERIALS, default_grid())
    for field, value in [("samples", 17), ("seed", 2), ("method", "sobol")]:
        data = robust_example()
        data["uncertainty"] = data["uncertainty"] | {field: value}
        assert problem_key(request_of(data), MATERIALS, default_grid()) != key, field
    data = robust_example()
    data["uncertainty"]["uncertainties"][0]["high"] = 83.0
    assert problem_key(request_of(data), MATERIALS, default_grid()) != key


def test_without_an_uncertainty_block_the_cache_key_is_what_it_was_before():
    import hashlib

    from services.optimisation.problem import population_identity
    from services.optimisation.scenario import PROBLEM_VERSION

    data = robust_example(objectives=["casualty_expectation", "probability_of_no_penetration"],
                   constraints=[{"type": "tank_pressure"}])
    del data["uncertainty"]
    request = request_of(data)
    # the payload hashed before robust design existed: the request had no uncertainty field
    payload = request.model_dump(mode="json", by_alias=True,
                                 exclude={"optimiser", "resolution", "uncertainty"})
    names = sorted({"Al-6061-T6", "Ti-6Al-4V", "A316"})
    payload["materials"] = {n: {k: x for k, x in MATERIALS[n].to_dict().items() if k != "source"}
                            for n in names}
    payload["population"] = population_identity(default_grid())
    payload["problem"] = f"spacecraft/{PROBLEM_VERSION}"
    expected = hashlib.sha256(space.canonical_json(payload).encode()).hexdigest()
    assert problem_key(request, MATERIALS, default_grid()) == expected
    assert "uncertainty" not in evaluate.evaluate_design(
        request, space.decode(space.design_space(request, MATERIALS), DESIGNS["thin"]),
        MATERIALS)


def test_the_example_is_valid_and_small():
    request = request_of(robust_example())
    check_request(request, MATERIALS, 1024, default_grid())
    assert request.uncertainty.samples == 16
    assert request.optimiser.population * request.optimiser.generations <= 128
    assert {c.type for c in request.constraints} == {"tank_pressure", "casualty_expectation_p95"}


def _refusals(data: dict, max_samples: int | None = 1024) -> dict:
    with pytest.raises(InputError) as exc:
        check_request(request_of(data), MATERIALS, max_samples, default_grid())
    return dict(exc.value.errors)


@pytest.mark.parametrize("objective", ["demise_probability", "casualty_expectation_p95"])
def test_a_robust_objective_without_an_uncertainty_block_is_refused_naming_it(objective):
    data = robust_example(objectives=["probability_of_no_penetration", objective],
                   constraints=[{"type": "tank_pressure"}])
    del data["uncertainty"]
    assert "give an uncertainty block" in _refusals(data)[("objectives", 1)]


def test_a_robust_constraint_without_an_uncertainty_block_is_refused_naming_it():
    data = robust_example(objectives=["casualty_expectation", "probability_of_no_penetration"])
    del data["uncertainty"]
    assert "'casualty_expectation_p95' is a statistic over sampled re-entries" in \
        _refusals(data)[("constraints", 1, "type")]


@pytest.mark.parametrize("entry, field, rule", [
    ({"path": "objects[1].thickness_mm", "distribution": "uniform", "low": 1, "high": 2},
     "path", "the components are the design's variables"),
    ({"path": "options.breakup_altitude", "distribution": "uniform", "low": 70, "high": 86},
     "path", "not a field of the scenario's re-entry part"),
    ({"path": "materials.Inconel-718.emissivity", "distribution": "uniform", "low": 0.2,
      "high": 0.4}, "path", "neither the document's nor one of a variable's choices"),
    ({"path": "options.coefficients.KLET_B", "distribution": "uniform", "low": 0, "high": 0.5},
     "path", "unknown demise coefficient"),
    ({"path": "options.breakup_altitude_km", "distribution": "uniform", "low": 70, "high": 130},
     "high", "must be below the initial altitude"),
    ({"path": "initial_state.flight_path_angle_deg", "distribution": "normal", "mean": -0.1,
      "sigma": -0.05}, "sigma", "must be positive"),
])
def test_a_bad_uncertain_input_is_refused_naming_it(entry, field, rule):
    data = robust_example()
    data["uncertainty"]["uncertainties"] = [entry]
    assert rule in _refusals(data)[("uncertainty", "uncertainties", 0, field)]


def test_more_samples_than_the_deployment_allows_are_refused_naming_the_setting():
    data = robust_example()
    data["uncertainty"]["samples"] = 2000
    assert _refusals(data)[("uncertainty", "samples")] == \
        "at most 1024 samples (DEMISURV_MAX_ROBUST_SAMPLES)"


def test_the_values_of_the_samples_are_the_campaign_samplers(request_, samples):
    from services.analyses.campaign.sampling import sample_values

    inputs = list(samples.inputs)
    longer = sample_values("monte_carlo", 1, 64, 0, 64, inputs, [])
    np.testing.assert_array_equal(samples.values, longer[:16])  # sample k: (seed, k) only


def test_every_objective_has_its_score_and_its_words():
    # a new objective without them fails when a front is described or drawn
    import typing

    from services.optimisation.spacecraft_design.plots import OBJECTIVE_WORDS
    from services.optimisation.spacecraft_design.schema import Objective

    names = set(typing.get_args(Objective))
    assert {"demise_probability", "casualty_expectation_p95"} <= names
    assert names == set(evaluate.OBJECTIVE_SCORES) == set(OBJECTIVE_WORDS)
