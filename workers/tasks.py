"""Tasks: decode the job id, run the job through services, which persists it. A task retries
only for transient errors (database or broker away); model errors are recorded on the job.
A task that may finish its job then lets the fair-share dispatcher send the next job its key
has waiting (services.platform.dispatch)."""

from __future__ import annotations

from services.analyses.runner import (TRANSIENT_ERRORS, compute_casualty, compute_mission_sweep,
                                      compute_reentry, compute_survivability, guarded, run_job)
from services.analyses import campaign_jobs
from services.optimisation import evaluation, orchestrator, reconcile as reconciler
from services.platform import dispatch, queue, retention
from workers.celery_app import app, settings

RETRY = {"autoretry_for": TRANSIENT_ERRORS, "retry_backoff": True, "retry_backoff_max": 60,
         "max_retries": 8}


def _send(task_name: str, *args) -> None:
    queue.send(app, task_name, *args)


def _release_after(job_id: str) -> None:
    dispatch.release_after(settings, job_id, _send)


@app.task(name=queue.MISSION_SWEEP, **RETRY)
def mission_sweep(job_id: str) -> None:
    run_job(settings, job_id, compute_mission_sweep)
    _release_after(job_id)


@app.task(name=queue.REENTRY_ANALYSIS, **RETRY)
def reentry_analysis(job_id: str) -> None:
    run_job(settings, job_id, compute_reentry)
    _release_after(job_id)


@app.task(name=queue.CASUALTY_ASSESSMENT, **RETRY)
def casualty_assessment(job_id: str) -> None:
    run_job(settings, job_id, compute_casualty)
    _release_after(job_id)


@app.task(name=queue.SURVIVABILITY_ANALYSIS, **RETRY)
def survivability_analysis(job_id: str) -> None:
    run_job(settings, job_id, compute_survivability)
    _release_after(job_id)


@app.task(name=queue.OPTIMISATION_STEP, **RETRY)
def optimisation_step(job_id: str, generation: int) -> None:
    guarded(settings, job_id, lambda: orchestrator.step(settings, job_id, generation, _send))
    _release_after(job_id)


def _evaluate(job_id: str, generation: int, half: str, chunk: int) -> None:
    guarded(settings, job_id,
            lambda: evaluation.evaluate_chunk(settings, job_id, generation, half, chunk, _send))


@app.task(name=queue.EVALUATE_DEMISE, **RETRY)
def evaluate_demise(job_id: str, generation: int, half: str, chunk: int) -> None:
    _evaluate(job_id, generation, half, chunk)


@app.task(name=queue.EVALUATE_SURVIVABILITY, **RETRY)
def evaluate_survivability(job_id: str, generation: int, half: str, chunk: int) -> None:
    _evaluate(job_id, generation, half, chunk)


@app.task(name=queue.CAMPAIGN_STEP, **RETRY)
def campaign_step(job_id: str, wave: int) -> None:
    guarded(settings, job_id, lambda: campaign_jobs.step(settings, job_id, wave, _send))
    _release_after(job_id)


@app.task(name=queue.CAMPAIGN_CHUNK, **RETRY)
def campaign_chunk(job_id: str, chunk: int) -> None:
    guarded(settings, job_id, lambda: campaign_jobs.run_chunk(settings, job_id, chunk, _send))


@app.task(name=queue.RECONCILE, ignore_result=True)
def reconcile() -> dict:
    return (reconciler.reconcile(settings, _send) | campaign_jobs.reconcile(settings, _send)
            | dispatch.reconcile(settings, _send))


@app.task(name=queue.PURGE, **RETRY)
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
