"""Tasks: decode the job id, run the job through services, which persists it. A task retries
only for transient errors (database or broker away); model errors are recorded on the job."""

from __future__ import annotations

from services.optimisation import orchestrator as optimisation
from services.analyses.runner import (TRANSIENT_ERRORS, compute_mission_sweep, compute_reentry,
                               compute_survivability, guarded, run_job)
from services.platform.queue import send
from workers.celery_app import app

RETRY = {"autoretry_for": TRANSIENT_ERRORS, "retry_backoff": True, "retry_backoff_max": 60,
         "max_retries": 8}


@app.task(name="demisurv.orchestrator.mission_sweep", **RETRY)
def mission_sweep(job_id: str) -> None:
    run_job(job_id, compute_mission_sweep)


@app.task(name="demisurv.demise.reentry_analysis", **RETRY)
def reentry_analysis(job_id: str) -> None:
    run_job(job_id, compute_reentry)


@app.task(name="demisurv.survivability.survivability_analysis", **RETRY)
def survivability_analysis(job_id: str) -> None:
    run_job(job_id, compute_survivability)


def _send(task_name: str, *args) -> None:
    send(app, task_name, *args)


@app.task(name="demisurv.orchestrator.optimisation_step", **RETRY)
def optimisation_step(job_id: str, generation: int) -> None:
    guarded(job_id, lambda: optimisation.step(job_id, generation, _send))


@app.task(name="demisurv.demise.evaluate_designs", **RETRY)
def evaluate_demise(job_id: str, generation: int, half: str, chunk: int) -> None:
    guarded(job_id, lambda: optimisation.evaluate_chunk(job_id, generation, half, chunk, _send))


@app.task(name="demisurv.survivability.evaluate_designs", **RETRY)
def evaluate_survivability(job_id: str, generation: int, half: str, chunk: int) -> None:
    guarded(job_id, lambda: optimisation.evaluate_chunk(job_id, generation, half, chunk, _send))


@app.task(name="demisurv.orchestrator.reconcile", ignore_result=True)
def reconcile() -> dict:
    return optimisation.reconcile(_send)
