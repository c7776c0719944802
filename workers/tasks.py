"""Tasks: decode the job id, run the job through services, which persists it. A task retries
only for transient errors (database or broker away); model errors are recorded on the job.
A task that may finish its job then lets the fair-share dispatcher send the next job its key
has waiting (services.platform.dispatch)."""

from __future__ import annotations

from services.analyses.runner import (KIND_CASUALTY, KIND_MISSION_SWEEP, KIND_REENTRY,
                                      KIND_SURVIVABILITY, TRANSIENT_ERRORS, compute_casualty,
                                      compute_mission_sweep, compute_reentry,
                                      compute_survivability, guarded, run_job)
from services.analyses import reconcile as job_reconciler
from services.analyses.campaign import jobs as campaign_jobs
from services.optimisation import evaluation, orchestrator, reconcile as reconciler
from services.platform import barrier, dispatch, leases, queue, retention
from services.platform.db import session_scope
from workers.celery_app import app, settings
from workers.limits import time_limits

RETRY = {"autoretry_for": TRANSIENT_ERRORS, "retry_backoff": True, "retry_backoff_max": 60,
         "max_retries": 8}
ANALYSIS = RETRY | time_limits(settings, "analysis")
EVALUATION = RETRY | time_limits(settings, "evaluation")
STEP = RETRY | time_limits(settings, "step")


def _send(task_name: str, *args) -> None:
    queue.send(app, task_name, *args)


def _release_after(job_id: str) -> None:
    dispatch.release_after(settings, job_id, _send)


@app.task(name=queue.MISSION_SWEEP, **ANALYSIS)
def mission_sweep(job_id: str) -> None:
    run_job(settings, job_id, KIND_MISSION_SWEEP, compute_mission_sweep)
    _release_after(job_id)


@app.task(name=queue.REENTRY_ANALYSIS, **ANALYSIS)
def reentry_analysis(job_id: str) -> None:
    run_job(settings, job_id, KIND_REENTRY, compute_reentry)
    _release_after(job_id)


@app.task(name=queue.CASUALTY_ASSESSMENT, **ANALYSIS)
def casualty_assessment(job_id: str) -> None:
    run_job(settings, job_id, KIND_CASUALTY, compute_casualty)
    _release_after(job_id)


@app.task(name=queue.SURVIVABILITY_ANALYSIS, **ANALYSIS)
def survivability_analysis(job_id: str) -> None:
    run_job(settings, job_id, KIND_SURVIVABILITY, compute_survivability)
    _release_after(job_id)


@app.task(name=queue.OPTIMISATION_STEP, **STEP)
def optimisation_step(job_id: str, generation: int) -> None:
    guarded(settings, job_id, lambda: orchestrator.step(settings, job_id, generation, _send))
    _release_after(job_id)


def _evaluate(job_id: str, generation: int, half: str, chunk: int) -> None:
    guarded(settings, job_id,
            lambda: evaluation.evaluate_chunk(settings, job_id, generation, half, chunk, _send))


@app.task(name=queue.EVALUATE_DEMISE, **EVALUATION)
def evaluate_demise(job_id: str, generation: int, half: str, chunk: int) -> None:
    _evaluate(job_id, generation, half, chunk)


@app.task(name=queue.EVALUATE_SURVIVABILITY, **EVALUATION)
def evaluate_survivability(job_id: str, generation: int, half: str, chunk: int) -> None:
    _evaluate(job_id, generation, half, chunk)


@app.task(name=queue.CAMPAIGN_STEP, **STEP)
def campaign_step(job_id: str, wave: int) -> None:
    guarded(settings, job_id, lambda: campaign_jobs.step(settings, job_id, wave, _send))
    _release_after(job_id)


@app.task(name=queue.CAMPAIGN_CHUNK, **EVALUATION)
def campaign_chunk(job_id: str, chunk: int) -> None:
    guarded(settings, job_id, lambda: campaign_jobs.run_chunk(settings, job_id, chunk, _send))


@app.task(name=queue.RECONCILE, ignore_result=True, **time_limits(settings, "step"))
def reconcile() -> dict:
    with session_scope(settings) as session:
        survey = leases.survey(settings, session.connection())
    return (reconciler.reconcile(settings, _send, survey)
            | barrier.reconcile(settings, _send, survey)
            | job_reconciler.reconcile(settings, _send, survey)
            | dispatch.reconcile(settings, _send))


@app.task(name=queue.PURGE, **STEP)
def purge() -> dict:
    """A bounded share of the expired jobs (DEMISURV_RETENTION_DAYS); while more remain it
    sends itself again, behind the steps already queued, rather than hold the worker."""
    if settings.retention_days is None:
        return {}
    purged, more = retention.purge(settings, retention.cutoff(settings.retention_days),
                                   settings.purge_batch, max_batches=1)
    if more:
        _send(queue.PURGE)
    return {"jobs": purged.jobs, "studies": purged.studies}
