"""The evaluation tasks: one half (demise or survivability) of a chunk of a generation's
designs, run on that half's queue.

Each task writes its half of each design, with its scores, to the design cache, flips its own
``done`` flag (reporting the scores) and counts the generation's ``tasks_left`` down, in one
transaction; the task whose count reaches 0 marks the generation evaluated and enqueues the
orchestrator's step for the next (a database barrier, SERVICE.md 4: a task delivered twice
counts once; a worker killed mid-task leaves its task undone for the reconciler).
"""

from __future__ import annotations

import math
import time
from typing import Any

from sqlalchemy import Connection, and_, bindparam, case, select, update

from models.tanks import TankLayout
from services.optimisation import problem
from services.optimisation.design import Design
from services.optimisation.design_cache import score_of, store_halves
from services.optimisation.job_problem import JobProblem, job_problem
from services.platform.db import session_scope
from services.platform.orm import (FINAL_STATUSES, Document, EvaluationTask, Job,
                                   OptimisationGeneration, UTCDateTime, utcnow)
from services.platform.queue import OPTIMISATION_STEP, Send
from services.platform.settings import Settings

_jobs, _generations = Job.__table__, OptimisationGeneration.__table__
_tasks = EvaluationTask.__table__

_TASK_KEY = and_(_tasks.c.job_id == bindparam("p_job_id"),
                 _tasks.c.generation == bindparam("p_generation"),
                 _tasks.c.kind == bindparam("p_kind"), _tasks.c.chunk == bindparam("p_chunk"),
                 _tasks.c.done.is_(False))
_TASK = (select(_tasks.c.design_keys, _tasks.c.scores, _jobs.c.status)
         .select_from(_tasks.join(_jobs, _jobs.c.id == _tasks.c.job_id)).where(_TASK_KEY))
_FLIP = (update(_tasks).where(_TASK_KEY)
         .values(done=True, finished_at=bindparam("p_now", type_=UTCDateTime),
                 compute_s=bindparam("p_compute_s"),
                 scores=bindparam("p_scores", type_=Document))
         .returning(_tasks.c.chunk))
_GENERATION_KEY = and_(_generations.c.job_id == bindparam("p_job_id"),
                       _generations.c.generation == bindparam("p_generation"))
_LAST = _generations.c.tasks_left == 1  # SET expressions see the row before the update
_COUNT_DOWN = (update(_generations)
               .where(_GENERATION_KEY, _generations.c.status == "evaluating")
               .values(tasks_left=_generations.c.tasks_left - 1,
                       status=case((_LAST, "evaluated"), else_=_generations.c.status),
                       evaluated_at=case((_LAST, bindparam("p_now", type_=UTCDateTime)),
                                         else_=_generations.c.evaluated_at))
               .returning(_generations.c.tasks_left))


def _non_finite(value: Any, path: str = "") -> str | None:
    """The path of a NaN or infinite number in a half, if any (JSON has none: the hot path's
    orjson would write null, so a model that returns one fails its job instead)."""
    if isinstance(value, float):
        return None if math.isfinite(value) else path or "value"
    items = (value.items() if isinstance(value, dict)
             else enumerate(value) if isinstance(value, list) else ())
    for key, item in items:
        found = _non_finite(item, f"{path}.{key}" if path else str(key))
        if found:
            return found
    return None


def _half_scores(p: JobProblem, half: str, design: Design, layout: TankLayout,
                 value: dict) -> dict:
    """What the design cache stores beside a half, and the step reads: its scores."""
    bad = _non_finite(value)
    if bad:
        raise ValueError(f"the {half} model returned a non-finite {bad} for design "
                         f"{design.key()}: {value}")
    if half == "demise":
        return problem.demise_scores(p.context, layout, value)
    return {"probability_of_no_penetration": problem.survivability_score(value)}


def evaluate_chunk(settings: Settings, job_id: str, generation: int, half: str, chunk: int,
                   send: Send) -> None:
    """Evaluate one half of a chunk of designs, record it, and hand off if it was the last:
    one transaction, so a task killed midway leaves nothing behind but an undone task."""
    ids = {"p_job_id": job_id, "p_generation": generation, "p_kind": half, "p_chunk": chunk}
    with session_scope(settings, redoable=True) as session:
        connection = session.connection()
        row = connection.execute(_TASK, ids).first()
        if row is None or row.status in FINAL_STATUSES:
            return  # done already (a redelivery), or the job is over
        p = job_problem(session, settings, job_id)
        started = time.perf_counter()
        evaluate = problem.HALF_EVALUATORS[half]
        values, reported = [], dict(row.scores)  # the scores sent with it (see orchestrator)
        for key in row.design_keys:
            if key in reported:
                continue
            design = Design.from_key(key)
            layout = problem.design_layout(p.context, design)
            value = evaluate(p.context, design, layout)
            scored = _half_scores(p, half, design, layout, value)
            values.append((key, value, scored))
            reported[key] = score_of(half, scored)
        store_halves(connection, p.key, half, values)
        flipped = connection.execute(_FLIP, ids | {
            "p_now": utcnow(), "p_compute_s": time.perf_counter() - started,
            "p_scores": reported}).first()
        handed_off = flipped is not None and count_down(connection, job_id, generation)
        session.commit()
    if handed_off:
        send(OPTIMISATION_STEP, job_id, generation + 1)


def count_down(connection: Connection, job_id: str, generation: int) -> bool:
    """Count a task of the generation done; True for the one caller whose count reached 0,
    which marks the generation evaluated. PostgreSQL makes concurrent updates of the row wait
    for each other and re-reads it after the first commits (read committed); SQLite serialises
    writers. The caller commits, with its own task's flip, so a task counts exactly once."""
    row = connection.execute(_COUNT_DOWN, {"p_job_id": job_id, "p_generation": generation,
                                           "p_now": utcnow()}).first()
    return row is not None and row.tasks_left == 0
