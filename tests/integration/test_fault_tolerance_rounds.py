"""The multi-task kinds' rounds under faults (services.platform.barrier): a job whose worker is
killed mid-round resumes at once, one whose messages the broker lost completes, and no unit runs
twice, fault-free or slow but alive. The helpers and the stack are test_fault_tolerance's (this
module gets a stack of its own, so the two run in parallel test processes)."""

import time

import pytest
from sqlalchemy import text

from tests.integration.conftest import wait_until
from tests.integration.test_campaigns import document as campaign_document
from tests.integration.test_fault_tolerance import (RECOVERY_S, _multi, database, finished, kill,
                                                    outcome, post, reference_result, stack,
                                                    status, swap)
from tests.integration.test_reliability import scenario

__all__ = ["stack"]  # the module-scoped fixture, used by every test here


@pytest.mark.parametrize("kind", ["optimisation", "campaign", "study"])
def test_a_multi_task_job_whose_worker_is_killed_is_resumed_at_once(stack, kind):
    path, body, queue, unit = _multi(kind)
    swap(stack, queue, test_fault=f"sleep=3:{unit}")
    location = post(stack, path, body)
    victim = stack.processes[f"worker-{queue}"]
    wait_until(lambda: "test_fault: sleeping" in victim.text(), 120, "a task in the victim")
    kill(stack, queue)
    swap(stack, queue)
    started = time.monotonic()
    job = finished(stack, location, 300)
    assert time.monotonic() - started < RECOVERY_S + 10
    assert job["status"] == "completed", job.get("error")
    # the same job again, undisturbed (after: it would have filled the design cache)
    assert outcome(stack, location) == reference_result(stack, path, body)


@pytest.mark.parametrize("kind", ["optimisation", "campaign"])
def test_a_multi_task_job_whose_messages_the_broker_lost_completes(stack, kind):
    path, body, _, _ = _multi(kind)
    stack.processes.pop("worker-orchestrator").stop()  # its first step stays queued
    location = post(stack, path, body)
    stack.redis.kill()
    stack.redis.start()
    swap(stack, "orchestrator")
    started = time.monotonic()
    job = finished(stack, location, 300)
    assert job["status"] == "completed", job.get("error")
    assert time.monotonic() - started < RECOVERY_S + 10


def test_a_fault_free_optimisation_and_campaign_run_each_task_exactly_once(stack):
    optimisation = post(stack, "/v1/optimisations", scenario(seed=414) | {})
    campaign = post(stack, "/v1/reentry-campaigns", campaign_document(samples=2000, seed=42))
    for location in (optimisation, campaign):
        assert finished(stack, location, 300)["status"] == "completed"
    ids = [status(stack, location)["id"] for location in (optimisation, campaign)]
    with database(stack).connect() as c:
        tasks = c.execute(text("SELECT attempts FROM evaluation_tasks WHERE job_id = :j"),
                          {"j": ids[0]}).scalars().all()
        chunks = c.execute(text("SELECT attempts FROM campaign_chunks WHERE job_id = :j"),
                           {"j": ids[1]}).scalars().all()
    assert tasks and set(tasks) == {1}
    assert chunks and set(chunks) == {1}


def test_a_slow_but_alive_task_is_not_run_twice(stack):
    # every survivability task takes 6 s; the reconciler's staleness bound is 2 s
    swap(stack, "orchestrator", reconcile_stale_s=2, reconcile_lost_s=1)
    victim = swap(stack, "survivability", test_fault="sleep=6:evaluation:survivability")
    document = scenario(seed=415)
    document["optimiser"].update(generations=2)
    try:
        location = post(stack, "/v1/optimisations", document)
        job = finished(stack, location, 240)
    finally:
        swap(stack, "survivability")
        swap(stack, "orchestrator")
    assert job["status"] == "completed", job["error"]
    with database(stack).connect() as c:
        attempts = c.execute(text(
            "SELECT attempts FROM evaluation_tasks WHERE job_id = :j AND kind = 'survivability'"),
            {"j": job["id"]}).scalars().all()
    assert attempts and set(attempts) == {1}
    assert victim.text().count("test_fault: sleeping") == len(attempts)
