"""Retention: jobs finished before a cutoff are deleted with everything that belongs to them.

Every table that refers to a job does so with ``ON DELETE CASCADE`` (artifacts, generations,
evaluation tasks, campaign waves and chunks; a unit test holds every such foreign key to it), so
deleting the job row deletes its records. A study's cells and its artifacts (its plots,
``study_artifacts``, whose foreign key cascades too) go with their study, and only together: a
study is deleted once every one of its cells finished before the cutoff, and a cell is never
deleted alone. The design cache (``design_evaluations``) is keyed by scenario,
not by job, and is kept.

The work goes in bounded transactions: at most ``batch`` jobs of their own, or one study (at
most ``max_study_cells`` cells), per transaction, so that a purge never holds long locks and a
purge task never occupies the orchestrator's worker for long.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta

from sqlalchemy import delete, exists, func, not_, or_, select
from sqlalchemy.orm import Session

from services.platform.db import session_scope
from services.platform.orm import FINAL_STATUSES, Job, Study, utcnow
from services.platform.settings import Settings


@dataclass
class Purged:
    jobs: int = 0  # jobs of their own
    studies: int = 0  # studies, each with its cells

    def __add__(self, other: Purged) -> Purged:
        return Purged(self.jobs + other.jobs, self.studies + other.studies)


def cutoff(retention_days: float, now: datetime | None = None) -> datetime:
    return (now or utcnow()) - timedelta(days=retention_days)


def _expired_jobs(before: datetime):
    return (select(Job.id).where(Job.status.in_(FINAL_STATUSES), Job.finished_at < before,
                                 Job.study_id.is_(None)))


def _expired_studies(before: datetime):
    """Studies whose every cell is final and finished before the cutoff."""
    unfinished_cell = exists().where(
        Job.study_id == Study.id,
        or_(Job.status.not_in(FINAL_STATUSES), Job.finished_at.is_(None),
            Job.finished_at >= before))
    return select(Study.id).where(Study.created_at < before, not_(unfinished_cell))


def purge_batch(session: Session, before: datetime, batch: int) -> Purged:
    """One transaction: up to ``batch`` expired jobs of their own and one expired study."""
    ids = session.scalars(_expired_jobs(before).order_by(Job.finished_at).limit(batch)).all()
    if ids:
        session.execute(delete(Job).where(Job.id.in_(ids)))
    study = session.scalars(_expired_studies(before).limit(1)).first()
    if study is not None:
        session.execute(delete(Study).where(Study.id == study))
    session.commit()
    return Purged(len(ids), int(study is not None))


def purge(settings: Settings, before: datetime, batch: int, max_batches: int | None = None
          ) -> tuple[Purged, bool]:
    """Batches until nothing expired is left (or ``max_batches``); the total, and whether
    expired work may remain (a batch came back full)."""
    total, more, done = Purged(), True, 0
    while more and (max_batches is None or done < max_batches):
        with session_scope(settings) as session:
            purged = purge_batch(session, before, batch)
        total, done = total + purged, done + 1
        more = purged.jobs == batch or purged.studies == 1
    return total, more


def expired(session: Session, before: datetime) -> Purged:
    """What a purge would delete (for ``demisurv purge --dry-run``)."""
    count = func.count()
    return Purged(session.scalar(select(count).select_from(_expired_jobs(before).subquery())),
                  session.scalar(select(count).select_from(_expired_studies(before).subquery())))
