"""The reference optimisation through the real stack, its queue overhead, and its quality.

* wall time of the reference scenario (2000 kg, 10 years, at most 3 tanks; population 80, 60
  generations) from POST to completed, through uvicorn, Redis, two worker processes and
  PostgreSQL, with an empty design cache (SERVICE.md 5: <= 60 s on 2 cores);
* queue overhead per generation with free models (budget 20 ms): the same scenario again, three
  runs, the design cache holding every design, yet every design sent through the queues (the
  tasks report the cached scores and run no model); the median time from one generation's
  record to the next over the runs' generations: the step (NSGA-II, dispatch, records), the
  messages, the tasks and the hand-off. The
  scheduler sizes a generation's tasks by their measured model time, so free models go out as
  one task per queue; the same run with the tasks forced to evaluation_tasks_per_queue (two)
  is reported beside it;
* in the real run: each generation's wall time less its model time spread over the two workers
  (the sum of its tasks' compute time / 2), and the orchestrator's step alone;
* quality (MODELS.md 7): the front's hypervolume as a fraction of the reference front's (an
  exhaustive sweep: every material x shape x tank count, 91 thicknesses), beside pymoo's NSGA-II
  on the same problem with the same number of evaluations (if pymoo is installed).
"""

from __future__ import annotations

import json
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import httpx
from sqlalchemy import create_engine, text

from benchmarks.stack import backing_services, gateway, workers
from models.materials import material_table
from services.optimisation import optimiser, problem, quality
from services.optimisation.design import decode, design_space, variable_bounds
from services.optimisation.algorithm import optimiser_settings
from services.optimisation.scenario import Scenario
from services.optimisation.local import evaluate_in_worker, init_worker

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = json.loads((ROOT / "examples/optimisation/reference.json").read_text())
SWEEP_THICKNESSES = 91


def optimise_through(base: str, scenario: dict = SCENARIO) -> tuple[dict, float]:
    """POST the scenario, wait until it ends; its job and the wall time. Raises unless it
    completed."""
    with httpx.Client(base_url=base, timeout=60) as client:
        started = time.perf_counter()
        response = client.post("/v1/optimisations", json=scenario)
        response.raise_for_status()
        location = response.headers["location"]
        while True:
            job = client.get(location, headers={"Prefer": "wait=5"}).json()
            if job["status"] in ("completed", "failed", "cancelled"):
                break
        wall = time.perf_counter() - started
    if job["status"] != "completed":
        raise RuntimeError(f"the optimisation ended {job['status']}: {job['error']}")
    return job, wall


FREE = {"DEMISURV_DISPATCH_CACHED_DESIGNS": "true"}
# any model time is worth a task: every half goes out in evaluation_tasks_per_queue tasks
SPLIT = FREE | {"DEMISURV_EVALUATION_CHUNK_S": "1e-9"}


FREE_RUNS = 3  # the machine's speed drifts over seconds: pool three runs' generations


def _per_generation(engine, job_ids: list[str]) -> float:
    """Median time from one generation's record to the next, over the jobs' generations (a
    job's start, when fresh workers load their caches, and its end, the plots, are not in
    it)."""
    gaps = []
    with engine.connect() as c:
        for job_id in job_ids:
            created = [float(t) for (t,) in c.execute(text(
                "SELECT extract(epoch FROM created_at) FROM optimisation_generations "
                "WHERE job_id = :j ORDER BY generation"), {"j": job_id})]
            gaps += [b - a for a, b in zip(created, created[1:])]
    return statistics.median(gaps)


def _stack_run() -> tuple[dict, float, float, float, list[float], list[float]]:
    """The reference run with an empty cache; then the same run with free models, three times
    with tasks sized by their model time and once forced into two tasks per queue."""
    logs = tempfile.mkdtemp(prefix="demisurv-bench-workers-")
    with backing_services() as (env, backing), gateway(env) as base:
        with workers(env, 2, logs):
            job, wall = optimise_through(base)
        with workers(env | FREE, 2, logs):
            free = [optimise_through(base)[0]["id"] for _ in range(FREE_RUNS)]
        with workers(env | SPLIT, 2, logs):
            split = [optimise_through(base)[0]["id"]]
        engine = create_engine(env["DEMISURV_DATABASE_URL"])
        with engine.connect() as c:
            created = dict(c.execute(text(
                "SELECT generation, extract(epoch FROM created_at) FROM optimisation_generations "
                "WHERE job_id = :j ORDER BY generation"), {"j": job["id"]}).all())
            model = dict(c.execute(text(
                "SELECT generation, sum(compute_s) FROM evaluation_tasks WHERE job_id = :j "
                "GROUP BY generation"), {"j": job["id"]}).all())
            steps = [float(s) for (s,) in c.execute(text(
                "SELECT (stats->>'step_s')::float FROM optimisation_generations "
                "WHERE job_id = :j AND generation > 0"), {"j": job["id"]})]
        free_generation = _per_generation(engine, free)
        split_generation = _per_generation(engine, split)
        engine.dispose()
    overhead = [float(created[k + 1] - created[k]) - float(model.get(k, 0.0)) / 2
                for k in sorted(created) if k + 1 in created]
    job["backing"] = backing
    return job, wall, free_generation, split_generation, overhead, steps


def _reference_and_pymoo(pool) -> tuple[list, list | None]:
    scenario = Scenario.model_validate(SCENARIO)
    grid = design_space(scenario, SWEEP_THICKNESSES)
    rows = list(pool.map(evaluate_in_worker, [d.to_dict() for d in grid], chunksize=16))
    reference = [r["objectives"] for r in rows if r["constraint_violation"] == 0]
    reference = [reference[i] for i in quality.non_dominated(reference)]
    try:
        from benchmarks.pymoo_compare import pymoo_nsga2_front
    except ImportError:
        return reference, None
    cache: dict[str, list] = {}

    def evaluate_genes(genes_list):
        designs = [decode(scenario, g) for g in genes_list]
        todo = [d for d in {d.key(): d for d in designs}.values() if d.key() not in cache]
        for d, row in zip(todo, pool.map(evaluate_in_worker, [d.to_dict() for d in todo], chunksize=8)):
            cache[d.key()] = problem.fitness(row)
        return [cache[d.key()] for d in designs]

    settings = optimiser_settings(scenario)
    bounds = optimiser.Bounds(*variable_bounds(scenario))
    try:
        front = pymoo_nsga2_front(evaluate_genes, bounds, settings,
                                  optimiser.evaluation_budget(settings))
    except ImportError:
        return reference, None
    return reference, [list(f[:2]) for f in front]


def run() -> list[dict]:
    job, wall, free_per_generation, split_per_generation, overhead, steps = _stack_run()
    ours = [r["objectives"] for r in job["result"]["front"]]
    with ProcessPoolExecutor(2, initializer=init_worker,
                             initargs=(SCENARIO, material_table(), None)) as pool:
        reference, pymoo_front = _reference_and_pymoo(pool)
    notes = (f"{job['result']['evaluations']} designs evaluated, {job['result']['cache_hits']} "
             f"cache hits; {job['backing']}, two worker processes, 2 cores")
    rows = [
        {"name": "optimisation: reference scenario through the stack (80 x 60)", "value": wall,
         "unit": "s", "budget": 60.0, "notes": notes},
        {"name": "optimisation: queue overhead per generation, free models", "budget": 20.0,
         "value": free_per_generation * 1e3, "unit": "ms",
         "notes": "the run again, every design sent through the queues with its cached score; "
                  f"median time from one generation's record to the next over {FREE_RUNS} "
                  "runs; one task per queue (tasks sized by measured model time)"},
        {"name": "optimisation: the same, two tasks per queue", "value":
         split_per_generation * 1e3, "unit": "ms",
         "notes": "every half split in evaluation_tasks_per_queue tasks whatever its model time"},
        {"name": "optimisation: idle time per generation in the real run (median)",
         "value": statistics.median(overhead) * 1e3, "unit": "ms",
         "notes": "generation wall time less its model time over two workers"},
        {"name": "optimisation: orchestrator step per generation (median)",
         "value": statistics.median(steps) * 1e3, "unit": "ms",
         "notes": "NSGA-II step, fitness from the cache, record written"},
        {"name": "optimisation: hypervolume / reference front's", "better": "higher",
         "value": quality.hypervolume_ratio(ours, reference), "unit": "ratio", "budget": 0.98,
         "notes": f"reference: exhaustive sweep, {SWEEP_THICKNESSES} thicknesses"},
    ]
    if pymoo_front is not None:
        rows.append({"name": "optimisation: pymoo NSGA-II hypervolume / reference front's",
                     "value": quality.hypervolume_ratio(pymoo_front, reference), "unit": "ratio",
                     "better": "higher", "notes": "same problem, settings and evaluations"})
    return rows
