"""Task leases: what the reconciler concludes of an outstanding unit, and a lease's count of
starts (on SQLite; the PostgreSQL locks are exercised in tests/integration/test_fault_tolerance.py)."""

from datetime import timedelta

import pytest

from services.platform import jobs, leases
from services.platform.barrier import GENERATIONS
from services.platform.db import session_scope
from services.platform.orm import Job, utcnow

NOW = utcnow()
UNIT = leases.job_unit("j", "reentry_analysis")


def verdict(settings, running, sent_s_ago, started_s_ago=None, in_broker=None):
    started = None if started_s_ago is None else NOW - timedelta(seconds=started_s_ago)
    return leases.verdict(settings, running, UNIT, NOW - timedelta(seconds=sent_s_ago), started,
                          lambda: in_broker, NOW)


def test_a_unit_whose_lease_is_held_is_running_however_long_ago_it_started(settings):
    assert verdict(settings, {UNIT.key}, 3600, 3599) == leases.RUNNING


def test_a_unit_started_since_it_was_sent_and_not_held_died_at_once(settings):
    assert verdict(settings, set(), 0.5, 0.1) == leases.DIED


def test_a_unit_started_after_the_pass_read_the_leases_is_not_taken_for_dead(settings):
    assert verdict(settings, set(), 0.5, -0.01) == leases.RUNNING


def test_a_unit_not_started_and_not_in_the_broker_is_lost_after_the_lost_bound(settings):
    assert verdict(settings, set(), settings.reconcile_lost_s + 1, in_broker=False) == leases.LOST
    assert verdict(settings, set(), settings.reconcile_lost_s - 1, in_broker=False) == \
        leases.QUEUED


def test_a_unit_whose_job_has_a_message_in_the_broker_stays_queued(settings):
    assert verdict(settings, set(), settings.reconcile_lost_s + 1, in_broker=True) == \
        leases.QUEUED
    assert verdict(settings, set(), settings.reconcile_lost_s + 1, in_broker=None) == \
        leases.QUEUED


def test_a_unit_not_started_for_the_stale_bound_is_lost_whatever_the_broker_says(settings):
    assert verdict(settings, set(), settings.reconcile_stale_s + 1, in_broker=True) == \
        leases.LOST


def test_without_leases_a_started_unit_dies_only_after_the_stale_bound(settings):
    assert verdict(settings, None, 60, 1) == leases.RUNNING
    assert verdict(settings, None, 60, settings.reconcile_stale_s + 1) == leases.DIED


def test_lock_keys_are_signed_64_bit_and_differ_per_unit():
    keys = {GENERATIONS.lease("j", {"generation": g, "kind": "demise", "chunk": c}).key
            for g in range(50) for c in range(8)}
    assert len(keys) == 400
    assert all(-(1 << 63) <= k < (1 << 63) for k in keys)


def test_a_lease_counts_each_start_and_refuses_a_finished_job(settings):
    with session_scope(settings) as session:
        job = jobs.create_job(session, "reentry_analysis", {})
        session.commit()
    unit = leases.job_unit(job.id, "reentry_analysis")
    with leases.hold(settings, unit) as attempts:
        assert attempts == 1
    with leases.hold(settings, unit) as attempts:
        assert attempts == 2
        with session_scope(settings) as session:
            jobs.complete_job(session, job.id, {})
    with leases.hold(settings, unit) as attempts:
        assert attempts is None


def test_an_exception_leaving_a_lease_uncounts_its_start(settings):
    with session_scope(settings) as session:
        job = jobs.create_job(session, "reentry_analysis", {})
        session.commit()
    unit = leases.job_unit(job.id, "reentry_analysis")
    with pytest.raises(ConnectionError):
        with leases.hold(settings, unit):
            raise ConnectionError("the database went away")
    with session_scope(settings) as session:
        row = session.get(Job, job.id)
        assert row.status == "running" and row.attempts == 0
