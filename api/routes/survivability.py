from __future__ import annotations

from fastapi import APIRouter, Response

from api.auth import PrincipalDep
from api.deps import CeleryDep, SessionDep, SettingsDep
from api.jobs_http import (CursorQuery, IdempotencyHeader, JobPage, JobResource, LimitQuery,
                           PreferHeader, artifact, check_against_materials, job_page,
                           requested_wait, respond, submit, within_quota)
from api.problems import JOB_PROBLEM_RESPONSES
from services.analyses.runner import KIND_SURVIVABILITY
from services.analyses.survivability.schema import SurvivabilityRequest, check_survivability_request

router = APIRouter(prefix="/v1/survivability-analyses", tags=["survivability"])


@router.post("", status_code=202, response_model=JobResource,
             summary="Run the survivability model on a configuration and environment",
             responses={**JOB_PROBLEM_RESPONSES,
                        200: {"description": "done within Prefer: wait"}})
async def post_survivability(body: SurvivabilityRequest, settings: SettingsDep,
                             celery: CeleryDep, principal: PrincipalDep,
                             prefer: PreferHeader = None,
                             idempotency_key: IdempotencyHeader = None) -> Response:
    # before the checks, whose cost grows with the square of the components
    within_quota(settings, "components", len(body.components), "the number of components")
    await check_against_materials(settings, check_survivability_request, body, principal)
    job, replayed = await submit(settings, celery, principal, KIND_SURVIVABILITY,
                                 body.model_dump(mode="json"), router.prefix, idempotency_key)
    return await respond(settings, job.id, KIND_SURVIVABILITY, f"{router.prefix}/{job.id}",
                         requested_wait(prefer, settings), created=True, job=job,
                         replayed=replayed)


@router.get("", response_model=JobPage,
            summary="The key's survivability analyses (an admin's: all), newest first, a page "
                    "at a time")
def list_survivability(session: SessionDep, principal: PrincipalDep, limit: LimitQuery = 50,
                       cursor: CursorQuery = None) -> JobPage:
    return job_page(session, (KIND_SURVIVABILITY,), principal, router.prefix, limit, cursor)


@router.get("/{job_id}", response_model=JobResource,
            summary="A survivability analysis: status and, when done, the result",
            responses={404: {"description": "unknown id"}})
async def get_survivability(job_id: str, settings: SettingsDep, principal: PrincipalDep,
                            prefer: PreferHeader = None) -> Response:
    return await respond(settings, job_id, KIND_SURVIVABILITY, f"{router.prefix}/{job_id}",
                         requested_wait(prefer, settings), created=False,
                         scope=principal.scope)


@router.get("/{job_id}/flux.png", response_class=Response,
            summary="Vector flux elements (azimuth-elevation, colour = flux) and per-face risk",
            responses={200: {"content": {"image/png": {}}}, 404: {"description": "unknown id"},
                       409: {"description": "not completed"}})
def get_flux_png(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    return artifact(session, job_id, KIND_SURVIVABILITY, "flux.png", principal.scope)
