"""Cost budgets through the real stack (gateway and worker processes, PostgreSQL, Redis): a job
is refused by what it costs the workers, not by how many designs it counts, and no task of an
optimisation is sent larger than its time limit allows (services.platform.costs)."""

import json
from pathlib import Path

import httpx
import pytest
from sqlalchemy import create_engine, text

from services.platform.settings import Settings
from tests.integration.conftest import DEMISURV, free_port, http_ok, spawn, wait_until
from tests.integration.test_reliability import private_stack

ROOT = Path(__file__).resolve().parents[2]
ROBUST = json.loads((ROOT / "examples/optimisation/robust.json").read_text())
REENTRY = json.loads((ROOT / "examples/reentry/reference.json").read_text())
STUDY = json.loads((ROOT / "examples/studies/small-study.json").read_text())
FINAL = ("completed", "failed", "cancelled")


def robust(population: int, generations: int, samples: int, seed: int = 1) -> dict:
    scenario = json.loads(json.dumps(ROBUST))
    scenario["optimiser"].update(population=population, generations=generations, seed=seed)
    scenario["uncertainty"]["samples"] = samples
    return scenario


def test_a_robust_optimisation_of_tens_of_cpu_hours_is_refused_naming_the_budget(stack):
    # population 80 x 3000 generations = 240 000 designs: under the evaluations quota (250 000),
    # but 1025 trajectories a design make it tens of CPU-hours
    with stack.client() as c:
        response = c.post("/v1/optimisations", json=robust(80, 3000, 1024))
    assert response.status_code == 429, response.text  # the audit: accepted
    from services.platform.costs import unit_costs

    assert response.headers["content-type"] == "application/problem+json"
    assert int(response.headers["retry-after"]) > 0
    body = response.json()
    budget = Settings().budget_job_s
    assert body["quota"] == "cost_per_job"
    assert body["limit"] == pytest.approx(budget)
    # 240 000 designs x (1025 robust trajectories + a survivability half)
    figures = unit_costs()
    expected = 240_000 * (1025 * figures["robust_trajectory_s"]
                          + figures["survivability_design_s"])
    assert body["estimate_s"] == pytest.approx(expected, rel=0.01)
    assert body["estimate_s"] > 10 * 3600  # tens of CPU-hours
    assert "DEMISURV_BUDGET_JOB_S" in body["detail"] and "240000 designs" in body["detail"]


def test_the_benchmarked_robust_optimisation_is_accepted(stack):
    with stack.client() as c:
        response = c.post("/v1/optimisations", json=ROBUST)
        assert response.status_code == 202, response.text
        c.delete(response.headers["location"])


@pytest.fixture
def budget_gateway(stack, tmp_path):
    """A second gateway on the stack's database and broker: a key may have 200 model seconds
    queued and running; an analysis's unit at most 1 s / 4 (its time limit over the margin)."""
    port = free_port()
    env = stack.env | {"DEMISURV_BUDGET_KEY_S": "200", "DEMISURV_ANALYSIS_TIME_LIMIT_S": "1"}
    api = spawn("api-budget", [DEMISURV, "api", "--host", "127.0.0.1", "--port", str(port)],
                env, tmp_path)
    try:
        wait_until(lambda: http_ok(f"http://127.0.0.1:{port}/healthz"), 60, "gateway", [api])
        yield f"http://127.0.0.1:{port}"
    finally:
        api.stop()


def client(base: str, key: str) -> httpx.Client:
    return httpx.Client(base_url=base, timeout=60, headers={"Authorization": f"Bearer {key}"})


def test_a_key_over_its_budget_gets_429_and_another_key_is_still_served(stack, budget_gateway):
    alice, bob = stack.new_key("alice-budget"), stack.new_key("bob-budget")
    # robust.json is estimated at about 149 model seconds: one fits in 200, two do not
    with client(budget_gateway, alice) as a, client(budget_gateway, bob) as b:
        first = a.post("/v1/optimisations", json=ROBUST)
        second = a.post("/v1/optimisations", json=ROBUST)
        other = b.post("/v1/optimisations", json=ROBUST)
        try:
            assert first.status_code == 202, first.text
            assert second.status_code == 429, second.text
            refusal = second.json()
            assert refusal["quota"] == "cost_per_key"
            assert refusal["limit"] == pytest.approx(200)
            assert refusal["requested"] == pytest.approx(2 * refusal["estimate_s"])
            assert 100 < refusal["estimate_s"] < 200
            assert "DEMISURV_BUDGET_KEY_S" in refusal["detail"]
            assert other.status_code == 202, other.text
        finally:
            for response, c in ((first, a), (other, b)):
                if response.status_code == 202:
                    c.delete(response.headers["location"])
        # once cancelled, the key's budget is free again
        wait_until(lambda: a.get(first.headers["location"]).json()["status"] in FINAL, 120,
                   "the first cancelled")
        again = a.post("/v1/optimisations", json=ROBUST)
        assert again.status_code == 202, again.text
        a.delete(again.headers["location"])


def test_a_studys_cells_count_against_the_key_budget(stack, budget_gateway):
    carol = stack.new_key("carol-budget")
    study = json.loads(json.dumps(STUDY))
    study["base"] = robust(80, 60, 32)  # four cells of about 149 s: 595 s, over 200
    with client(budget_gateway, carol) as c:
        refused = c.post("/v1/studies", json=study)
        assert refused.status_code == 429, refused.text
        assert refused.json()["quota"] == "cost_per_key"
        assert refused.json()["estimate_s"] > 4 * 100
        study["axes"] = {"optimiser.seed": [1]}  # one cell: 149 s
        accepted = c.post("/v1/studies", json=study)
        assert accepted.status_code == 202, accepted.text
        try:
            after = c.post("/v1/optimisations", json=ROBUST)  # the cell holds the budget
            assert after.status_code == 429, after.text
            assert after.json()["quota"] == "cost_per_key"
        finally:
            c.delete(accepted.headers["location"])


def test_an_analysis_that_cannot_finish_inside_its_time_limit_is_refused(stack, budget_gateway):
    # the re-entry analysis's plot alone is estimated at 0.31 s: over 1 s / 4
    with client(budget_gateway, stack.admin_key) as c:
        response = c.post("/v1/reentry-analyses", json=REENTRY)
    assert response.status_code == 429, response.text
    body = response.json()
    assert body["quota"] == "unit_time_limit"
    assert body["limit"] == pytest.approx(0.25)
    assert body["requested"] > 0.25
    assert "DEMISURV_ANALYSIS_TIME_LIMIT_S" in body["detail"]


#: the evaluation tasks' soft time limit of the short-limit stack, seconds
SHORT_LIMIT_S = 2.0
#: the robust population it is given, and each design's samples
POPULATION, SAMPLES = 480, 64


@pytest.fixture(scope="module")
def short_limit_stack(tmp_path_factory):
    """A stack whose orchestrator splits generations for SHORT_LIMIT_S of soft time limit and
    whose demise worker enforces it (one worker per queue). The survivability worker keeps the
    default limit: the test is of the demise half's split, and a survivability task of 240
    designs (about 0.4 s of model time; the first in a fresh process also pays its first
    database statements) reached 2 s under CI's load, failing the job on a half nothing here
    asserts."""
    logdir = tmp_path_factory.mktemp("short-limit")
    with private_stack(logdir, DEMISURV_EVALUATION_TIME_LIMIT_S=f"{SHORT_LIMIT_S:g}",
                       DEMISURV_EVALUATION_TASKS_PER_QUEUE="2") as stack:
        stack.processes.pop("worker-survivability").stop()
        env = {k: v for k, v in stack.env.items() if k != "DEMISURV_EVALUATION_TIME_LIMIT_S"}
        worker = spawn("worker-survivability-default-limit",
                       [DEMISURV, "worker", "--queues", "survivability", "--name",
                        "worker-survivability"], env, logdir)
        stack.processes["worker-survivability"] = worker
        wait_until(lambda: " ready." in worker.text(), 90, "survivability worker ready", [worker])
        yield stack


def test_a_generation_too_large_for_two_tasks_is_split_under_the_time_limit(short_limit_stack):
    # the audit (issue 26): a robust population of 700 made the first tasks exceed the 300 s
    # soft limit. Here 480 robust designs of 64 samples: 13 to 30 s of demise model time,
    # which two tasks (the evaluation_tasks_per_queue) would hold at 6.5 to 15 s each (7d8c94c
    # on an idle machine: 240 designs in 3.3 s a task), past the 2 s soft limit: the job
    # would fail with SoftTimeLimitExceeded. Split to at most 2 s / 4 each, it completes.
    document = robust(POPULATION, 1, SAMPLES, seed=7)
    with short_limit_stack.client() as c:
        response = c.post("/v1/optimisations", json=document)
        assert response.status_code == 202, response.text
        location = response.headers["location"]
        wait_until(lambda: c.get(location).json()["status"] in FINAL, 300, "the optimisation",
                   list(short_limit_stack.processes.values()))
        job = c.get(location).json()
    assert job["status"] == "completed", job["error"]
    from services.platform.costs import unit_costs

    engine = create_engine(short_limit_stack.database_url)
    with engine.connect() as connection:
        tasks = connection.execute(text(
            "SELECT kind, json_array_length(design_keys) AS designs, compute_s FROM "
            "evaluation_tasks WHERE job_id = :j AND generation = 0"), {"j": job["id"]}).all()
    engine.dispose()
    figures = unit_costs()
    per_design = (SAMPLES + 1) * figures["robust_trajectory_s"]
    first = SAMPLES * figures["robust_parent_phase_s"]  # the samples' parent phases, once
    demise = [t for t in tasks if t.kind == "demise"]
    assert sum(t.designs for t in demise) == POPULATION
    most = SHORT_LIMIT_S / Settings().time_limit_margin
    assert all(first + t.designs * per_design <= most for t in demise)
    assert len(demise) > 2
    assert max(t.compute_s for t in demise) < SHORT_LIMIT_S
