"""HTTP behaviour shared by every job resource: 202 + Location, Prefer: wait=N, GET by id,
its files and its Pareto front.

The handlers that may wait (a POST, a GET with ``Prefer: wait``) are ``async`` and take their
database trips to the thread pool; the others are plain functions of a request's session
(``SessionDep``), which FastAPI runs in the thread pool itself."""

from __future__ import annotations

import asyncio
import re
import time
from typing import Annotated, Any

from celery import Celery
from fastapi import Header, HTTPException, Response
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from services.platform import jobs
from services.platform.db import get_autocommit_engine, session_scope
from services.platform.materials import materials
from services.platform.orm import FINAL_STATUSES
from services.optimisation.results import front_csv
from services.platform.queue import queue_of, send
from services.platform.settings import Settings

PreferHeader = Annotated[str | None, Header(description="RFC 7240, e.g. wait=30")]
_WAIT = re.compile(r"(?:^|[,;\s])wait\s*=\s*\"?(\d+(?:\.\d+)?)\"?", re.IGNORECASE)


class JobError(BaseModel):
    type: str
    message: str
    detail: Any = None


class JobResource(BaseModel):
    id: str
    kind: str
    status: str
    created_at: str
    started_at: str | None = None
    finished_at: str | None = None
    attempts: int
    progress: dict | None = None
    input: dict
    result: dict | None = None
    error: JobError | None = None
    links: dict[str, str]


class FrontDesign(BaseModel):
    """One design of a Pareto front: its variables, its objectives and derived metrics
    (MODELS.md 6.4; the CSV's columns), and further figures of the evaluation."""

    model_config = ConfigDict(extra="allow")

    material: str
    tanks: int
    thickness_mm: float
    shape: str
    liquid_mass_fraction: float
    probability_of_no_penetration: float
    tank_mass_kg: float | None = None
    propellant_mass_kg: float | None = None
    mass_ratio: float | None = None
    max_pressure_mpa: float | None = None
    impact_energy_j: float | None = None
    casualty_area_m2: float | None = None
    casualty_expectation: float | None = None


class Front(BaseModel):
    """A completed optimisation's or design-space sweep's front, by increasing LMF."""

    front: list[FrontDesign]
    hypervolume: float


#: ``responses`` of a route that answers JSON (``model``) or CSV with ``Accept: text/csv``.
def json_or_csv(model: type[BaseModel]) -> dict:
    return {200: {"model": model, "content": {"text/csv": {}},
                  "description": "JSON, or CSV with Accept: text/csv"}}


def requested_wait(prefer: str | None, settings: Settings) -> float:
    """Seconds to wait from an RFC 7240 ``Prefer: wait=N`` header, capped by a setting."""
    match = _WAIT.search(prefer or "")
    return min(float(match.group(1)), settings.max_wait_s) if match else 0.0


def resource(job, path: str) -> JobResource:
    study = getattr(job, "study_id", None)  # a study's cell links to its study
    return JobResource(**jobs.job_summary(job),
                       links={"self": path} | ({"study": f"/v1/studies/{study}"} if study else {}))


async def submit(settings: Settings, celery: Celery, kind: str, task: str,
                 job_input: dict, *task_args) -> Any:
    """Create the job, commit it, then enqueue; a broker failure marks the job failed (503).

    One trip to the thread pool for the whole of it: the event loop never blocks on I/O.
    """
    return await run_in_threadpool(_submit, settings, celery, kind, task, job_input, task_args)


def _submit(settings: Settings, celery: Celery, kind: str, task: str, job_input: dict,
            task_args: tuple = ()) -> Any:
    queue_of(task)  # an unknown task name is a bug (500), not the broker being away (503)
    with get_autocommit_engine(settings).connect() as connection:
        job = jobs.create_job(connection, kind, job_input)
    try:
        send(celery, task, job.id, *task_args)
    except Exception as exc:  # kombu raises several types for an unreachable broker
        with session_scope(settings) as session:
            jobs.fail_job(session, job.id, "BrokerUnavailable", f"could not enqueue: {exc}")
        raise HTTPException(503, f"the job queue is unavailable; job {job.id} was not started") \
            from exc
    return job


async def wait_for(settings: Settings, job_id: str, seconds: float) -> None:
    """Poll the job's status until it is final or ``seconds`` have passed (gateway-side only)."""
    deadline = time.monotonic() + seconds
    pause = 0.02
    while time.monotonic() < deadline:
        job = await run_in_threadpool(_read, settings, job_id, None)
        if job is not None and job.status in FINAL_STATUSES:
            return
        await asyncio.sleep(min(pause, max(0.0, deadline - time.monotonic())))
        pause = min(pause * 1.5, 0.25)


async def respond(settings: Settings, job_id: str, kind: str | tuple[str, ...], path: str,
                  wait_s: float, created: bool, job: Any = None) -> Response:
    """The job resource, after waiting up to ``wait_s`` for it to finish. ``job`` is the row
    just created, when there is no need to read it again."""
    headers = {"Location": path}
    if wait_s > 0:
        await wait_for(settings, job_id, wait_s)
        headers["Preference-Applied"] = f"wait={wait_s:g}"
        job = None

    if job is None:
        job = await run_in_threadpool(_read, settings, job_id, kind)
    if job is None:
        raise HTTPException(404, f"no {_name(kind)} with id {job_id}")
    final = job.status in FINAL_STATUSES
    # A POST answers 202 until the job is final; a GET of an existing job is always 200.
    return job_response(job, path, 202 if created and not final else 200, headers)


def job_response(job, path: str, status_code: int = 200,
                 headers: dict[str, str] | None = None) -> Response:
    """The job resource as JSON, serialised once (the routes declare ``response_model``;
    FastAPI does not validate a returned Response a second time)."""
    return Response(resource(job, path).model_dump_json(), media_type="application/json",
                    status_code=status_code, headers={"Location": path} | (headers or {}))


async def check_against_materials(settings: Settings, check, body) -> None:
    """Run a model's semantic checks (``check(body, materials)``, raising InputError -> 422)
    with the material table of this deployment (built-in, file and database)."""
    await run_in_threadpool(_check, settings, check, body)


def scenario_checker(settings: Settings):
    """:func:`check_scenario` with this deployment's limit of samples per design and
    population (a tank scenario's uncertainty block)."""
    from services.analyses.casualty import deployment_population
    from services.optimisation.scenario import check_scenario

    def check(scenario, table) -> None:
        check_scenario(scenario, table, settings.max_robust_samples,
                       deployment_population(settings))
    return check


# Each runs in the thread pool with a session of its own (the event loop never blocks on I/O).

def _read(settings: Settings, job_id: str, kind: str | tuple[str, ...] | None):
    with session_scope(settings) as session:
        return jobs.get_job(session, job_id, kind)


def _check(settings: Settings, check, body) -> None:
    with session_scope(settings) as session:
        check(body, materials(session, settings))


def existing_job(session: Session, job_id: str, kind: str | tuple[str, ...]):
    """The job of that kind, or 404."""
    job = jobs.get_job(session, job_id, kind)
    if job is None:
        raise HTTPException(404, f"no {_name(kind)} with id {job_id}")
    return job


def artifact(session: Session, job_id: str, kind: str | tuple[str, ...], name: str) -> Response:
    """A file the job produced: 404 for an unknown job, 409 while it is not completed."""
    job = existing_job(session, job_id, kind)
    found = jobs.get_artifact(session, job_id, name)
    if found is None:
        raise HTTPException(409, f"the {job.kind} is {job.status}; {name} exists once it has "
                                 "completed")
    return Response(found.content, media_type=found.media_type,
                    headers={"Cache-Control": "public, max-age=31536000, immutable"})


def completed_result(session: Session, job_id: str, kind: str) -> Response:
    """A completed job's result document: 404 for an unknown job, 409 while it is not done."""
    job = existing_job(session, job_id, kind)
    if job.status != "completed":
        raise HTTPException(409, f"the {job.kind} is {job.status}; its result exists once it "
                                 "has completed")
    return JSONResponse(job.result)


def front(session: Session, job_id: str, kind: str, accept: str | None) -> Response:
    """A completed optimisation's or design-space sweep's front: JSON, or CSV when asked."""
    job = existing_job(session, job_id, kind)
    if job.status != "completed":
        raise HTTPException(409, f"the {job.kind} is {job.status}; its front exists once it "
                                 "has completed")
    designs = job.result["front"]
    if accept and "text/csv" in accept:
        return Response(front_csv(designs), media_type="text/csv")
    return JSONResponse({"front": designs, "hypervolume": job.result["hypervolume"]})


def _name(kind: str | tuple[str, ...]) -> str:
    return kind if isinstance(kind, str) else " or ".join(kind)
