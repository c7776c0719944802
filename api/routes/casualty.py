from __future__ import annotations

from fastapi import APIRouter, Response
from pydantic import BaseModel, ConfigDict

from api.auth import PrincipalDep
from api.deps import CeleryDep, SessionDep, SettingsDep
from api.jobs_http import (CursorQuery, IdempotencyHeader, JobPage, JobResource, LimitQuery,
                           PreferHeader, artifact, check_against_materials, completed_result,
                           job_page, requested_wait, respond, submit, within_quota)
from api.problems import JOB_PROBLEM_RESPONSES
from services.analyses.casualty.risk import check_casualty_inputs, deployment_population
from services.analyses.reentry.schema import CasualtyConfig, check_reentry_config
from services.analyses.runner import KIND_CASUALTY

router = APIRouter(prefix="/v1/casualty-assessments", tags=["demise"])


def checker(settings):
    """The configuration's rules and the casualty inputs' (orbit, year in the population model's
    range, latitude distribution) against this deployment's materials and population."""
    def check(body, materials) -> None:
        check_reentry_config(body, materials)
        check_casualty_inputs(body, deployment_population(settings))
    return check


@router.post("", status_code=202, response_model=JobResource,
             summary="Ground casualty risk of an uncontrolled re-entry (a demise worker runs it)",
             responses={**JOB_PROBLEM_RESPONSES,
                        200: {"description": "done within Prefer: wait"}})
async def post_casualty(body: CasualtyConfig, settings: SettingsDep, celery: CeleryDep,
                        principal: PrincipalDep, prefer: PreferHeader = None,
                        idempotency_key: IdempotencyHeader = None) -> Response:
    within_quota(settings, "components", len(body.objects), "the number of objects")
    await check_against_materials(settings, checker(settings), body, principal)
    job, replayed = await submit(settings, celery, principal, KIND_CASUALTY,
                                 body.model_dump(mode="json"), router.prefix, idempotency_key)
    return await respond(settings, job.id, KIND_CASUALTY, f"{router.prefix}/{job.id}",
                         requested_wait(prefer, settings), created=True, job=job,
                         replayed=replayed)


@router.get("", response_model=JobPage,
            summary="The key's casualty assessments (an admin's: all), newest first, a page "
                    "at a time")
def list_casualty(session: SessionDep, principal: PrincipalDep, limit: LimitQuery = 50,
                  cursor: CursorQuery = None) -> JobPage:
    return job_page(session, (KIND_CASUALTY,), principal, router.prefix, limit, cursor)


@router.get("/{job_id}", response_model=JobResource,
            summary="A casualty assessment: status and, when done, the assessment",
            responses={404: {"description": "unknown id"}})
async def get_casualty(job_id: str, settings: SettingsDep, principal: PrincipalDep,
                       prefer: PreferHeader = None) -> Response:
    return await respond(settings, job_id, KIND_CASUALTY, f"{router.prefix}/{job_id}",
                         requested_wait(prefer, settings), created=False,
                         scope=principal.scope)


@router.get("/{job_id}/report.html", response_class=Response,
            summary="The compliance report: assumptions, fragments, E_c, verdicts, figure, versions",
            responses={200: {"content": {"text/html": {}}}, 404: {"description": "unknown id"},
                       409: {"description": "not completed"}})
def get_report_html(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    return artifact(session, job_id, KIND_CASUALTY, "report.html", principal.scope)


class CasualtyReport(BaseModel):
    """The assessment document (``report.json``): casualty expectation, fragments, the verdict
    per rule, assumptions and versions."""

    model_config = ConfigDict(extra="allow")


@router.get("/{job_id}/report.json",
            summary="The assessment of the report, as JSON",
            responses={404: {"description": "unknown id"}, 409: {"description": "not completed"},
                       200: {"model": CasualtyReport}})
def get_report_json(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    return completed_result(session, job_id, KIND_CASUALTY, principal.scope)
