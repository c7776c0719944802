"""/readyz with real processes: not ready, naming the queue, while a queue has no consumer;
ready once a worker consumes every queue. A broker of its own (a private redis-server), so
that the session's shared worker, which consumes every queue, does not answer."""

import os

import httpx
import pytest

from tests.integration.conftest import DEMISURV, Stack, free_port, http_ok, spawn, wait_until
from tests.integration.test_reliability import Redis


@pytest.fixture(scope="module")
def lonely_stack(postgres_url, tmp_path_factory):
    logdir = tmp_path_factory.mktemp("readiness")
    redis = Redis(free_port(), logdir)
    redis.start()
    env = os.environ.copy() | {
        "DEMISURV_DATABASE_URL": postgres_url,
        "DEMISURV_BROKER_URL": f"redis://127.0.0.1:{redis.port}/0",
        "DEMISURV_DATA_DIR": str(logdir / "var"),
        "DEMISURV_READINESS_CACHE_S": "0.5",
    }
    port = free_port()
    stack = Stack(base_url=f"http://127.0.0.1:{port}", env=env, database_url=postgres_url)
    stack.logdir = logdir
    stack.processes["api"] = spawn("api", [DEMISURV, "api", "--port", str(port)], env, logdir)
    try:
        wait_until(lambda: http_ok(f"{stack.base_url}/healthz"), 60, "gateway up",
                   [stack.processes["api"]])
        yield stack
    finally:
        for process in stack.processes.values():
            process.stop()
        redis.kill()


def test_not_ready_naming_each_queue_without_a_consumer_then_ready_with_workers(lonely_stack):
    base = lonely_stack.base_url
    ready = httpx.get(f"{base}/readyz", timeout=10)
    assert ready.status_code == 503
    assert ready.json() == {"status": "not ready", "checks": {
        "database": "ok", "broker": "ok",
        "queues": {"demise": "no consumer", "survivability": "no consumer",
                   "orchestrator": "no consumer"}}}

    lonely_stack.start_worker("worker-models", "demise,survivability", lonely_stack.logdir)
    wait_until(lambda: httpx.get(f"{base}/readyz", timeout=10).json()["checks"]["queues"]
               ["demise"] == "ok", 30, "the demise queue's consumer seen")
    ready = httpx.get(f"{base}/readyz", timeout=10)
    assert ready.status_code == 503
    assert ready.json()["checks"]["queues"] == {"demise": "ok", "survivability": "ok",
                                                "orchestrator": "no consumer"}

    lonely_stack.start_worker("worker-orchestrator", "orchestrator", lonely_stack.logdir)
    wait_until(lambda: httpx.get(f"{base}/readyz", timeout=10).status_code == 200, 30,
               "ready")
    assert httpx.get(f"{base}/readyz", timeout=10).json()["status"] == "ready"

    lonely_stack.processes.pop("worker-models").stop()  # a queue loses its only consumer
    wait_until(lambda: httpx.get(f"{base}/readyz", timeout=10).status_code == 503, 30,
               "not ready again")
    assert httpx.get(f"{base}/readyz", timeout=10).json()["checks"]["queues"]["survivability"] \
        == "no consumer"


def test_readiness_is_cached_so_that_probes_cost_the_workers_little(lonely_stack):
    # a probe waits DEMISURV_READINESS_TIMEOUT_S (1 s) for the workers' answers; within the
    # cache's lifetime the next probes are answered from memory
    with httpx.Client(base_url=lonely_stack.base_url, timeout=10) as c:
        c.get("/readyz")
        times = [c.get("/readyz").elapsed.total_seconds() for _ in range(5)]
    assert sorted(times)[2] < 0.2, times
