"""Fair share: a key has at most quota_running_jobs jobs sent to the workers; the others wait
in the database and go out, oldest first, as its running ones finish."""

from fastapi.testclient import TestClient
from sqlalchemy import select

from api.main import create_app
from services.platform import dispatch, jobs
from services.platform.db import session_scope
from services.platform.keys import create_key
from services.platform.orm import Job
from services.platform.queue import first_task

MISSION_SWEEP, _ = first_task("mission_sweep")

SWEEP = {"spacecraft_mass_kg": [1000], "lifetime_years": [5], "altitude_km": [800]}


def submit(settings, token, count):
    app = create_app(settings)
    with TestClient(app, headers={"Authorization": f"Bearer {token}"}) as client:
        return [client.post("/v1/sweeps", json=SWEEP).json()["id"] for _ in range(count)]


def dispatched(settings, ids):
    with session_scope(settings) as session:
        rows = session.execute(select(Job.id, Job.dispatched_at).where(Job.id.in_(ids))).all()
    return {r.id: r.dispatched_at is not None for r in rows}


def test_beyond_its_share_a_keys_jobs_wait_and_another_keys_job_goes_out(settings):
    s = settings.model_copy(update={"auth": True, "quota_running_jobs": 2})
    with session_scope(s) as session:
        alice, bob = create_key(session, "alice"), create_key(session, "bob")
    backlog = submit(s, alice, 5)
    sent = dispatched(s, backlog)
    assert [sent[i] for i in backlog] == [True, True, False, False, False]
    (bobs,) = submit(s, bob, 1)
    assert dispatched(s, [bobs]) == {bobs: True}


def test_a_finished_job_releases_the_oldest_waiting_job_of_its_key(settings):
    s = settings.model_copy(update={"auth": True, "quota_running_jobs": 2})
    with session_scope(s) as session:
        alice = create_key(session, "alice")
    backlog = submit(s, alice, 4)
    with session_scope(s) as session:
        jobs.start_job(session, backlog[0])
        jobs.complete_job(session, backlog[0], {"done": True})
    sent = []
    dispatch.release_after(s, backlog[0], lambda *message: sent.append(message))
    assert sent == [(MISSION_SWEEP, backlog[2])]
    assert dispatched(s, backlog)[backlog[2]] and not dispatched(s, backlog)[backlog[3]]
    dispatch.release_after(s, backlog[1], lambda *message: sent.append(message))  # not final
    assert len(sent) == 1


def test_the_reconciler_releases_what_a_lost_release_left_waiting(settings):
    s = settings.model_copy(update={"auth": True, "quota_running_jobs": 1})
    with session_scope(s) as session:
        alice = create_key(session, "alice")
    first, second = submit(s, alice, 2)
    with session_scope(s) as session:
        jobs.fail_job(session, first, "Killed", "the worker died")
    sent = []
    assert dispatch.reconcile(s, lambda *message: sent.append(message)) == {"released": 1}
    assert sent == [(MISSION_SWEEP, second)]


def test_cancelling_a_waiting_job_cancels_it_at_once(settings):
    s = settings.model_copy(update={"auth": True, "quota_running_jobs": 1})
    with session_scope(s) as session:
        alice = create_key(session, "alice")
    _, waiting = submit(s, alice, 2)
    with session_scope(s) as session:
        assert jobs.request_cancel(session, waiting)
        assert jobs.get_job(session, waiting).status == "cancelled"
