from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Header, HTTPException, Response
from starlette.concurrency import run_in_threadpool

from api.deps import CeleryDep, SettingsDep
from api.jobs_http import (JobResource, PreferHeader, artifact, check_against_materials,
                           read_job, requested_wait, respond, submit)
from api.problems import PROBLEM_RESPONSES
from services.platform import jobs
from services.platform.db import session_scope
from services.optimisation.orchestrator import (KIND_OPTIMISATION, STEP_TASK, front_csv, generations,
                                   job_input)
from services.optimisation.problem import Scenario, check_scenario

router = APIRouter(prefix="/v1/optimisations", tags=["optimisation"])
NOT_DONE = {404: {"description": "unknown id"}, 409: {"description": "not completed"}}


@router.post("", status_code=202, response_model=JobResource,
             summary="Optimise the tank design of a scenario (NSGA-II, distributed)",
             responses={**PROBLEM_RESPONSES, 200: {"description": "done within Prefer: wait"}})
async def post_optimisation(body: Scenario, settings: SettingsDep, celery: CeleryDep,
                            prefer: PreferHeader = None) -> Response:
    await check_against_materials(settings, check_scenario, body)
    job = await submit(settings, celery, KIND_OPTIMISATION, STEP_TASK,
                       job_input(body.model_dump(mode="json")), 0)
    return await respond(settings, job.id, KIND_OPTIMISATION, f"{router.prefix}/{job.id}",
                         requested_wait(prefer, settings), created=True, job=job)


@router.get("/{job_id}", response_model=JobResource,
            summary="Status, generation k of N, evaluations, cache hits, hypervolume so far",
            responses={404: {"description": "unknown id"}})
async def get_optimisation(job_id: str, settings: SettingsDep,
                           prefer: PreferHeader = None) -> Response:
    return await respond(settings, job_id, KIND_OPTIMISATION, f"{router.prefix}/{job_id}",
                         requested_wait(prefer, settings), created=False)


async def front_response(settings, job_id: str, kind, accept: str | None) -> Response:
    job, _ = await read_job(settings, job_id, kind, lambda s, j: None)
    if job.status != "completed":
        raise HTTPException(409, f"the {job.kind} is {job.status}; its front exists once it "
                                 "has completed")
    front = job.result["front"]
    if accept and "text/csv" in accept:
        return Response(front_csv(front), media_type="text/csv")
    from fastapi.responses import JSONResponse

    return JSONResponse({"front": front, "hypervolume": job.result["hypervolume"]})


@router.get("/{job_id}/front", summary="The Pareto front (JSON, or CSV with Accept: text/csv)",
            responses={**NOT_DONE, 200: {"content": {"application/json": {}, "text/csv": {}}}})
async def get_front(job_id: str, settings: SettingsDep,
                    accept: Annotated[str | None, Header()] = None) -> Response:
    return await front_response(settings, job_id, KIND_OPTIMISATION, accept)


@router.get("/{job_id}/front.png", response_class=Response, summary="The front plotted (PNG)",
            responses={**NOT_DONE, 200: {"content": {"image/png": {}}}})
async def get_front_png(job_id: str, settings: SettingsDep) -> Response:
    return await artifact(settings, job_id, KIND_OPTIMISATION, "front.png")


@router.get("/{job_id}/front.svg", response_class=Response, summary="The front plotted (SVG)",
            responses={**NOT_DONE, 200: {"content": {"image/svg+xml": {}}}})
async def get_front_svg(job_id: str, settings: SettingsDep) -> Response:
    return await artifact(settings, job_id, KIND_OPTIMISATION, "front.svg")


@router.get("/{job_id}/generations",
            summary="History: per generation, the population and its hypervolume",
            responses={404: {"description": "unknown id"}})
async def get_generations(job_id: str, settings: SettingsDep) -> dict:
    _, history = await read_job(settings, job_id, KIND_OPTIMISATION, generations)
    return {"generations": history}


@router.delete("/{job_id}", status_code=202, response_model=JobResource,
               summary="Cancel: the job stops at the next generation boundary, keeping what "
                       "it has", responses={404: {"description": "unknown id"},
                                            409: {"description": "already finished"}})
async def delete_optimisation(job_id: str, settings: SettingsDep) -> Response:
    def cancel():
        with session_scope(settings.sqlalchemy_url) as session:
            job = jobs.get_job(session, job_id, KIND_OPTIMISATION)
            return job, (jobs.request_cancel(session, job_id) if job else False)

    job, requested = await run_in_threadpool(cancel)
    if job is None:
        raise HTTPException(404, f"no optimisation with id {job_id}")
    if not requested:
        raise HTTPException(409, f"the optimisation is {job.status} already")
    response = await respond(settings, job_id, KIND_OPTIMISATION, f"{router.prefix}/{job_id}",
                             0.0, created=False)
    response.status_code = 202
    return response
