from __future__ import annotations

from enum import Enum

from fastapi import APIRouter, HTTPException, Response
from fastapi.responses import StreamingResponse
from starlette.concurrency import run_in_threadpool

from api.auth import PrincipalDep
from api.deps import CeleryDep, SessionDep, SettingsDep
from api.jobs_http import (CursorQuery, IdempotencyHeader, JobPage, JobResource, LimitQuery,
                           PreferHeader, artifact, check_against_materials, existing_job,
                           job_page, job_response, requested_wait, submit, wait_for,
                           within_quota)
from api.problems import JOB_PROBLEM_RESPONSES
from services.analyses.campaign.records import StoredRecords, samples_csv
from services.analyses.campaign.progress import live_progress
from services.analyses.campaign.schema import KIND_CAMPAIGN, CampaignConfig, check_campaign_config
from services.analyses.casualty.risk import check_casualty_inputs, deployment_population
from services.platform import jobs
from services.platform.db import session_scope
from services.platform.queue import CAMPAIGN_STEP, send

router = APIRouter(prefix="/v1/reentry-campaigns", tags=["demise"])
NOT_DONE = {404: {"description": "unknown id"}, 409: {"description": "not completed"}}


class Plot(str, Enum):
    survival_png = "survival.png"
    survival_svg = "survival.svg"
    casualty_expectation_png = "casualty_expectation.png"
    casualty_expectation_svg = "casualty_expectation.svg"
    convergence_png = "convergence.png"
    convergence_svg = "convergence.svg"
    sensitivity_png = "sensitivity.png"
    sensitivity_svg = "sensitivity.svg"


def checker(settings):
    """The campaign's rules (paths, distributions, bounds, N) and, for the nominal
    configuration and each input at its support's ends, the re-entry and casualty rules."""
    def check(body, materials) -> None:
        grid = deployment_population(settings)
        check_campaign_config(body, materials, settings.max_campaign_samples,
                              lambda config, _materials: check_casualty_inputs(config, grid))
    return check


def _read(settings, job_id: str, scope: str | None):
    with session_scope(settings) as session:
        job = jobs.get_job(session, job_id, KIND_CAMPAIGN, scope)
        if job is not None:
            job.progress = live_progress(session, job)
        return job


async def _respond(settings, job_id: str, wait_s: float, created: bool, scope: str | None,
                   replayed: bool = False) -> Response:
    path = f"{router.prefix}/{job_id}"
    headers = {"Idempotent-Replayed": "true"} if replayed else {}
    if wait_s > 0 and await wait_for(settings, job_id, wait_s):
        headers["Preference-Applied"] = f"wait={wait_s:g}"
    job = await run_in_threadpool(_read, settings, job_id, scope)
    if job is None:
        raise HTTPException(404, f"no {KIND_CAMPAIGN} with id {job_id}")
    final = job.status in ("completed", "failed", "cancelled")
    return job_response(job, path, 202 if created and not final else 200, headers)


@router.post("", status_code=202, response_model=JobResource,
             summary="Start a Monte-Carlo re-entry campaign over declared uncertainties "
                     "(chunks on the demise queue)",
             responses={**JOB_PROBLEM_RESPONSES,
                        200: {"description": "done within Prefer: wait"}})
async def post_campaign(body: CampaignConfig, settings: SettingsDep, celery: CeleryDep,
                        principal: PrincipalDep, prefer: PreferHeader = None,
                        idempotency_key: IdempotencyHeader = None) -> Response:
    within_quota(settings, "components", len(body.objects), "the number of objects")
    await check_against_materials(settings, checker(settings), body, principal)
    # after the checks: more than max_campaign_samples is invalid input for everyone (422)
    within_quota(settings, "campaign_samples", body.samples, "samples")
    job, replayed = await submit(settings, celery, principal, KIND_CAMPAIGN,
                                 body.model_dump(mode="json"), router.prefix, idempotency_key)
    return await _respond(settings, job.id, requested_wait(prefer, settings), created=True,
                          scope=principal.scope, replayed=replayed)


@router.get("", response_model=JobPage,
            summary="The key's re-entry campaigns (an admin's: all), newest first, a page at a "
                    "time")
def list_campaigns(session: SessionDep, principal: PrincipalDep, limit: LimitQuery = 50,
                   cursor: CursorQuery = None) -> JobPage:
    return job_page(session, (KIND_CAMPAIGN,), principal, router.prefix, limit, cursor)


@router.get("/{job_id}", response_model=JobResource,
            summary="Status, samples done of planned and, when done, the result (per fragment "
                    "the survival probability and interval, E_c distribution, sensitivities)",
            responses={404: {"description": "unknown id"}})
async def get_campaign(job_id: str, settings: SettingsDep, principal: PrincipalDep,
                       prefer: PreferHeader = None) -> Response:
    return await _respond(settings, job_id, requested_wait(prefer, settings), created=False,
                          scope=principal.scope)


@router.get("/{job_id}/samples.csv", response_class=Response,
            summary="Every sample: its inputs, E_c and per fragment demised, demise altitude, "
                    "impact energy, casualty area",
            responses={**NOT_DONE, 200: {"content": {"text/csv": {}}}})
def get_samples_csv(job_id: str, settings: SettingsDep, session: SessionDep,
                    principal: PrincipalDep) -> Response:
    job = existing_job(session, job_id, KIND_CAMPAIGN, principal.scope)
    if job.status != "completed":
        raise HTTPException(409, f"the {job.kind} is {job.status}; samples.csv exists once it "
                                 "has completed")
    paths = [x["path"] for x in job.result["inputs"]]
    fragments = job.result["fragments"]

    def lines():  # a session of its own: the request's closes before the body is sent
        with session_scope(settings) as own:
            yield from samples_csv(paths, StoredRecords(own, job_id), fragments)

    return StreamingResponse(lines(), media_type="text/csv; charset=utf-8")


@router.get("/{job_id}/plots/{name}", response_class=Response,
            summary="Survival per fragment with intervals, the E_c histogram, convergence "
                    "against N, the sensitivity tornado (PNG or SVG)",
            responses={**NOT_DONE, 200: {"content": {"image/png": {}, "image/svg+xml": {}}}})
def get_plot(job_id: str, name: Plot, session: SessionDep, principal: PrincipalDep) -> Response:
    return artifact(session, job_id, KIND_CAMPAIGN, name.value, principal.scope)


@router.delete("/{job_id}", status_code=202, response_model=JobResource,
               summary="Cancel: queued chunks do nothing and the campaign stops",
               responses={404: {"description": "unknown id"},
                          409: {"description": "already finished"}})
def delete_campaign(job_id: str, session: SessionDep, celery: CeleryDep,
                    principal: PrincipalDep) -> Response:
    job = existing_job(session, job_id, KIND_CAMPAIGN, principal.scope)
    if not jobs.request_cancel(session, job_id):  # commits
        raise HTTPException(409, f"the campaign is {job.status} already")
    if job.dispatched_at is not None:  # a held one was cancelled outright
        send(celery, CAMPAIGN_STEP, job_id, 0)  # the step sees the request and cancels
    session.refresh(job)
    return job_response(job, f"{router.prefix}/{job_id}", status_code=202)
