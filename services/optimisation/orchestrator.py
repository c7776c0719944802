"""Optimisation and design-space sweep jobs: the generation state machine in the database.

SERVICE.md section 4. A job is a sequence of generation records (``optimisation_generations``),
each written once:

* record k holds the population P_k with its fitness and hypervolume, the genes generation k
  evaluates (P_0 for k = 0, the offspring Q_k after) with their design keys, the scores the
  design cache (``design_evaluations``) held of them, and the optimiser's RNG state;
* the orchestrator's step for k (:func:`step`) writes record k and sends the halves the cache
  lacks as chunked tasks (``evaluation_tasks``) on the ``demise`` and ``survivability`` queues,
  as many per half as its measured model time is worth; one transaction, committed before any
  message is sent; it never waits for them;
* each evaluation task (:func:`evaluate_chunk`) writes its half of each design, with its
  scores, to the cache, flips its own ``done`` flag (reporting the scores) and counts the
  generation's ``tasks_left`` down, in one transaction; the task whose count reaches 0 marks
  the generation evaluated and enqueues the step for k + 1 (a database barrier: a task
  delivered twice counts once; a worker killed mid-task leaves its task undone for the
  reconciler);
* the step for k + 1 reads the fitness of generation k's candidates from the known and the
  reported scores (keyed by design, never by arrival order), runs the NSGA-II step (a pure
  function of the stored population, fitness and RNG state) and writes record k + 1; after the
  last generation it stores the front and its plots with the job.
* :func:`reconcile` (every few seconds, from the orchestrator worker's beat) re-sends the tasks
  of a running job that have been outstanding for longer than a setting and a lost step, so a
  job whose worker died or whose broker lost its messages finishes with the same front.

A design-space sweep is the same machine with one generation whose candidates are the grid.
"""

from __future__ import annotations

import logging
import math
import time
from collections import OrderedDict
from datetime import timedelta
from typing import Any, Callable, Iterable, Mapping

from sqlalchemy import (Connection, String, and_, bindparam, case, func, insert, select, true,
                        update)
from sqlalchemy.dialects import postgresql, sqlite
from sqlalchemy.orm import Session

from services.platform import jobs

from services.optimisation import optimiser

from services.optimisation import quality
from services.optimisation import problem
from services.platform.db import session_scope
from services.platform.materials import materials as material_database
from services.platform.orm import (FINAL_STATUSES, DesignEvaluation, Document, EvaluationTask, Job,
                          JSONType, OptimisationGeneration, UTCDateTime, utcnow)
from services.platform.settings import get_settings

log = logging.getLogger(__name__)

KIND_OPTIMISATION = "optimisation"
KIND_DESIGN_SWEEP = "design_sweep"
STEP_TASK = "demisurv.orchestrator.optimisation_step"
EVALUATE_TASKS = {"demise": "demisurv.demise.evaluate_designs",
                  "survivability": "demisurv.survivability.evaluate_designs"}
HALVES = tuple(EVALUATE_TASKS)

Send = Callable[..., None]  # send(task_name, *args)


# -- the problem of a job ------------------------------------------------------------------

class JobProblem:
    """Everything a step or a task needs about a job's scenario, built once per call."""

    def __init__(self, job: Job, session: Session):
        self.kind = job.kind
        document = job.input
        self.sweep_points = document.get("thickness_points") if job.kind == KIND_DESIGN_SWEEP else None
        self.scenario = problem.Scenario.model_validate(document["scenario"])
        self.materials = material_database(session, get_settings())
        self.key = problem.scenario_key(self.scenario, self.materials)
        self.bounds = optimiser.Bounds.from_gene_space(*problem.gene_space(self.scenario))
        self.settings = optimiser_settings(self.scenario)
        self._decode = problem.decoder(self.scenario)
        self._context = None

    @property
    def context(self):
        if self._context is None:
            self._context = problem.problem_context(self.scenario, self.materials)
        return self._context

    @property
    def last_generation(self) -> int:
        """Index of the last record that evaluates candidates (the final record is one more):
        ``generations`` counts evaluated populations, the initial one included."""
        return 0 if self.kind == KIND_DESIGN_SWEEP else self.settings.generations - 1

    def designs(self, genes: Iterable[list[float]]) -> list[problem.Design]:
        return [self._decode(g) for g in genes]


_problems: OrderedDict[str, JobProblem] = OrderedDict()


def job_problem(session: Session, job: Job | str) -> JobProblem:
    """The job's problem (given the job or its id), built once per process: a job's input never
    changes, and its materials are those of its first task (a material redefined mid-job does
    not split it)."""
    job_id = job if isinstance(job, str) else job.id
    p = _problems.get(job_id)
    if p is None:
        if isinstance(job, str):
            job = session.get(Job, job_id)
        p = _problems[job_id] = JobProblem(job, session)
        while len(_problems) > 16:
            _problems.popitem(last=False)
    return p


def optimiser_settings(scenario: problem.Scenario) -> optimiser.OptimiserSettings:
    o = scenario.optimiser
    return optimiser.OptimiserSettings(
        population=o.population, generations=o.generations,
        crossover_probability=o.crossover_probability,
        mutation_probability=o.mutation_probability, eta_crossover=o.eta_crossover,
        eta_mutation=o.eta_mutation, seed=o.seed)


def job_input(scenario: dict, thickness_points: int | None = None) -> dict:
    return {"scenario": scenario} | ({"thickness_points": thickness_points}
                                     if thickness_points else {})


# -- the hot path's statements ---------------------------------------------------------------

# Built once, run as Core on the session's connection: composing SQLAlchemy expressions and
# loading ORM objects cost more CPU than PostgreSQL takes to run the statements (SERVICE.md 5
# budgets the whole generation round trip at 20 ms). Bound parameters are filled at execution.
_jobs, _generations = Job.__table__, OptimisationGeneration.__table__
_tasks, _cache = EvaluationTask.__table__, DesignEvaluation.__table__

# the job's state with its records for generations p_generations (none, one or two rows)
_STATE = (select(_jobs.c.status.label("job_status"), _jobs.c.cancel_requested, _jobs.c.progress,
                 *(c for c in _generations.c if c.name not in ("job_id", "stats")))
          .select_from(_jobs.outerjoin(_generations, and_(
              _generations.c.job_id == _jobs.c.id,
              _generations.c.generation.in_(bindparam("p_generations", expanding=True)))))
          .where(_jobs.c.id == bindparam("p_job_id")))
_JOB_PROGRESS = (update(_jobs)
                 .where(_jobs.c.id == bindparam("p_job_id"),
                        _jobs.c.status.in_(("queued", "running")))
                 .values(status="running", progress=bindparam("p_progress", type_=JSONType),
                         started_at=func.coalesce(_jobs.c.started_at,
                                                  bindparam("p_now", type_=UTCDateTime)),
                         updated_at=bindparam("p_now", type_=UTCDateTime)))
_INSERT_RECORD = insert(_generations)
_INSERT_TASKS = insert(_tasks)


def _keyed(*columns) -> dict[str, Any]:
    """A design-cache lookup by a list of design keys, per dialect. On PostgreSQL one index
    probe per key (a LATERAL join over the array of keys): ``design_key = ANY(keys)`` is
    planned as a scan of every row of the scenario (1.5 ms per thousand cached designs, and
    10 ms as the prepared statement's generic plan); the probes take under 1 ms for 80 keys
    whatever the cache holds. Elsewhere an expanding IN."""
    keys = func.unnest(bindparam("p_keys", type_=postgresql.ARRAY(String))).table_valued(
        "design_key").render_derived(name="keys")
    row = (select(*columns)
           .where(_cache.c.scenario_key == bindparam("p_scenario_key"),
                  _cache.c.design_key == keys.c.design_key)
           .limit(1).lateral("cached"))
    return {"postgresql": select(*row.c).select_from(keys).join(row, true()),
            "default": select(*columns).where(
                _cache.c.scenario_key == bindparam("p_scenario_key"),
                _cache.c.design_key.in_(bindparam("p_keys", expanding=True)))}


_HALVES = _keyed(_cache.c.design_key, _cache.c.demise, _cache.c.survivability)
_SCORES = _keyed(_cache.c.design_key, _cache.c.demise.is_not(None).label("demise"),
                 _cache.c.survivability.is_not(None).label("survivability"),
                 _cache.c.liquid_mass_fraction, _cache.c.constraint_violation,
                 _cache.c.probability_of_no_penetration)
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
_GENERATION_TASKS = select(_tasks.c.kind, _tasks.c.compute_s, _tasks.c.scores).where(
    _tasks.c.job_id == bindparam("p_job_id"), _tasks.c.generation == bindparam("p_generation"))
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


# -- the design cache ------------------------------------------------------------------------

def _by_key(connection: Connection, statements: dict, scenario_key: str, keys: Iterable[str]):
    statement = statements.get(connection.dialect.name, statements["default"])
    keys = sorted(set(keys))
    for start in range(0, len(keys), 500):
        yield from connection.execute(statement, {"p_scenario_key": scenario_key,
                                                  "p_keys": keys[start:start + 500]})


def scores(connection: Connection, scenario_key: str, keys: Iterable[str]) -> dict[str, Any]:
    """Per design key: which halves the cache holds (``.demise``, ``.survivability``) and
    their scores (``.liquid_mass_fraction``, ``.constraint_violation``,
    ``.probability_of_no_penetration``), without loading the halves."""
    return {row.design_key: row for row in _by_key(connection, _SCORES, scenario_key, keys)}


def halves(connection: Connection, scenario_key: str,
           keys: Iterable[str]) -> dict[str, tuple[dict | None, dict | None]]:
    """The cached (demise, survivability) halves, per design key."""
    return {key: (d, s) for key, d, s in _by_key(connection, _HALVES, scenario_key, keys)}


def _store_halves(connection: Connection, scenario_key: str, half: str,
                  values: list[tuple[str, dict, dict]]) -> None:
    """One multi-row upsert of one half of several designs with its scores, ``(design key,
    half, scores)`` (keys sorted: concurrent writers lock rows in the same order)."""
    if not values:
        return
    dialect = connection.dialect.name
    upsert = postgresql.insert if dialect == "postgresql" else sqlite.insert
    now = utcnow()
    statement = upsert(DesignEvaluation).values([
        {"scenario_key": scenario_key, "design_key": key, "created_at": now, half: value} | scored
        for key, value, scored in sorted(values, key=lambda row: row[0])])
    columns = [half, *values[0][2]]
    connection.execute(statement.on_conflict_do_update(
        index_elements=["scenario_key", "design_key"],
        set_={c: statement.excluded[c] for c in columns}))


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


def _half_scores(p: JobProblem, half: str, design: problem.Design, value: dict) -> dict:
    bad = _non_finite(value)
    if bad:
        raise ValueError(f"the {half} model returned a non-finite {bad} for design "
                         f"{design.key()}: {value}")
    if half == "demise":
        lmf, violation = problem.demise_scores(p.context, design, value)
        return {"liquid_mass_fraction": lmf, "constraint_violation": violation}
    return {"probability_of_no_penetration": problem.survivability_score(value)}


# -- the orchestrator's step -------------------------------------------------------------------

class NotReady(Exception):
    """A step arrived before the generation it builds on was evaluated (a duplicate, or a
    hand-off whose commit was lost): nothing to do; the hand-off or the reconciler sends it
    again when it is due."""


def step(job_id: str, generation: int, send: Send) -> None:
    """Make generation ``generation`` exist and be under evaluation (or finish the job): one
    transaction, committed before any message is sent."""
    try:
        _step(job_id, generation, send)
    except NotReady as exc:
        log.info("%s; skipping", exc)


def _step(job_id: str, generation: int, send: Send) -> None:
    to_send: list[tuple] = []
    with session_scope(redoable=True) as session:
        connection = session.connection()

        def state(generation: int) -> list:
            return connection.execute(_STATE, {"p_job_id": job_id,
                                               "p_generations": [generation - 1, generation]}).all()

        rows = state(generation)
        if not rows or rows[0].job_status in FINAL_STATUSES:
            return
        if rows[0].cancel_requested:
            jobs.cancel_job(session, job_id)
            return
        p = job_problem(session, job_id)
        progress = dict(rows[0].progress or {"evaluations": 0, "cache_hits": 0})
        while True:
            records = {r.generation: r._mapping for r in rows if r.generation is not None}
            previous, record = records.get(generation - 1), records.get(generation)
            if record is not None and record["status"] == "final":  # finishing was interrupted
                _finish(session, p, job_id, generation, progress)
                return
            if record is None:
                record, messages = _create_record(connection, p, job_id, generation, previous)
                if record is None or record["status"] == "final":  # the job is done
                    _finish(session, p, job_id, generation, progress)
                    return
                to_send += messages
                progress["evaluations"] += record["stats"]["evaluated"]
                progress["cache_hits"] += record["stats"]["designs"] - record["stats"]["evaluated"]
            if record["status"] != "evaluated":
                break
            generation += 1  # everything was cached: go on without a round trip
            rows = state(generation)
        progress["generation"] = generation + 1
        progress["generations"] = p.last_generation + 1
        if record["hypervolume"] is not None:
            progress["hypervolume"] = record["hypervolume"]
        connection.execute(_JOB_PROGRESS, {"p_job_id": job_id, "p_progress": progress,
                                           "p_now": utcnow()})
        session.commit()
    for args in to_send:
        send(*args)


def _create_record(connection: Connection, p: JobProblem, job_id: str, generation: int,
                   previous) -> tuple[dict | None, list[tuple]]:
    """Write record ``generation``; return it as a mapping (None after a sweep's one
    generation) and the evaluation messages to send once committed."""
    started = time.perf_counter()
    cost: dict[str, float] = {}
    found: dict[str, dict] = {half: {} for half in HALVES}
    if generation == 0:
        if p.kind == KIND_DESIGN_SWEEP:
            designs = problem.design_space(p.scenario, p.sweep_points)
            genes = [problem.encode(p.scenario, d) for d in designs]
            rng_state: dict = {}
        else:
            genes, rng_state = optimiser.initial_population(p.settings, p.bounds)
        population, fitness, candidates = genes, None, genes
    else:
        if previous is None or previous["status"] != "evaluated":
            raise NotReady(f"generation {generation - 1} of job {job_id} is not evaluated")
        if p.kind == KIND_DESIGN_SWEEP:  # one generation: the grid
            return None, []
        evaluated, found, cost = _fitness(connection, p, job_id, previous)
        pool_scores = (evaluated if generation == 1
                       else [*previous["population_fitness"], *evaluated])
        if generation == 1:  # P_0 was the candidate set itself
            parents, parent_scores, offspring, offspring_scores = (previous["candidates"],
                                                                   evaluated, [], [])
        else:
            parents, parent_scores = previous["population"], previous["population_fitness"]
            offspring, offspring_scores = previous["candidates"], evaluated
        if generation > p.last_generation:  # survivors only: the final population
            chosen = optimiser.select_survivors(p.settings, p.bounds, parents, parent_scores,
                                                offspring, offspring_scores)
            pool = [*parents, *offspring]
            record = _record(job_id, generation, "final", [pool[i] for i in chosen],
                             [list(pool_scores[i]) for i in chosen], [], [],
                             previous["rng_state"], {"step_s": time.perf_counter() - started},
                             None)
            connection.execute(_INSERT_RECORD, record)
            return record, []
        nxt = optimiser.next_generation(p.settings, p.bounds, parents, parent_scores, offspring,
                                        offspring_scores, previous["rng_state"])
        population, fitness = nxt.population, [list(f) for f in nxt.fitness]
        candidates, rng_state = nxt.offspring, nxt.rng_state
    keys, known, tasks, stats = _dispatch(connection, p, job_id, generation, candidates, cost,
                                          found)
    stats["step_s"] = time.perf_counter() - started
    record = _record(job_id, generation, "evaluating" if tasks else "evaluated", population,
                     fitness, candidates, keys, rng_state, stats, known)
    connection.execute(_INSERT_RECORD, record)
    if tasks:
        connection.execute(_INSERT_TASKS, tasks)
    return record, [(EVALUATE_TASKS[t["kind"]], job_id, generation, t["kind"], t["chunk"])
                    for t in tasks]


def _record(job_id, generation, status, population, fitness, candidates, candidate_keys,
            rng_state, stats, known_scores) -> dict:
    """A generation record, written once. Its hypervolume is its population's (none for
    generation 0, whose population is its candidates, not yet evaluated)."""
    now = utcnow()
    return {"job_id": job_id, "generation": generation, "status": status,
            "population": population, "population_fitness": fitness, "candidates": candidates,
            "candidate_keys": candidate_keys, "known_scores": known_scores,
            "rng_state": rng_state,
            "hypervolume": None if fitness is None else hypervolume_of(fitness),
            "stats": stats, "created_at": now, "tasks_left": stats.get("tasks", 0),
            "evaluated_at": None if status == "evaluating" else now}


def _dispatch(connection: Connection, p: JobProblem, job_id: str, generation: int,
              candidates: list, cost: dict[str, float], found: dict[str, dict]
              ) -> tuple[list[str], dict, list[dict], dict]:
    """The candidates' design keys; the scores the cache holds of the halves not sent (half ->
    key -> score); the evaluation tasks of the others (rows to insert), each half in as many
    chunks as its estimated model time is worth (:func:`_chunks`); and the generation's counts.
    ``found``: the scores of the generation before's candidates, which the cache holds (an
    offspring identical to one of them is not looked up)."""
    decoded = p.designs(candidates)
    keys = [d.key() for d in decoded]
    designs = dict(zip(keys, decoded))
    known = {half: {k: found[half][k] for k in designs if k in found[half]} for half in HALVES}
    unknown = [k for k in designs if not all(k in known[half] for half in HALVES)]
    for k, row in scores(connection, p.key, unknown).items():
        for half in HALVES:
            if getattr(row, half):
                known[half][k] = _score(half, row._mapping)
    settings = get_settings()
    tasks: list[dict] = []
    now = utcnow()
    for half in HALVES:
        missing = [k for k in sorted(designs)
                   if settings.dispatch_cached_designs or k not in known[half]]
        chunks = _chunks(len(missing), cost.get(half), settings)
        # round-robin: chunks of equal size, and equal mixes of cheap and costly designs. A
        # benchmark that sends cached designs through the queues (dispatch_cached_designs)
        # sends their scores with them: the task reports them and runs no model (SERVICE.md 5)
        tasks += [{"job_id": job_id, "generation": generation, "kind": half, "chunk": chunk,
                   "design_keys": part, "done": False, "sent_at": now, "finished_at": None,
                   "compute_s": None, "scores": {k: known[half][k] for k in part
                                                 if k in known[half]}}
                  for chunk in range(chunks) for part in [missing[chunk::chunks]]]
    cached_count = sum(k in known["demise"] and k in known["survivability"] for k in designs)
    stats = {"designs": len(candidates), "unique": len(designs), "cached": cached_count,
             "evaluated": len(designs) - cached_count, "tasks": len(tasks)}
    if settings.dispatch_cached_designs:  # every score travels with its task
        known = {half: {} for half in HALVES}
    return keys, known, tasks, stats


def _chunks(designs: int, seconds_per_design: float | None, settings) -> int:
    """How many tasks a half's ``designs`` go out in: ``evaluation_tasks_per_queue``, or fewer
    when their model time, estimated from the generation before, is worth fewer (a task costs
    a few milliseconds of queue and database round trips whatever it holds)."""
    most = min(settings.evaluation_tasks_per_queue, designs)
    if seconds_per_design is None or most <= 1:
        return most
    worth = math.ceil(designs * seconds_per_design / settings.evaluation_chunk_s)
    return max(1, min(most, worth))


def _score(half: str, columns: Mapping[str, Any]) -> list | float | None:
    """A half's score as the tasks report it, from its design-cache columns (a cache row, or
    what :func:`_half_scores` computed): [LMF, violation] or PNP."""
    if half == "demise":
        return [columns["liquid_mass_fraction"], columns["constraint_violation"]]
    return columns["probability_of_no_penetration"]


def _fitness(connection: Connection, p: JobProblem, job_id: str,
             previous) -> tuple[list[list[float]], dict[str, dict], dict[str, float]]:
    """(LMF, PNP, constraint violation) of each candidate of the ``previous`` generation, in
    order, from the scores the cache held at its dispatch and those its tasks reported; those
    scores (half -> key -> score); and the model seconds per design its tasks measured, per
    half."""
    known = previous["known_scores"] or {half: {} for half in HALVES}
    found = {half: dict(known[half]) for half in HALVES}
    seconds = {half: [0.0, 0] for half in HALVES}
    for task in connection.execute(_GENERATION_TASKS, {"p_job_id": job_id,
                                                      "p_generation": previous["generation"]}):
        found[task.kind].update(task.scores)
        seconds[task.kind][0] += task.compute_s
        seconds[task.kind][1] += len(task.scores)
    out = []
    demise, survivability = found["demise"], found["survivability"]
    for key in previous["candidate_keys"]:
        if key not in demise or key not in survivability:
            raise RuntimeError(f"design {key} has no complete evaluation")
        lmf, violation = demise[key]
        out.append(problem.scored_fitness(p.scenario, lmf, violation, survivability[key]))
    return out, found, {half: total / count for half, (total, count) in seconds.items() if count}


def _rows(connection: Connection, p: JobProblem, genes: list[list[float]]) -> list[dict]:
    designs = {d.key(): d for d in p.designs(genes)}
    cache = halves(connection, p.key, designs)
    return [problem.combine(p.context, d, *cache[k]) for k, d in designs.items()
            if k in cache and None not in cache[k]]


def front_of(rows: list[dict]) -> list[dict]:
    feasible = [r for r in rows if r["constraint_violation"] == 0]
    indices = quality.non_dominated([r["objectives"] for r in feasible])
    return sorted((feasible[i] for i in indices), key=lambda r: r["liquid_mass_fraction"])


FRONT_COLUMNS = ("material", "tanks", "thickness_mm", "shape", "liquid_mass_fraction",
                 "probability_of_no_penetration", "tank_mass_kg", "propellant_mass_kg",
                 "mass_ratio", "max_pressure_mpa", "impact_energy_j", "casualty_area_m2")


def front_csv(front: list[dict]) -> str:
    import csv
    import io

    out = io.StringIO()
    writer = csv.DictWriter(out, FRONT_COLUMNS, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(front)
    return out.getvalue()


def hypervolume_of(fitness: Iterable[list[float]]) -> float:
    """Hypervolume of the feasible designs' (LMF, PNP) in the unit square: both objectives lie
    in [0, 1], so the ideal is (1, 1), the nadir (0, 0) and the reference point, 10 % of the
    range below the nadir (MODELS.md 7), (-0.1, -0.1)."""
    points = [f[:2] for f in fitness if f[2] == 0]
    if not points:
        return 0.0
    front = [points[i] for i in quality.non_dominated(points)]
    return quality.normalised_hypervolume(front, ideal=(1.0, 1.0), nadir=(0.0, 0.0))


def _finish(session: Session, p: JobProblem, job_id: str, generation: int,
            progress: dict) -> None:
    from services.optimisation.plots import front_figure, trend_figure

    if p.kind == KIND_DESIGN_SWEEP:
        record = session.get(OptimisationGeneration, (job_id, 0))
        rows = _rows(session.connection(), p, record.candidates)
    else:
        record = session.get(OptimisationGeneration, (job_id, generation))
        rows = _rows(session.connection(), p, record.population)
    front = front_of(rows)
    job = jobs.get_job(session, job_id)
    counts = progress | {"generation": p.last_generation + 1,
                         "generations": p.last_generation + 1}
    result = {
        "front": front,
        "hypervolume": hypervolume_of([problem.fitness(r) for r in rows]),
        "evaluations": counts["evaluations"], "cache_hits": counts["cache_hits"],
        "generations": p.last_generation + 1,
        "timings": {"wall_s": (utcnow() - job.created_at).total_seconds()},
    }
    counts["hypervolume"] = result["hypervolume"]
    artifacts = {"front.png": ("image/png", front_figure(front, "png", all_points=rows)),
                 "front.svg": ("image/svg+xml", front_figure(front, "svg", all_points=rows))}
    if p.kind == KIND_DESIGN_SWEEP:
        result["designs"] = rows
        artifacts["trends.png"] = ("image/png", trend_figure(rows, "png"))
    jobs.complete_job(session, job_id, result, progress=counts, artifacts=artifacts)


# -- the evaluation tasks ---------------------------------------------------------------------

def evaluate_chunk(job_id: str, generation: int, half: str, chunk: int, send: Send) -> None:
    """Evaluate one half of a chunk of designs, record it, and hand off if it was the last:
    one transaction, so a task killed midway leaves nothing behind but an undone task."""
    ids = {"p_job_id": job_id, "p_generation": generation, "p_kind": half, "p_chunk": chunk}
    with session_scope(redoable=True) as session:
        connection = session.connection()
        row = connection.execute(_TASK, ids).first()
        if row is None or row.status in FINAL_STATUSES:
            return  # done already (a redelivery), or the job is over
        p = job_problem(session, job_id)
        started = time.perf_counter()
        evaluate = problem.evaluate_demise if half == "demise" else problem.evaluate_survivability
        values, reported = [], dict(row.scores)  # the scores sent with it (see _dispatch)
        for key in row.design_keys:
            if key in reported:
                continue
            design = problem.Design.from_key(key)
            value = evaluate(p.context, design)
            scored = _half_scores(p, half, design, value)
            values.append((key, value, scored))
            reported[key] = _score(half, scored)
        _store_halves(connection, p.key, half, values)
        flipped = connection.execute(_FLIP, ids | {
            "p_now": utcnow(), "p_compute_s": time.perf_counter() - started,
            "p_scores": reported}).first()
        handed_off = flipped is not None and count_down(connection, job_id, generation)
        session.commit()
    if handed_off:
        send(STEP_TASK, job_id, generation + 1)


def count_down(connection: Connection, job_id: str, generation: int) -> bool:
    """Count a task of the generation done; True for the one caller whose count reached 0,
    which marks the generation evaluated. PostgreSQL makes concurrent updates of the row wait
    for each other and re-reads it after the first commits (read committed); SQLite serialises
    writers. The caller commits, with its own task's flip, so a task counts exactly once."""
    row = connection.execute(_COUNT_DOWN, {"p_job_id": job_id, "p_generation": generation,
                                           "p_now": utcnow()}).first()
    return row is not None and row.tasks_left == 0


# -- the reconciler --------------------------------------------------------------------------

def reconcile(send: Send, stale_s: float | None = None) -> dict[str, int]:
    """Re-send what running jobs are missing: stale tasks, lost hand-offs, lost steps."""
    stale_s = get_settings().reconcile_stale_s if stale_s is None else stale_s
    cutoff = utcnow() - timedelta(seconds=stale_s)
    counts = {"tasks": 0, "steps": 0}
    with session_scope(redoable=True) as session:
        active = session.scalars(select(Job).where(
            Job.kind.in_((KIND_OPTIMISATION, KIND_DESIGN_SWEEP)),
            Job.status.in_(("queued", "running")))).all()
        for job in active:
            latest = session.scalars(select(OptimisationGeneration).where(
                OptimisationGeneration.job_id == job.id)
                .order_by(OptimisationGeneration.generation.desc()).limit(1)).first()
            if latest is None or latest.status == "final" or job.cancel_requested:
                if job.updated_at < cutoff:
                    send(STEP_TASK, job.id, latest.generation if latest else 0)
                    counts["steps"] += 1
                continue
            if latest.status == "evaluated":
                if (latest.evaluated_at or latest.created_at) < cutoff:
                    send(STEP_TASK, job.id, latest.generation + 1)
                    counts["steps"] += 1
                continue
            # evaluating: its undone tasks (the count reaches 0 with the last one's commit)
            outstanding = session.scalars(select(EvaluationTask).where(
                EvaluationTask.job_id == job.id, EvaluationTask.generation == latest.generation,
                EvaluationTask.done.is_(False))).all()
            for task in outstanding:
                if task.sent_at < cutoff:
                    task.sent_at = utcnow()
                    session.commit()
                    send(EVALUATE_TASKS[task.kind], job.id, task.generation, task.kind, task.chunk)
                    counts["tasks"] += 1
    return counts


# -- reading a job -------------------------------------------------------------------------

def generations(session: Session, job: Job) -> list[dict[str, Any]]:
    p = job_problem(session, job)
    out = []
    for record in session.scalars(select(OptimisationGeneration).where(
            OptimisationGeneration.job_id == job.id).order_by(OptimisationGeneration.generation)):
        genes = record.population if record.population_fitness is not None else []
        fitness = record.population_fitness or []
        out.append({
            "generation": record.generation, "status": record.status,
            "hypervolume": record.hypervolume, "stats": record.stats,
            "created_at": record.created_at.isoformat(),
            "evaluated_at": record.evaluated_at.isoformat() if record.evaluated_at else None,
            "population": [d.to_dict() | {"objectives": f[:2], "constraint_violation": f[2]}
                           for d, f in zip(p.designs(genes), fitness)],
        })
    return out
