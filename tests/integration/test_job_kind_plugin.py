"""A job kind added with one module and one registry entry (tests/toy_kind.py), loaded by the
setting kind_modules in the real gateway (uvicorn) and the real worker process: every route the
job router gives a kind, end to end through Redis and PostgreSQL."""

import uuid

from tests.integration.conftest import wait_until

#: tests/toy_kind.py's prefix, written out: importing that module would register the toy kind
#: in this test process too, where other tests build the app (its OpenAPI document) without it
PREFIX = "/v1/toy-sums"

#: the one worker runs every queue: a job of another test may be ahead of the toy's
BUSY_S = 240


def status(client, location: str) -> str:
    return client.get(location).json()["status"]


def test_a_plugin_kind_is_posted_run_read_listed_and_its_artifact_served(stack):
    key = f"toy-{uuid.uuid4()}"
    with stack.client() as c:
        response = c.post(PREFIX, json={"numbers": [1, 2, 3.5]},
                          headers={"Idempotency-Key": key})
        assert response.status_code == 202, response.text
        location = response.headers["location"]
        job_id = response.json()["id"]
        assert location == f"{PREFIX}/{job_id}" and response.json()["kind"] == "toy_sum"
        wait_until(lambda: status(c, location) == "completed", BUSY_S, "toy sum done")

        job = c.get(location, headers={"Prefer": "wait=5"}).json()
        assert job["result"] == {"sum": 6.5, "count": 3}
        assert job["progress"] == {"done": 3, "total": 3}
        replay = c.post(PREFIX, json={"numbers": [1, 2, 3.5]}, headers={"Idempotency-Key": key})
        assert replay.status_code == 200 and replay.json()["id"] == job_id
        assert replay.headers["idempotent-replayed"] == "true"

        page = c.get(PREFIX, params={"limit": 200}).json()
        assert job_id in [item["id"] for item in page["items"]]
        assert {item["kind"] for item in page["items"]} == {"toy_sum"}

        csv = c.get(f"{location}/numbers.csv")
        assert csv.status_code == 200 and csv.headers["content-type"].startswith("text/csv")
        assert csv.text == "number\n1.0\n2.0\n3.5\n"
        assert c.get(f"{PREFIX}/{uuid.uuid4()}").status_code == 404


def test_a_plugin_kind_is_checked_at_the_gateway(stack):
    with stack.client() as c:
        response = c.post(PREFIX, json={"numbers": [0, 0]})
    assert response.status_code == 422
    (error,) = response.json()["errors"]
    assert error["field"] == "numbers" and "differ from zero" in error["message"]


def test_a_queued_single_task_job_is_cancelled_and_a_running_one_is_not(stack):
    with stack.client() as c:
        running = c.post(PREFIX, json={"numbers": [1], "pause_s": 4}).headers["location"]
        wait_until(lambda: status(c, running) != "queued", BUSY_S, "the first toy sum started")
        queued = c.post(PREFIX, json={"numbers": [2]}).headers["location"]  # behind it

        cancel = c.delete(queued)
        assert cancel.status_code == 202, cancel.text
        assert cancel.json()["status"] == "cancelled"
        refused = c.delete(running)
        assert refused.status_code == 409, refused.text
        assert "before a worker starts it" in refused.json()["detail"]

        after = c.post(PREFIX, json={"numbers": [3]}).headers["location"]  # behind both
        wait_until(lambda: status(c, after) == "completed", BUSY_S, "the worker past both")
        assert c.delete(running).status_code == 409  # finished
        job = c.get(queued).json()
    assert job["status"] == "cancelled" and job["started_at"] is None and job["result"] is None
