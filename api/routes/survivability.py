from __future__ import annotations

from fastapi import APIRouter, HTTPException, Response

from api.deps import CeleryDep, SessionDep, SettingsDep
from api.jobs_http import (JobResource, PreferHeader, artifact, check_against_materials,
                           requested_wait, respond, submit)
from api.problems import PROBLEM_RESPONSES
from services.platform.queue import SURVIVABILITY_ANALYSIS
from services.analyses.runner import KIND_SURVIVABILITY
from services.analyses.survivability_schema import SurvivabilityRequest, check_survivability_request

router = APIRouter(prefix="/v1/survivability-analyses", tags=["survivability"])


@router.post("", status_code=202, response_model=JobResource,
             summary="Run the survivability model on a configuration and environment",
             responses={**PROBLEM_RESPONSES, 200: {"description": "done within Prefer: wait"},
                        413: {"description": "more components than the configured limit"}})
async def post_survivability(body: SurvivabilityRequest, settings: SettingsDep,
                             celery: CeleryDep, prefer: PreferHeader = None) -> Response:
    if len(body.components) > settings.max_components:
        raise HTTPException(413, f"the configuration has {len(body.components)} components; the "
                                 f"limit is {settings.max_components} (setting "
                                 "DEMISURV_MAX_COMPONENTS)")
    await check_against_materials(settings, check_survivability_request, body)
    job = await submit(settings, celery, KIND_SURVIVABILITY, SURVIVABILITY_ANALYSIS, body.model_dump(mode="json"))
    return await respond(settings, job.id, KIND_SURVIVABILITY, f"{router.prefix}/{job.id}",
                         requested_wait(prefer, settings), created=True, job=job)


@router.get("/{job_id}", response_model=JobResource,
            summary="A survivability analysis: status and, when done, the result",
            responses={404: {"description": "unknown id"}})
async def get_survivability(job_id: str, settings: SettingsDep,
                            prefer: PreferHeader = None) -> Response:
    return await respond(settings, job_id, KIND_SURVIVABILITY, f"{router.prefix}/{job_id}",
                         requested_wait(prefer, settings), created=False)


@router.get("/{job_id}/flux.png", response_class=Response,
            summary="Vector flux elements (azimuth-elevation, colour = flux) and per-face risk",
            responses={200: {"content": {"image/png": {}}}, 404: {"description": "unknown id"},
                       409: {"description": "not completed"}})
def get_flux_png(job_id: str, session: SessionDep) -> Response:
    return artifact(session, job_id, KIND_SURVIVABILITY, "flux.png")
