"""A robust optimisation (a scenario with an uncertainty block) through the real gateway, Redis,
Celery worker and PostgreSQL: its front designs' statistics equal those of direct campaigns of
their re-entry configurations with the same uncertainties and seed (``POST
/v1/reentry-campaigns``, through the same stack), and its front equals the local run's."""

import csv
import io
import json
from pathlib import Path

import pytest

from models.materials import material_table
from services.optimisation.design import Design
from services.optimisation.design_reentry import design_reentry_document
from services.optimisation.local import run_local
from services.optimisation.problem import design_layout, problem_context
from services.optimisation.scenario import Scenario
from services.optimisation.uncertainty import campaign_config
from tests.integration.conftest import wait_until

ROOT = Path(__file__).resolve().parents[2]
ROBUST = json.loads((ROOT / "examples/optimisation/robust.json").read_text())


def small() -> dict:
    scenario = json.loads(json.dumps(ROBUST))
    scenario["optimiser"].update(population=8, generations=3, seed=5)
    scenario["uncertainty"].update(samples=12, seed=2)
    scenario["casualty"] = {"reentry_year": 2030}
    return scenario


def finish(c, response, timeout=300) -> dict:
    assert response.status_code == 202, response.text
    location = response.headers["location"]
    wait_until(lambda: c.get(location).json()["status"] in ("completed", "failed", "cancelled"),
               timeout, f"{location} finished")
    job = c.get(location).json()
    assert job["status"] == "completed", job["error"]
    return job | {"location": location}


@pytest.fixture(scope="module")
def finished(stack):
    with stack.client() as c:
        return finish(c, c.post("/v1/optimisations", json=small()))


def test_the_front_reports_each_designs_statistics_with_their_intervals(finished):
    front = finished["result"]["front"]
    assert front
    for row in front:
        r = row["robust"]
        assert r["samples"] == 12
        assert r["demise_probability"] == r["all_tanks_demised"] / 12
        lo, hi = r["demise_probability_interval"]
        assert lo <= r["demise_probability"] <= hi
        assert r["casualty_expectation_p95"] <= 1e-4  # the scenario's constraint holds
        assert row["objectives"][0] == pytest.approx(r["demise_probability"], abs=5e-4)
    prov = finished["result"]["provenance"]
    assert prov["uncertainty"]["samples"] == 12 and prov["uncertainty"]["seed"] == 2


def test_the_front_statistics_equal_direct_campaigns_through_the_stack(stack, finished):
    scenario = Scenario.model_validate(small())
    ctx = problem_context(scenario, material_table())
    front = finished["result"]["front"]
    chosen = {row["robust"]["demise_probability"]: row for row in front}  # distinct statistics
    with stack.client() as c:
        for row in list(chosen.values())[:3]:
            design = Design(row["material"], row["tanks"], row["thickness_mm"], row["shape"])
            doc = design_reentry_document(scenario, design, design_layout(ctx, design))
            config = campaign_config(scenario, doc).model_dump(mode="json")
            job = finish(c, c.post("/v1/reentry-campaigns", json=config))
            tank = next(f for f in job["result"]["fragments"] if f["id"] == 1)
            # exactly: the tanks demise in the same samples (k of N; 1 - k/N differs in the
            # last bit from (N - k)/N)
            assert row["robust"]["all_tanks_demised"] == 12 - tank["survivals"]
            assert row["robust"]["demise_probability"] == (12 - tank["survivals"]) / 12
            assert row["robust"]["casualty_expectation_p95"] == pytest.approx(
                tank["casualty_expectation"]["p95"], rel=1e-12, abs=0)


def test_the_robust_front_equals_the_local_run_and_its_csv_carries_the_statistics(stack, finished):
    scenario = Scenario.model_validate(small())
    local = run_local(scenario, material_table(), processes=1)
    assert finished["result"]["front"] == local["front"]
    with stack.client() as c:
        text = c.get(f"{finished['location']}/front", headers={"Accept": "text/csv"}).text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert [float(r["demise_probability"]) for r in rows] == \
        [row["robust"]["demise_probability"] for row in finished["result"]["front"]]
    with stack.client() as c:
        svg = c.get(f"{finished['location']}/front.svg").text
    assert "probability that every tank demises" in svg  # the objective on the x axis
