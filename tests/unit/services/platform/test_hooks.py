"""Completion hooks (services.platform.hooks): the hooks of a finished job's kind run, in the
order registered, each once, with the job's final status; their messages come back in order."""

import pytest

from services.platform import hooks, jobs
from services.platform.db import session_scope


@pytest.fixture
def registered(monkeypatch):
    monkeypatch.setattr(hooks, "_hooks", {})  # the test's own registry
    return hooks


def test_the_hooks_of_the_jobs_kind_run_in_order_with_its_final_status(settings, registered):
    seen = []
    registered.on_finish("toy", lambda s, job: seen.append(("first", job.status)) or [("a", 1)])
    registered.on_finish("toy", lambda s, job: seen.append(("second", job.status)) or [("b",)])
    registered.on_finish("other", lambda s, job: seen.append(("other", job.status)) or [("c",)])
    with session_scope(settings) as session:
        job = jobs.create_job(session, "toy", {})
        session.commit()
        loaded = jobs.get_job(session, job.id)  # loaded running: the hook must see it final
        assert jobs.complete_job(session, job.id, {"ok": True}, commit=False)
        messages = registered.job_finished(session, loaded)
    assert seen == [("first", "completed"), ("second", "completed")]
    assert messages == [("a", 1), ("b",)]


def test_a_hook_registered_twice_runs_once(settings, registered):
    calls = []

    def hook(session, job):
        calls.append(job.id)
        return []

    registered.on_finish("toy", hook)
    registered.on_finish("toy", hook)
    with session_scope(settings) as session:
        job = jobs.create_job(session, "toy", {})
        jobs.cancel_job(session, job.id)
        assert registered.job_finished(session, jobs.get_job(session, job.id)) == []
    assert calls == [job.id]


def test_a_kind_without_hooks_asks_for_nothing(settings, registered):
    with session_scope(settings) as session:
        job = jobs.create_job(session, "toy", {})
        jobs.fail_job(session, job.id, "X", "why")
        assert registered.job_finished(session, jobs.get_job(session, job.id)) == []


def test_a_job_finished_without_commit_is_final_only_once_its_caller_commits(settings):
    with session_scope(settings) as session:
        job = jobs.create_job(session, "toy", {})
        session.commit()
        assert jobs.cancel_job(session, job.id, commit=False)
        session.rollback()  # the hook failed: the job is not cancelled either
        assert jobs.get_job(session, job.id).status == "queued"
