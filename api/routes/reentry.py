from __future__ import annotations

from fastapi import APIRouter, Response

from api.auth import PrincipalDep
from api.deps import CeleryDep, SessionDep, SettingsDep
from api.jobs_http import (CursorQuery, IdempotencyHeader, JobPage, JobResource, LimitQuery,
                           PreferHeader, artifact, check_against_materials, job_page,
                           requested_wait, respond, submit, within_quota)
from api.problems import JOB_PROBLEM_RESPONSES
from api.routes.casualty import checker
from services.analyses.runner import KIND_REENTRY
from services.analyses.reentry.schema import ReentryConfig

router = APIRouter(prefix="/v1/reentry-analyses", tags=["demise"])


@router.post("", status_code=202, response_model=JobResource,
             summary="Run the demise model on a spacecraft configuration (a worker runs it)",
             responses={**JOB_PROBLEM_RESPONSES,
                        200: {"description": "done within Prefer: wait"}})
async def post_reentry(body: ReentryConfig, settings: SettingsDep, celery: CeleryDep,
                       principal: PrincipalDep, prefer: PreferHeader = None,
                       idempotency_key: IdempotencyHeader = None) -> Response:
    within_quota(settings, "components", len(body.objects), "the number of objects")
    await check_against_materials(settings, checker(settings), body, principal)
    job, replayed = await submit(settings, celery, principal, KIND_REENTRY,
                                 body.model_dump(mode="json"), router.prefix, idempotency_key)
    return await respond(settings, job.id, KIND_REENTRY, f"{router.prefix}/{job.id}",
                         requested_wait(prefer, settings), created=True, job=job,
                         replayed=replayed)


@router.get("", response_model=JobPage,
            summary="The key's re-entry analyses (an admin's: all), newest first, a page at a "
                    "time")
def list_reentry(session: SessionDep, principal: PrincipalDep, limit: LimitQuery = 50,
                 cursor: CursorQuery = None) -> JobPage:
    return job_page(session, (KIND_REENTRY,), principal, router.prefix, limit, cursor)


@router.get("/{job_id}", response_model=JobResource,
            summary="A re-entry analysis: status and, when done, the result",
            responses={404: {"description": "unknown id"}})
async def get_reentry(job_id: str, settings: SettingsDep, principal: PrincipalDep,
                      prefer: PreferHeader = None) -> Response:
    return await respond(settings, job_id, KIND_REENTRY, f"{router.prefix}/{job_id}",
                         requested_wait(prefer, settings), created=False,
                         scope=principal.scope)


@router.get("/{job_id}/trajectory.png", response_class=Response,
            summary="Altitude, speed, temperature and mass against time, events marked",
            responses={200: {"content": {"image/png": {}}}, 404: {"description": "unknown id"},
                       409: {"description": "not completed"}})
def get_trajectory_png(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    return artifact(session, job_id, KIND_REENTRY, "trajectory.png", principal.scope)
