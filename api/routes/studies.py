from __future__ import annotations

from typing import Annotated, Any

from celery import Celery
from fastapi import APIRouter, Header, HTTPException, Response
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict
from starlette.concurrency import run_in_threadpool

from api.auth import PrincipalDep
from api.deps import CeleryDep, SessionDep, SettingsDep
from api.job_events import job_events
from api.jobs_http import (CursorQuery, IdempotencyHeader, LimitQuery, PreferHeader,
                           check_against_materials, decode_cursor, encode_cursor, evaluations,
                           json_or_csv, page_links, requested_wait, resource_response,
                           within_quota)
from api.problems import JOB_PROBLEM_RESPONSES
from services.job_checks import check_optimisation
from services.job_costs import optimisation_cost, study_cost
from services.optimisation.job_input import KIND_OPTIMISATION
from services.optimisation.study import jobs as study_jobs
from services.optimisation.study.artifacts import PLOT_FORMATS, PLOT_NAMES, study_artifact
from services.optimisation.study.schema import Cell, StudyRequest, check_cells, expand
from services.optimisation.study.summary import fronts_zip, summary_csv
from services.platform import dispatch
from services.platform.costs import Cost, check_job, unit_costs
from services.platform.db import session_scope
from services.platform.idempotency import create_once, request_hash
from services.platform.orm import FINAL_STATUSES
from services.platform.queue import first_task, send
from services.platform.settings import Settings

router = APIRouter(prefix="/v1/studies", tags=["studies"])
NOT_DONE = {404: {"description": "unknown id"},
            409: {"description": "a cell is not finished yet"}}


class StudyCell(BaseModel):
    index: int
    cell: dict[str, Any]
    job_id: str
    status: str
    progress: dict | None = None
    error: dict | None = None
    links: dict[str, str]


class StudyResource(BaseModel):
    id: str
    status: str
    name: str | None = None
    created_at: str
    started_at: str | None = None
    finished_at: str | None = None
    cancel_requested: bool
    progress: dict
    axes: list[str]
    cells: list[StudyCell]
    input: dict
    links: dict[str, str]


def _resource(view: dict) -> StudyResource:
    path = f"{router.prefix}/{view['id']}"
    cells = [StudyCell(**c, links={"self": f"/v1/optimisations/{c['job_id']}"})
             for c in view["cells"]]
    links = {"self": path, "summary": f"{path}/summary", "fronts": f"{path}/fronts.zip",
             "explorer": f"/explorer?study={path}",
             **{f"plot:{name}": f"{path}/plots/{name}.png" for name in PLOT_NAMES}}
    return StudyResource(**(view | {"cells": cells, "links": links}))


class StudyListItem(BaseModel):
    id: str
    status: str
    name: str | None = None
    created_at: str
    finished_at: str | None = None
    progress: dict
    links: dict[str, str]


class StudyPage(BaseModel):
    items: list[StudyListItem]
    next_cursor: str | None = None
    links: dict[str, str]


def _view(settings: Settings, study_id: str, scope: str | None) -> dict:
    with session_scope(settings) as session:
        study = study_jobs.get_study(session, study_id, scope)
        if study is None:
            raise HTTPException(404, f"no study with id {study_id}")
        return study_jobs.study_view(session, study)


def _submit(settings: Settings, celery: Celery, owner: str, body: StudyRequest,
            cells: list[Cell], costs: list[Cost], idempotency_key: str | None
            ) -> tuple[str, bool]:
    """Create the study and its cells (the key's queue quota counts every cell, its budget
    every cell's estimate), send the released cells; with an Idempotency-Key seen before, the
    study it created: (id, True)."""
    request_input = body.model_dump(mode="json", by_alias=True)
    digest = request_hash(router.prefix, request_input) if idempotency_key else None
    step, args = first_task(KIND_OPTIMISATION)
    with session_scope(settings) as session:
        def create() -> tuple[tuple[str, list[str]], str]:
            dispatch.check_room(session.connection(), owner, settings, adding=len(cells),
                                cost_s=sum(c.total_s for c in costs))
            study_id, released = study_jobs.create_study(
                session.connection(), request_input, cells, settings.study_running_cells, owner,
                settings.quota_running_jobs, [c.total_s for c in costs])
            return (study_id, released), study_id

        def find(study_id: str) -> tuple[str, list[str]] | None:
            return (study_id, []) if study_jobs.get_study(session, study_id) else None

        (study_id, released), replayed = create_once(session, owner, idempotency_key, digest,
                                                     find, create)
        if replayed:
            return study_id, True
        try:
            for job_id in released:
                send(celery, step, job_id, *args)
        except Exception as exc:  # kombu raises several types for an unreachable broker
            study_jobs.fail_cells(session, study_id, "BrokerUnavailable",
                                  f"could not enqueue: {exc}")
            raise HTTPException(503, f"the job queue is unavailable; study {study_id} was "
                                     "not started") from exc
    return study_id, False


async def _respond(settings: Settings, study_id: str, wait_s: float, created: bool,
                   scope: str | None, replayed: bool = False) -> Response:
    view = await run_in_threadpool(_view, settings, study_id, scope)
    applied = wait_s > 0
    if applied and view["status"] not in FINAL_STATUSES:
        # each cell that finishes notifies its study's id too (api.job_events)
        async def is_final() -> bool:
            nonlocal view
            view = await run_in_threadpool(_view, settings, study_id, scope)
            return view["status"] in FINAL_STATUSES

        applied = await job_events(settings).wait(study_id, is_final, wait_s) is not None
    path = f"{router.prefix}/{study_id}"
    headers = (({"Preference-Applied": f"wait={wait_s:g}"} if applied else {})
               | ({"Idempotent-Replayed": "true"} if replayed else {}))
    final = view["status"] in FINAL_STATUSES
    return resource_response(_resource(view), path, 202 if created and not final else 200,
                             headers)


@router.post("", status_code=202, response_model=StudyResource,
             summary="Start a parametric study: one optimisation (of a tank scenario or a "
                     "spacecraft optimisation input) per cell of the axes' cartesian product "
                     "(or of an explicit list of cells)",
             responses={**JOB_PROBLEM_RESPONSES,
                        200: {"description": "done within Prefer: wait"}})
async def post_study(body: StudyRequest, settings: SettingsDep, celery: CeleryDep,
                     principal: PrincipalDep, prefer: PreferHeader = None,
                     idempotency_key: IdempotencyHeader = None) -> Response:
    cells = expand(body, settings.max_study_cells)
    for cell in cells:
        within_quota(settings, "evaluations", evaluations(cell.request),
                     f"cell {cell.index}'s population x generations")

    def check(request, table) -> None:  # as POST /v1/optimisations checks it alone
        check_optimisation(settings, request, table)

    await check_against_materials(settings, lambda cells, table: check_cells(cells, table, check),
                                  cells, principal)
    # each cell is an optimisation; the study, one request, answers to the per-job budget
    costs = [optimisation_cost(cell.request, unit_costs()) for cell in cells]
    check_job(settings, study_cost(costs))
    study_id, replayed = await run_in_threadpool(_submit, settings, celery, principal.key_id,
                                                 body, cells, costs, idempotency_key)
    return await _respond(settings, study_id, requested_wait(prefer, settings), created=True,
                          scope=principal.scope, replayed=replayed)


@router.get("", response_model=StudyPage,
            summary="The key's studies (an admin's: all), newest first, a page at a time")
def list_studies(session: SessionDep, principal: PrincipalDep, limit: LimitQuery = 50,
                 cursor: CursorQuery = None) -> StudyPage:
    rows = study_jobs.list_studies(session, principal.scope, limit + 1, decode_cursor(cursor))
    more = len(rows) > limit
    rows = rows[:limit]
    next_cursor = encode_cursor(rows[-1].created_at, rows[-1].id) if more else None
    items = []
    for study in rows:
        view = study_jobs.study_view(session, study)
        items.append(StudyListItem(**{k: view[k] for k in ("id", "status", "name", "created_at",
                                                           "finished_at", "progress")},
                                   links={"self": f"{router.prefix}/{study.id}"}))
    return StudyPage(items=items, next_cursor=next_cursor,
                     links=page_links(router.prefix, limit, next_cursor))


@router.get("/{study_id}", response_model=StudyResource,
            summary="Status and progress over the cells, each cell's optimisation",
            responses={404: {"description": "unknown id"}})
async def get_study(study_id: str, settings: SettingsDep, principal: PrincipalDep,
                    prefer: PreferHeader = None) -> Response:
    return await _respond(settings, study_id, requested_wait(prefer, settings), created=False,
                          scope=principal.scope)


def _finished_study(session, study_id: str, scope: str | None):
    study = study_jobs.get_study(session, study_id, scope)
    if study is None:
        raise HTTPException(404, f"no study with id {study_id}")
    if not study_jobs.is_final(study, session):
        raise HTTPException(409, "the study is running; its summary exists once every cell "
                                 "has finished")
    return study


class StudySummaryRow(BaseModel):
    """One cell of a study's summary: its axes' values and its front's figures."""

    model_config = ConfigDict(extra="allow")


@router.get("/{study_id}/summary",
            summary="Per cell: the front's objective ranges, demisability gap, composition, "
                    "mass ratios, designs below 15 J, hypervolume; a spacecraft input's cells: "
                    "the ranges of E_c, PNP, LMF, demisability index, harmful fragments and "
                    "mass, the composition by variable (JSON, or CSV with Accept: text/csv)",
            responses={**NOT_DONE, **json_or_csv(list[StudySummaryRow])})
def get_summary(study_id: str, session: SessionDep, principal: PrincipalDep,
                accept: Annotated[str | None, Header()] = None) -> Response:
    rows, _, axes = study_jobs.study_results(session, _finished_study(session, study_id,
                                                                      principal.scope))
    if accept and "text/csv" in accept:
        return Response(summary_csv(rows, axes), media_type="text/csv")
    return JSONResponse(rows)


@router.get("/{study_id}/plots/{name}", response_class=Response,
            summary="Study plots: min_pnp (minimum PNP against lifetime per class), lmf_gap "
                    "(the demisability gap against tank count), composition (each front by "
                    "material, shape, tank count); .png or .svg",
            responses={**NOT_DONE, 200: {"content": {"image/png": {}, "image/svg+xml": {}}}})
def get_plot(study_id: str, name: str, session: SessionDep, principal: PrincipalDep) -> Response:
    stem, _, fmt = name.rpartition(".")
    if stem not in PLOT_NAMES or fmt not in PLOT_FORMATS:
        raise HTTPException(404, f"no study plot {name!r}; known: "
                                 + ", ".join(f"{p}.{f}" for p in PLOT_NAMES for f in PLOT_FORMATS))
    _finished_study(session, study_id, principal.scope)
    stored = study_artifact(session, study_id, name)  # drawn by a worker (study.artifacts)
    if stored is None:
        raise HTTPException(409, "the study's plots are being drawn; they exist in a few "
                                 "seconds")
    return Response(stored.content, media_type=stored.media_type)


@router.get("/{study_id}/fronts.zip", response_class=Response,
            summary="Every cell's front (JSON and CSV) with the summary, as a ZIP",
            responses={**NOT_DONE, 200: {"content": {"application/zip": {}}}})
def get_fronts(study_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    rows, fronts, axes = study_jobs.study_results(session, _finished_study(session, study_id,
                                                                           principal.scope))
    return Response(fronts_zip(rows, fronts, axes), media_type="application/zip",
                    headers={"Content-Disposition": f'attachment; filename="study-{study_id}.zip"'})


@router.delete("/{study_id}", status_code=202, response_model=StudyResource,
               summary="Cancel every cell: those waiting at once, the running ones at their "
                       "next generation boundary",
               responses={404: {"description": "unknown id"},
                          409: {"description": "every cell finished already"}})
def delete_study(study_id: str, session: SessionDep, principal: PrincipalDep) -> Response:
    study = study_jobs.get_study(session, study_id, principal.scope)
    if study is None:
        raise HTTPException(404, f"no study with id {study_id}")
    if not study_jobs.cancel_study(session, study_id):  # commits
        raise HTTPException(409, "every cell of the study has finished already")
    session.refresh(study)
    view = study_jobs.study_view(session, study)
    return resource_response(_resource(view), f"{router.prefix}/{study_id}", 202)
