"""The reconciler: every few seconds (the orchestrator worker's beat) it re-sends what running
optimisation jobs are missing, so a job whose worker died or whose broker lost its messages
finishes with the same front: evaluation tasks whose worker died or whose message was lost
(their leases tell, services.platform.leases), a hand-off whose step was lost, a step that
never ran. A study's cells not yet released are not its business (the studies' own beat,
services.optimisation.study.reconcile, releases them)."""

from __future__ import annotations

from sqlalchemy import or_, select

from services.optimisation.job_input import KINDS
from services.platform import leases
from services.platform.db import session_scope
from services.platform.jobs import fail_job
from services.platform.orm import EvaluationTask, Job, OptimisationGeneration, Study
from services.platform.queue import EVALUATE_TASKS, OPTIMISATION_STEP, Send
from services.platform.settings import Settings


def reconcile(settings: Settings, send: Send, survey: leases.Survey) -> dict[str, int]:
    """Re-send what running jobs are missing: tasks whose worker died or whose message was lost
    (services.platform.leases), lost hand-offs, lost steps; fail a job whose task killed its
    worker ``max_task_attempts`` times."""
    counts = {"tasks": 0, "steps": 0}
    with session_scope(settings, redoable=True) as session:
        active = session.scalars(select(Job).outerjoin(Study, Study.id == Job.study_id).where(
            Job.kind.in_(KINDS),
            Job.status.in_(("queued", "running")),
            or_(Job.study_id.is_(None), Job.study_cell < Study.released),
            # a job the fair share holds is the dispatcher's (services.platform.dispatch)
            or_(Job.status != "queued", Job.dispatched_at.is_not(None),
                Job.study_id.is_not(None)))).all()
        for job in active:
            latest = session.scalars(select(OptimisationGeneration).where(
                OptimisationGeneration.job_id == job.id)
                .order_by(OptimisationGeneration.generation.desc()).limit(1)).first()
            if latest is None or latest.status == "final" or job.cancel_requested:
                if survey.due(job.id, job.updated_at):
                    send(OPTIMISATION_STEP, job.id, latest.generation if latest else 0)
                    counts["steps"] += 1
                continue
            if latest.status == "evaluated":
                if survey.due(job.id, latest.evaluated_at or latest.created_at):
                    send(OPTIMISATION_STEP, job.id, latest.generation + 1)
                    counts["steps"] += 1
                continue
            # evaluating: its undone tasks (the count reaches 0 with the last one's commit)
            outstanding = session.scalars(select(EvaluationTask).where(
                EvaluationTask.job_id == job.id, EvaluationTask.generation == latest.generation,
                EvaluationTask.done.is_(False))).all()
            again = []
            for task in outstanding:
                unit = leases.evaluation_unit(job.id, task.generation, task.kind, task.chunk)
                state = survey.verdict(unit, job.id, task.sent_at, task.started_at)
                if state == leases.DIED and task.attempts >= settings.max_task_attempts:
                    fail_job(session, job.id, "WorkerLost", leases.died_reason(unit,
                                                                               task.attempts))
                    again = []
                    break
                if state in (leases.DIED, leases.LOST):
                    task.sent_at = survey.now
                    again.append(task)
            session.commit()
            for task in again:
                send(EVALUATE_TASKS[task.kind], job.id, task.generation, task.kind, task.chunk)
                counts["tasks"] += 1
    return counts
