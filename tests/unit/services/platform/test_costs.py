"""Cost estimates and budgets (services.platform.costs, services.job_costs)."""

import json
import math

import pytest

from services.job_costs import optimisation_cost
from services.optimisation.orchestrator import _chunks
from services.optimisation.scenario import Scenario
from services.platform import kinds
from services.platform.costs import FIGURES_FILE, check_job, unit_costs
from services.platform.quotas import QuotaExceeded
from services.platform.settings import Settings

ROBUST = json.loads(open("examples/optimisation/robust.json").read())


def robust(population, generations, samples):
    scenario = json.loads(json.dumps(ROBUST))
    scenario["optimiser"].update(population=population, generations=generations)
    scenario["uncertainty"]["samples"] = samples
    return Scenario.model_validate(scenario)


def test_every_served_kind_declares_a_cost_estimate():
    served = [k for k in kinds.kinds() if k.prefix is not None]
    assert served and all(k.cost for k in served)
    for k in served:
        assert callable(kinds.resolve(k.cost))


def test_every_unit_cost_figure_names_its_source_and_is_positive():
    figures = json.loads(FIGURES_FILE.read_text())["figures"]
    for name, entry in figures.items():
        assert entry["value"] > 0, name
        assert len(entry["source"]) > 40, name


def test_a_robust_design_costs_its_samples_trajectories():
    figures = unit_costs()
    cost = optimisation_cost(robust(80, 60, 32), figures)
    per_design = 33 * figures["robust_trajectory_s"] + figures["survivability_design_s"]
    assert cost.total_s == pytest.approx(4800 * per_design, rel=0.02)


def test_the_per_job_budget_refuses_naming_the_estimate_and_the_limit():
    settings = Settings(budget_job_s=3600)
    cost = optimisation_cost(robust(80, 3000, 1024), unit_costs())
    with pytest.raises(QuotaExceeded) as refused:
        check_job(settings, cost)
    assert refused.value.quota == "cost_per_job"
    assert refused.value.limit == 3600 and refused.value.estimate_s == cost.total_s


def test_a_design_over_its_time_limit_is_refused_as_a_unit():
    settings = Settings(evaluation_time_limit_s=1.0)  # a task at most 0.25 s
    with pytest.raises(QuotaExceeded) as refused:
        check_job(settings, optimisation_cost(robust(8, 2, 1024), unit_costs()))
    assert refused.value.quota == "unit_time_limit"


def test_a_generation_is_split_so_that_no_task_passes_its_time_limit():
    settings = Settings()  # 300 s soft limit, margin 4: 75 s a task
    per_design = 1025 * unit_costs()["robust_trajectory_s"]  # about 0.9 s
    chunks = _chunks(700, None, per_design, 0.0, settings)
    assert chunks > 2
    assert math.ceil(700 / chunks) * per_design <= 75.0  # the largest task, dealt round-robin
    # after the first task's set-up: 480 designs of 64 samples under a 2 s limit (0.5 s a
    # task), 0.256 s of parent phases first; an even share of 112.5 tasks' worth left the
    # largest of 113 with 5 designs, 0.54 s
    short = Settings(evaluation_time_limit_s=2.0)
    figures = unit_costs()
    per_design, first = 65 * figures["robust_trajectory_s"], 64 * figures["robust_parent_phase_s"]
    chunks = _chunks(480, None, per_design, first, short)
    assert first + math.ceil(480 / chunks) * per_design <= 0.5
    # a cheap generation keeps evaluation_tasks_per_queue, or fewer once measured cheap
    assert _chunks(80, None, 0.0005, 0.0, settings) == 2
    assert _chunks(80, 1e-5, 0.0005, 0.0, settings) == 1


SPACECRAFT = json.loads(open("examples/optimisation/spacecraft-mixed.json").read())


def spacecraft(method: str, components: int | None = None):
    from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation

    data = json.loads(json.dumps(SPACECRAFT))
    data["document"]["survivability"]["options"]["cf_ball_method"] = method
    if components is not None:
        data["document"]["spacecraft"]["components"] = \
            data["document"]["spacecraft"]["components"][:components]
        data["variables"] = []
    return SpacecraftOptimisation.model_validate(data | {"variables": data["variables"] or [
        {"path": f"components[{data['document']['spacecraft']['components'][0]['id']}]"
                 ".thickness_mm", "min": 1, "max": 2}]})


def test_a_spacecraft_design_costs_its_components_and_its_ballistic_limit_method():
    from services.job_costs import spacecraft_halves_s

    figures = unit_costs()
    circle, polygon = spacecraft_halves_s(spacecraft("circle"), figures), \
        spacecraft_halves_s(spacecraft("polygon"), figures)
    # the polygon method measured 13-22 ms a component against the circle's under 1 ms
    assert polygon["survivability"] == pytest.approx(25 * circle["survivability"])
    assert polygon["demise"] == circle["demise"]
    n = len(SPACECRAFT["document"]["spacecraft"]["components"]) + 1
    assert circle["demise"] == pytest.approx(n * figures["spacecraft_demise_component_s"])
    small = spacecraft_halves_s(spacecraft("circle", components=3), figures)
    assert small["demise"] == pytest.approx(4 / n * circle["demise"])
    cost = optimisation_cost(spacecraft("polygon"), figures)
    designs = SPACECRAFT["optimiser"]["population"] * SPACECRAFT["optimiser"]["generations"]
    assert cost.total_s >= designs * sum(polygon.values())


def test_an_analysis_costs_its_fixed_passes_and_grows_with_its_objects():
    from services.job_costs import reentry_cost, survivability_cost
    from services.spacecraft.document import SpacecraftDocument

    figures = unit_costs()
    doc = SpacecraftDocument.model_validate(SPACECRAFT["document"])
    n = len(doc.spacecraft.components) + 1
    assert reentry_cost(doc, figures).total_s == pytest.approx(
        figures["reentry_analysis_s"] + n * figures["reentry_object_s"] + figures["artifacts_s"])
    fewer = SpacecraftDocument.model_validate(
        SPACECRAFT["document"] | {"spacecraft": SPACECRAFT["document"]["spacecraft"]
                                  | {"components": SPACECRAFT["document"]["spacecraft"]
                                     ["components"][:4]}})
    assert survivability_cost(fewer, figures).total_s < survivability_cost(doc, figures).total_s
    # the fixed part alone is above what a re-entry analysis's object part was estimated at
    # before (a campaign sample's 0.25 ms an object), 300 times below the measured runs
    assert reentry_cost(doc, figures).total_s > 1.0
