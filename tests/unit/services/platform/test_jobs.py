"""Job lifecycle and schema on SQLite (the same code runs on PostgreSQL in integration)."""

from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext

from services.platform import jobs
from services.platform.db import get_engine, session_scope
from services.platform.orm import Base


def test_migrations_create_exactly_the_orm_schema(settings):
    with get_engine(settings).connect() as connection:
        assert compare_metadata(MigrationContext.configure(connection), Base.metadata) == []


def test_a_job_goes_queued_running_completed_and_stays_completed(settings):
    url = settings
    with session_scope(url) as s:
        job_id = jobs.create_job(s, "mission_sweep", {"a": 1}).id
    with session_scope(url) as s:
        assert jobs.get_job(s, job_id).status == "queued"
        assert jobs.start_job(s, job_id).status == "running"
        assert jobs.complete_job(s, job_id, {"answer": 42})
        # a redelivered task can neither restart nor overwrite a finished job
        assert jobs.start_job(s, job_id) is None
        assert not jobs.complete_job(s, job_id, {"answer": 0})
        assert not jobs.fail_job(s, job_id, "X", "late failure")
    with session_scope(url) as s:
        job = jobs.get_job(s, job_id)
        assert (job.status, job.result, job.error, job.attempts) == ("completed", {"answer": 42}, None, 1)
        assert job.started_at <= job.finished_at


def test_a_redelivered_running_job_counts_a_second_attempt(settings):
    url = settings
    with session_scope(url) as s:
        job_id = jobs.create_job(s, "mission_sweep", {}).id
        jobs.start_job(s, job_id)
        assert jobs.start_job(s, job_id).attempts == 2


def test_a_failed_job_records_why_and_no_result(settings):
    url = settings
    with session_scope(url) as s:
        job_id = jobs.create_job(s, "mission_sweep", {}).id
        jobs.start_job(s, job_id)
        assert jobs.fail_job(s, job_id, "ValueError", "altitude out of range")
    with session_scope(url) as s:
        job = jobs.get_job(s, job_id)
        assert job.status == "failed" and job.result is None
        assert job.error == {"type": "ValueError", "message": "altitude out of range", "detail": None}


def test_get_job_checks_the_kind(settings):
    with session_scope(settings) as s:
        job_id = jobs.create_job(s, "mission_sweep", {}).id
        assert jobs.get_job(s, job_id, "optimisation") is None
        assert jobs.get_job(s, job_id, "mission_sweep") is not None


def test_a_single_task_job_is_cancelled_until_a_worker_starts_it(settings):
    with session_scope(settings) as s:
        queued = jobs.create_job(s, "reentry_analysis", {}).id
        started = jobs.create_job(s, "reentry_analysis", {}).id
        jobs.start_job(s, started)
        assert jobs.cancel_unstarted(s, queued)
        assert not jobs.cancel_unstarted(s, started)  # no boundary to stop at: it runs on
        # a worker that takes the cancelled one's message finds it final
        assert jobs.start_job(s, queued) is None
    with session_scope(settings) as s:
        job = jobs.get_job(s, queued)
        assert (job.status, job.started_at, job.cancel_requested) == ("cancelled", None, True)
        assert jobs.get_job(s, started).status == "running"
        assert not jobs.cancel_unstarted(s, queued)  # final already
