"""Task leases: which work is running, and on a live process.

A worker that starts a unit of work (a single-task job, an evaluation task, a campaign chunk)
counts the start on the unit's row (``attempts``, ``started_at``) and takes a PostgreSQL
advisory lock keyed by the unit, in one statement on a connection of its own; it releases the
lock when the unit is over. The lock lives as long as that connection: a worker killed with
SIGKILL (or by the kernel for memory) loses its connection and with it the lock at once, while
a slow worker keeps it however long it computes. Nothing is renewed, so a lease costs nothing
while the task runs; taking it is one round trip (its commit does not wait for the disk).

The reconciler reads the held locks in one query (:func:`held`) and tells each outstanding unit
apart (:func:`verdict`): running (held), died (started since it was last sent and not held:
send it again, or fail its job after ``max_task_attempts`` deaths), lost (sent, never started,
and not in the broker) or queued. A unit sent twice runs once: the second delivery finds it done,
or held, and does nothing.

SQLite (embedded mode) has no advisory locks: a unit started and not done is taken for dead
after ``reconcile_stale_s``, as a staleness guess.
"""

from __future__ import annotations

import hashlib
import logging
import os
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime, timedelta
from typing import Iterator

from sqlalchemy import Table, and_, bindparam, func, select, text, update
from sqlalchemy.engine import Connection, Engine

from services.platform.db import get_engine
from services.platform.orm import Job, UTCDateTime, utcnow
from services.platform.queue import BrokerContents
from services.platform.settings import Settings

log = logging.getLogger(__name__)

_jobs = Job.__table__

_HELD = text("SELECT (classid::bigint << 32) | objid::bigint FROM pg_locks "
             "WHERE locktype = 'advisory' AND objsubid = 1 AND granted "
             "AND database = (SELECT oid FROM pg_database WHERE datname = current_database())")


def lock_key(name: str) -> int:
    """The advisory lock key of a unit: 64 bits of its name's hash, signed as PostgreSQL's
    bigint (pg_locks shows them unsigned: :func:`held` maps them back)."""
    return int.from_bytes(hashlib.blake2b(name.encode(), digest_size=8).digest(), "big",
                          signed=True)


@dataclass(frozen=True)
class Unit:
    """A unit of work: ``kind`` names it for people and fault injection, ``name`` identifies it
    (its lock key is the name's hash), ``table`` holds its row and ``row`` is that row's
    primary key (bound parameters of the statements below)."""
    kind: str
    name: str
    table: Table
    row: dict

    @property
    def key(self) -> int:
        return lock_key(self.name)


def job_unit(job_id: str, kind: str) -> Unit:
    return Unit(kind, f"job:{job_id}", _jobs, {"p_id": job_id})


# a multi-task kind's units are made by its barrier (services.platform.barrier.Barrier.lease)


def _row_of(table: Table):
    """The primary key of ``table``'s row as bound parameters (``p_<column>``)."""
    return and_(*(column == bindparam(f"p_{column.name}") for column in table.primary_key))


def _claim_statement(table: Table, postgres: bool):
    """Count the start of a unit if it is still to do; on PostgreSQL only if this connection
    takes its lock (tried last: PostgreSQL finds the row by its primary key first)."""
    now = bindparam("p_now", type_=UTCDateTime)
    if table is _jobs:
        todo = _jobs.c.status.in_(("queued", "running"))
        values = {"status": "running", "attempts": _jobs.c.attempts + 1, "updated_at": now,
                  "started_at": func.coalesce(_jobs.c.started_at, now)}
    else:  # a task of a job still running (a failed job's leftover messages do nothing)
        todo = and_(table.c.done.is_(False), select(_jobs.c.id).where(
            _jobs.c.id == table.c.job_id, _jobs.c.status.in_(("queued", "running"))).exists())
        values = {"attempts": table.c.attempts + 1, "started_at": now}
    condition = and_(_row_of(table), todo)
    if postgres:
        condition = and_(condition, func.pg_try_advisory_lock(bindparam("p_key")))
    return update(table).where(condition).values(**values).returning(table.c.attempts)


# built once per table (composing statements costs more CPU than PostgreSQL takes to run them)
_CLAIMS: dict[tuple[str, bool], object] = {}
_UNCOUNTS: dict[str, object] = {}


def _claim(table: Table, postgres: bool):
    found = _CLAIMS.get((table.name, postgres))
    if found is None:
        found = _CLAIMS.setdefault((table.name, postgres), _claim_statement(table, postgres))
    return found


def _uncount_statement(table: Table):
    found = _UNCOUNTS.get(table.name)
    if found is None:
        found = _UNCOUNTS.setdefault(table.name, update(table).where(_row_of(table))
                                     .values(attempts=table.c.attempts - 1))
    return found
_UNLOCK_ALL = text("SELECT pg_advisory_unlock_all()")


_lease_engines: dict[Engine, Engine] = {}


def _lease_engine(settings: Settings) -> Engine:
    # autocommit on the redoable engine: each claim commits on its own, without waiting for the
    # disk (a claim lost in a database crash costs at most a duplicate run, never a wrong one)
    engine = get_engine(settings, redoable=True)
    found = _lease_engines.get(engine)
    if found is None:
        found = _lease_engines.setdefault(
            engine, engine.execution_options(isolation_level="AUTOCOMMIT"))
    return found


@contextmanager
def hold(settings: Settings, unit: Unit) -> Iterator[int | None]:
    """Run a unit under its lease: yields the unit's attempts including this one, or None when
    it is done already or running elsewhere (a duplicate message: do nothing). An exception
    leaving the block un-counts the start (the process did not die); the lease ends with the
    block."""
    engine = _lease_engine(settings)
    postgres = engine.dialect.name == "postgresql"
    with engine.connect() as connection:
        attempts = connection.execute(_claim(unit.table, postgres), unit.row | {
            "p_now": utcnow(), "p_key": unit.key}).scalar()
        try:
            yield attempts
        except BaseException:
            if attempts is not None:
                _uncount(connection, unit)
            raise
        finally:
            if postgres:  # also a lock taken by a claim that matched no row
                connection.execute(_UNLOCK_ALL)


def _uncount(connection: Connection, unit: Unit) -> None:
    try:
        connection.execute(_uncount_statement(unit.table), unit.row)
    except Exception:  # the database went away: the start stays counted
        log.warning("could not un-count the start of %s", unit.name, exc_info=True)


def inject_fault(settings: Settings, unit: Unit) -> None:
    """Test-only (settings.test_fault), called where a unit's work starts: SIGKILL this process,
    allocate (and free) that many MB, or sleep, in a unit of the kind named. Off unless the
    setting is given."""
    if not settings.test_fault:
        return
    action, kind = settings.test_fault.split(":", 1)
    if kind != unit.kind:
        return
    if action == "kill":
        log.warning("test_fault: killing this worker in %s", unit.name)
        os.kill(os.getpid(), signal.SIGKILL)
    if action.startswith("alloc="):
        log.warning("test_fault: allocating %s MB in %s", action[6:], unit.name)
        del bytearray(int(action[6:]) * 1024 * 1024)[:]  # calloc'd: untouched pages
        return
    seconds = float(action.removeprefix("sleep="))
    log.warning("test_fault: sleeping %s s in %s", seconds, unit.name)
    time.sleep(seconds)


def held(connection: Connection) -> set[int] | None:
    """The lock keys of every unit running now (PostgreSQL); None where there are no leases."""
    if connection.dialect.name != "postgresql":
        return None
    return {k - (1 << 64) if k >= 1 << 63 else k for k in connection.execute(_HELD).scalars()}


RUNNING, DIED, LOST, QUEUED = "running", "died", "lost", "queued"


def verdict(settings: Settings, running: set[int] | None, unit: Unit, sent_at: datetime,
            started_at: datetime | None, in_broker, now: datetime) -> str:
    """What became of an outstanding unit (module docstring). ``in_broker()`` says whether its
    message may still be in the broker (None: cannot tell); it is asked only when it matters."""
    started = started_at is not None and started_at >= sent_at
    if running is None:  # no leases: staleness
        last = started_at if started else sent_at
        if last >= now - timedelta(seconds=settings.reconcile_stale_s):
            return RUNNING if started else QUEUED
        return DIED if started else LOST
    if unit.key in running or (started and started_at >= now):
        return RUNNING  # (started after the pass read the leases: it cannot tell yet)
    if started:
        return DIED
    if sent_at < now - timedelta(seconds=settings.reconcile_stale_s):
        return LOST
    if sent_at < now - timedelta(seconds=settings.reconcile_lost_s) and in_broker() is False:
        return LOST
    return QUEUED


def died_reason(unit: Unit, attempts: int) -> str:
    return (f"its worker process died {attempts} times while running {unit.kind} "
            f"({unit.name}): killed for memory or time, or crashed; not sent again")


@dataclass
class Survey:
    """One reconcile pass's view of the running work: the units held (None: no leases), what
    the broker holds, and the pass's clock."""
    settings: Settings
    running: set[int] | None
    broker: BrokerContents
    now: datetime

    def verdict(self, unit: Unit, job_id: str, sent_at: datetime,
                started_at: datetime | None) -> str:
        return verdict(self.settings, self.running, unit, sent_at, started_at,
                       lambda: self.broker.holds_job(job_id), self.now)

    def due(self, job_id: str, since: datetime) -> bool:
        """A step due since ``since`` and not sent (a hand-off lost with the broker or its
        worker): its job has no message in the broker after ``reconcile_lost_s``, or it is
        ``reconcile_stale_s`` old. A step sent twice does nothing the second time."""
        if since < self.now - timedelta(seconds=self.settings.reconcile_stale_s):
            return True
        return (since < self.now - timedelta(seconds=self.settings.reconcile_lost_s)
                and self.broker.holds_job(job_id) is False)


def survey(settings: Settings, connection: Connection) -> Survey:
    now = utcnow()  # before the leases are read: a unit started later is judged next pass
    return Survey(settings, held(connection), BrokerContents(settings), now)
