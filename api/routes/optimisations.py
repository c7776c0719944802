from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Header, HTTPException, Response
from pydantic import BaseModel

from api.auth import PrincipalDep
from api.deps import CeleryDep, SessionDep, SettingsDep
from api.jobs_http import (CursorQuery, Front, IdempotencyHeader, JobPage, JobResource,
                           LimitQuery, PreferHeader, artifact, check_against_materials,
                           evaluations, existing_job, front, job_page, job_response, json_or_csv,
                           requested_wait, respond, scenario_checker, submit, within_quota)
from api.problems import JOB_PROBLEM_RESPONSES
from services.optimisation.job_input import KIND_OPTIMISATION, job_input
from services.optimisation.results import generations
from services.optimisation.scenario import Scenario
from services.platform import jobs

router = APIRouter(prefix="/v1/optimisations", tags=["optimisation"])
NOT_DONE = {404: {"description": "unknown id"}, 409: {"description": "not completed"}}


@router.post("", status_code=202, response_model=JobResource,
             summary="Optimise the tank design of a scenario (NSGA-II, distributed)",
             responses={**JOB_PROBLEM_RESPONSES,
                        200: {"description": "done within Prefer: wait"}})
async def post_optimisation(body: Scenario, settings: SettingsDep, celery: CeleryDep,
                            principal: PrincipalDep, prefer: PreferHeader = None,
                            idempotency_key: IdempotencyHeader = None) -> Response:
    within_quota(settings, "evaluations", evaluations(body), "population x generations")
    await check_against_materials(settings, scenario_checker(settings), body, principal)
    job, replayed = await submit(settings, celery, principal, KIND_OPTIMISATION,
                                 job_input(body.model_dump(mode="json")), router.prefix,
                                 idempotency_key)
    return await respond(settings, job.id, KIND_OPTIMISATION, f"{router.prefix}/{job.id}",
                         requested_wait(prefer, settings), created=True, job=job,
                         replayed=replayed)


@router.get("", response_model=JobPage,
            summary="The key's optimisations (an admin's: all), newest first, a page at a time")
def list_optimisations(session: SessionDep, principal: PrincipalDep, limit: LimitQuery = 50,
                       cursor: CursorQuery = None) -> JobPage:
    return job_page(session, (KIND_OPTIMISATION,), principal, router.prefix, limit, cursor)


@router.get("/{job_id}", response_model=JobResource,
            summary="Status, generation k of N, evaluations, cache hits, hypervolume so far",
            responses={404: {"description": "unknown id"}})
async def get_optimisation(job_id: str, settings: SettingsDep, principal: PrincipalDep,
                           prefer: PreferHeader = None) -> Response:
    return await respond(settings, job_id, KIND_OPTIMISATION, f"{router.prefix}/{job_id}",
                         requested_wait(prefer, settings), created=False,
                         scope=principal.scope)


@router.get("/{job_id}/front", summary="The Pareto front (JSON, or CSV with Accept: text/csv)",
            responses={**NOT_DONE, **json_or_csv(Front)})
def get_front(job_id: str, session: SessionDep, principal: PrincipalDep,
              accept: Annotated[str | None, Header()] = None) -> Response:
    return front(session, job_id, KIND_OPTIMISATION, accept, principal.scope)


@router.get("/{job_id}/front.png", response_class=Response, summary="The front plotted (PNG)",
            responses={**NOT_DONE, 200: {"content": {"image/png": {}}}})
def get_front_png(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    return artifact(session, job_id, KIND_OPTIMISATION, "front.png", principal.scope)


@router.get("/{job_id}/front.svg", response_class=Response, summary="The front plotted (SVG)",
            responses={**NOT_DONE, 200: {"content": {"image/svg+xml": {}}}})
def get_front_svg(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    return artifact(session, job_id, KIND_OPTIMISATION, "front.svg", principal.scope)


class Generation(BaseModel):
    """One generation of an optimisation: its status, hypervolume, counts and population (each
    design with its objectives and constraint violation)."""

    generation: int
    status: str
    hypervolume: float | None = None
    stats: dict | None = None
    created_at: str
    evaluated_at: str | None = None
    population: list[dict]


class Generations(BaseModel):
    generations: list[Generation]


@router.get("/{job_id}/generations",
            summary="History: per generation, the population and its hypervolume",
            responses={404: {"description": "unknown id"}})
def get_generations(job_id: str, session: SessionDep, principal: PrincipalDep) -> Generations:
    return {"generations": generations(session, existing_job(session, job_id, KIND_OPTIMISATION,
                                                             principal.scope))}


@router.delete("/{job_id}", status_code=202, response_model=JobResource,
               summary="Cancel: the job stops at the next generation boundary, keeping what "
                       "it has", responses={404: {"description": "unknown id"},
                                            409: {"description": "already finished"}})
def delete_optimisation(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    job = existing_job(session, job_id, KIND_OPTIMISATION, principal.scope)
    if not jobs.request_cancel(session, job_id):  # commits
        raise HTTPException(409, f"the optimisation is {job.status} already")
    session.refresh(job)
    return job_response(job, f"{router.prefix}/{job_id}", status_code=202)
