"""The reconciler: every few seconds (the orchestrator worker's beat) it re-sends what running
optimisation jobs are missing, so a job whose worker died or whose broker lost its messages
finishes with the same front: evaluation tasks outstanding for longer than
``reconcile_stale_s``, a hand-off whose step was lost, a step that never ran."""

from __future__ import annotations

from datetime import timedelta

from sqlalchemy import select

from services.optimisation.job_input import KINDS
from services.platform.db import session_scope
from services.platform.orm import EvaluationTask, Job, OptimisationGeneration, utcnow
from services.platform.queue import EVALUATE_TASKS, OPTIMISATION_STEP, Send
from services.platform.settings import Settings


def reconcile(settings: Settings, send: Send, stale_s: float | None = None) -> dict[str, int]:
    """Re-send what running jobs are missing: stale tasks, lost hand-offs, lost steps."""
    stale_s = settings.reconcile_stale_s if stale_s is None else stale_s
    cutoff = utcnow() - timedelta(seconds=stale_s)
    counts = {"tasks": 0, "steps": 0}
    with session_scope(settings, redoable=True) as session:
        active = session.scalars(select(Job).where(
            Job.kind.in_(KINDS),
            Job.status.in_(("queued", "running")))).all()
        for job in active:
            latest = session.scalars(select(OptimisationGeneration).where(
                OptimisationGeneration.job_id == job.id)
                .order_by(OptimisationGeneration.generation.desc()).limit(1)).first()
            if latest is None or latest.status == "final" or job.cancel_requested:
                if job.updated_at < cutoff:
                    send(OPTIMISATION_STEP, job.id, latest.generation if latest else 0)
                    counts["steps"] += 1
                continue
            if latest.status == "evaluated":
                if (latest.evaluated_at or latest.created_at) < cutoff:
                    send(OPTIMISATION_STEP, job.id, latest.generation + 1)
                    counts["steps"] += 1
                continue
            # evaluating: its undone tasks (the count reaches 0 with the last one's commit)
            outstanding = session.scalars(select(EvaluationTask).where(
                EvaluationTask.job_id == job.id, EvaluationTask.generation == latest.generation,
                EvaluationTask.done.is_(False))).all()
            for task in outstanding:
                if task.sent_at < cutoff:
                    task.sent_at = utcnow()
                    session.commit()
                    send(EVALUATE_TASKS[task.kind], job.id, task.generation, task.kind, task.chunk)
                    counts["tasks"] += 1
    return counts
