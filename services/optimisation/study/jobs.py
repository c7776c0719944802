"""A study's cells as optimisation jobs: created together, released a few at a time, cancelled
together, and followed (SERVICE.md 3, issue 14).

Fair share. Every cell is an ordinary optimisation job, and an optimisation has at most one
generation's tasks in the queues at a time; the queues are first in, first out, so the
workers take turns between the jobs that have work queued, a generation each. A study holds
at most ``running_cells`` of its cells running at once (``DEMISURV_STUDY_RUNNING_CELLS`` when
it was submitted): the others wait queued, unsent, and a cell is released when one finishes
(:func:`release`, in the finishing step's transaction, and from the reconciler for cells that
failed or were cancelled on their own). So a study of any size takes at most ``running_cells``
turns in the queues, and another user's optimisation keeps at least ``1 / (running_cells +
1)`` of the workers while it runs.

Each cell's job stores its input as a standalone optimisation of the base's kind does
(:func:`~services.optimisation.job_input.optimisation_input`: a tank scenario or a spacecraft
optimisation input), so the engine runs it as one. The design cache is shared as for any job:
cells whose inputs differ only in what does not change a design's evaluation (a tank
scenario's ``design_space``, ``optimiser``, ``objectives``: the maximum tank count of the
reference study; a spacecraft input's ``optimiser`` and ``resolution``) look each other's
designs up (their problems' scenario keys).
"""

from __future__ import annotations

from typing import Any

from sqlalchemy import Connection, func, insert, select, update
from sqlalchemy.orm import Session

from services.optimisation.job_input import (KIND_OPTIMISATION, optimisation_input,
                                             optimisation_request)
from services.optimisation.study.schema import Cell, study_axes
from services.optimisation.study.summary import cell_summary
from services.platform import dispatch
from services.platform.jobs import newest_first
from services.platform.orm import FINAL_STATUSES, Job, Study, new_id, utcnow

_jobs, _studies = Job.__table__, Study.__table__
UNFINISHED = ("queued", "running")


def create_study(connection: Connection, request_input: dict, cells: list[Cell],
                 running_cells: int, owner: str, share: int,
                 costs_s: list[float] | None = None) -> tuple[str, list[str]]:
    """Insert the study of ``owner`` (an API key's id) and one queued optimisation job per
    cell (estimated at ``costs_s``, model seconds: services.platform.costs), and release the
    first ``running_cells`` the key's ``share`` has room for; returns the study's id and the
    released jobs' ids (send their first step once committed). The caller commits."""
    now = utcnow()
    study_id = new_id()
    connection.execute(insert(_studies), {
        "id": study_id, "owner": owner, "input": request_input,
        "cells": [c.values for c in cells],
        "cell_count": len(cells), "running_cells": running_cells, "released": 0,
        "cancel_requested": False, "created_at": now, "updated_at": now})
    connection.execute(insert(_jobs), [{
        "id": new_id(), "kind": KIND_OPTIMISATION, "status": "queued",
        "input": optimisation_input(c.request), "attempts": 0,
        "cancel_requested": False, "created_at": now, "updated_at": now, "owner": owner,
        "study_id": study_id, "study_cell": c.index, "cost_s": cost}
        for c, cost in zip(cells, costs_s or [0.0] * len(cells), strict=True)])
    return study_id, release(connection, study_id, share)


def release(connection: Connection, study_id: str, share: int) -> list[str]:
    """Release the study's next cells, as many as bring its unfinished released cells up to
    ``running_cells`` and its key's sent jobs up to ``share`` (services.platform.dispatch);
    returns their job ids (the caller commits, then sends each its first step). The key's
    releases are serialised and the study's row locked first (PostgreSQL), so two cells
    finishing at once count each other's releases."""
    owner = connection.execute(select(_studies.c.owner)
                               .where(_studies.c.id == study_id)).scalar_one_or_none()
    if owner is None:
        return []
    dispatch.lock(connection, owner)
    study = connection.execute(
        select(_studies.c.released, _studies.c.cell_count, _studies.c.running_cells,
               _studies.c.cancel_requested)
        .where(_studies.c.id == study_id).with_for_update()).first()
    if study.cancel_requested or study.released >= study.cell_count:
        return []
    unfinished = connection.execute(
        select(func.count()).select_from(_jobs)
        .where(_jobs.c.study_id == study_id, _jobs.c.study_cell < study.released,
               _jobs.c.status.in_(UNFINISHED))).scalar_one()
    count = min(study.running_cells - unfinished, study.cell_count - study.released,
                share - dispatch.running(connection, owner))
    if count <= 0:
        return []
    now = utcnow()
    connection.execute(update(_studies).where(_studies.c.id == study_id)
                       .values(released=study.released + count, updated_at=now))
    window = (_jobs.c.study_id == study_id, _jobs.c.study_cell >= study.released,
              _jobs.c.study_cell < study.released + count)
    # the reconciler counts a lost first step from the release, not from the study's creation
    connection.execute(update(_jobs).where(*window).values(updated_at=now, dispatched_at=now))
    return list(connection.scalars(select(_jobs.c.id).where(*window)
                                   .order_by(_jobs.c.study_cell)))


def releasable(connection: Connection) -> list[str]:
    """Studies with cells still to release, oldest first (the reconciler tops them up as their
    running cells and their keys' other jobs finish)."""
    return list(connection.scalars(select(_studies.c.id).where(
        _studies.c.released < _studies.c.cell_count, _studies.c.cancel_requested.is_(False))
        .order_by(_studies.c.created_at, _studies.c.id)))


def cancel_study(session: Session, study_id: str) -> bool:
    """Cancel every cell: the unreleased ones at once, the released ones at their next
    generation boundary (as ``DELETE /v1/optimisations/{id}``); False when every cell was
    final already. Commits."""
    unfinished = session.scalar(select(func.count()).select_from(Job).where(
        Job.study_id == study_id, Job.status.in_(UNFINISHED)))
    if not unfinished:
        return False
    now = utcnow()
    session.execute(update(Study).where(Study.id == study_id)
                    .values(cancel_requested=True, updated_at=now))
    released = session.scalar(select(Study.released).where(Study.id == study_id))
    session.execute(
        update(Job).where(Job.study_id == study_id, Job.study_cell >= released,
                          Job.status == "queued")
        .values(status="cancelled", cancel_requested=True, finished_at=now, updated_at=now))
    session.execute(
        update(Job).where(Job.study_id == study_id, Job.status.in_(UNFINISHED))
        .values(cancel_requested=True, updated_at=now))
    session.commit()
    return True


def fail_cells(session: Session, study_id: str, error_type: str, message: str) -> None:
    """Fail every unfinished cell (the broker refused the study's first messages). Commits."""
    now = utcnow()
    session.execute(update(Job).where(Job.study_id == study_id, Job.status.in_(UNFINISHED))
                    .values(status="failed", finished_at=now, updated_at=now,
                            error={"type": error_type, "message": message, "detail": None}))
    session.execute(update(Study).where(Study.id == study_id)
                    .values(cancel_requested=True, updated_at=now))
    session.commit()


def get_study(session: Session, study_id: str, scope: str | None = None) -> Study | None:
    """The study, if ``scope`` (an owner; None: any) may see it."""
    study = session.get(Study, study_id)
    return None if study is None or (scope is not None and study.owner != scope) else study


def list_studies(session: Session, scope: str | None, limit: int,
                 after: tuple[Any, str] | None = None) -> list[Study]:
    """A page of the studies ``scope`` may see, newest first (as services.platform.jobs
    .list_jobs)."""
    return newest_first(session, Study, select(Study), scope, limit, after)


def cell_jobs(session: Session, study_id: str, with_results: bool = False) -> list[Any]:
    """The study's cell jobs in cell order: id, cell, status, progress, times (and input and
    result)."""
    columns = [Job.id, Job.study_cell, Job.status, Job.progress, Job.started_at,
               Job.finished_at, Job.error] + ([Job.input, Job.result] if with_results else [])
    return session.execute(select(*columns).where(Job.study_id == study_id)
                           .order_by(Job.study_cell)).all()


def study_status(study: Study, statuses: list[str]) -> str:
    """queued (no cell started) -> running -> completed (every cell completed) | cancelled
    (cancel requested, or a cell cancelled on its own) | failed (a cell failed)."""
    if any(s not in FINAL_STATUSES for s in statuses):
        return "queued" if all(s == "queued" for s in statuses) else "running"
    if study.cancel_requested:
        return "cancelled"
    if "failed" in statuses:
        return "failed"
    return "cancelled" if "cancelled" in statuses else "completed"


def study_view(session: Session, study: Study) -> dict:
    """The study as the API shows it (the gateway adds the links): status, progress over
    cells and generations, and each cell's values, job and status."""
    rows = cell_jobs(session, study.id)
    statuses = [r.status for r in rows]
    generations_done = 0
    for r in rows:
        progress = r.progress or {}
        if r.status == "completed":
            generations_done += progress.get("generations") or 0
        elif "generation" in progress:
            generations_done += max(0, progress["generation"] - 1)
    counts = {s: statuses.count(s) for s in ("queued", "running", "completed", "failed",
                                             "cancelled")}
    status = study_status(study, statuses)
    finished = [r.finished_at for r in rows if r.finished_at is not None]
    started = [r.started_at for r in rows if r.started_at is not None]
    return {
        "id": study.id, "status": status, "name": study.input.get("name"),
        "created_at": study.created_at.isoformat(),
        "started_at": min(started).isoformat() if started else None,
        "finished_at": (max(finished).isoformat()
                        if finished and status in FINAL_STATUSES else None),
        "cancel_requested": study.cancel_requested,
        "progress": {"cells": study.cell_count, "released": study.released,
                     "running_cells": study.running_cells, **counts,
                     "generations_done": generations_done},
        "axes": study_axes(study.cells),
        "cells": [{"index": r.study_cell, "cell": study.cells[r.study_cell], "job_id": r.id,
                   "status": r.status, "progress": r.progress, "error": r.error}
                  for r in rows],
        "input": study.input,
    }


def is_final(study: Study, session: Session) -> bool:
    return all(r.status in FINAL_STATUSES for r in cell_jobs(session, study.id))


def study_results(session: Session, study: Study) -> tuple[list[dict], list[list | None], list[str]]:
    """Each cell's summary row, its front (None unless completed), and the study's axes."""
    rows, fronts = [], []
    for r in cell_jobs(session, study.id, with_results=True):
        front = r.result["front"] if r.status == "completed" else None
        rows.append(cell_summary(r.study_cell, study.cells[r.study_cell], r.id, r.status, front,
                                 optimisation_request(r.input)))
        fronts.append(front)
    return rows, fronts, study_axes(study.cells)
