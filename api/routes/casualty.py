"""Casualty assessments: the job router's routes, and the assessment as JSON (the result)."""

from __future__ import annotations

from fastapi import Response
from pydantic import BaseModel, ConfigDict

from api.auth import PrincipalDep
from api.deps import SessionDep
from api.job_routes import NOT_DONE, job_router
from api.jobs_http import completed_result

KIND = "casualty_assessment"
router = job_router("/v1/casualty-assessments")


class CasualtyReport(BaseModel):
    """The assessment document (``report.json``): casualty expectation, fragments, the verdict
    per rule, assumptions and versions."""

    model_config = ConfigDict(extra="allow")


@router.get("/{job_id}/report.json",
            summary="The assessment of the report, as JSON",
            responses={**NOT_DONE, 200: {"model": CasualtyReport}})
def get_report_json(job_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    return completed_result(session, job_id, KIND, principal.scope)
