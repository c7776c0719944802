"""A robust optimisation of the reference scenario through the real stack (SERVICE.md 5: 80 x
60 with 32 sampled re-entries per design in at most 3 minutes, gateway + Redis + two worker
processes + PostgreSQL, an empty design cache).

``examples/optimisation/robust.json``: the reference scenario, maximising the probability that
every tank demises over 32 samples of eight uncertain inputs (common random numbers), under
the 95th percentile of the tanks' E_c at most 1e-4. Reported beside the wall time: the model
time of the demise and survivability halves from the tasks' compute times, the designs
evaluated, and the demise half's time per design (N tank trajectories after the samples'
shared parent phases).
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from sqlalchemy import create_engine, text

from benchmarks.bench_optimisation import optimise_through
from benchmarks.stack import backing_services, gateway, workers

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = json.loads((ROOT / "examples/optimisation/robust.json").read_text())


def run() -> list[dict]:
    logs = tempfile.mkdtemp(prefix="demisurv-bench-robust-")
    with backing_services() as (env, backing), gateway(env) as base:
        with workers(env, 2, logs):
            job, wall = optimise_through(base, SCENARIO)
        engine = create_engine(env["DEMISURV_DATABASE_URL"])
        with engine.connect() as c:
            model = dict(c.execute(text(
                "SELECT kind, sum(compute_s) FROM evaluation_tasks WHERE job_id = :j "
                "GROUP BY kind"), {"j": job["id"]}).all())
        engine.dispose()
    result = job["result"]
    evaluated = result["evaluations"]
    front = result["front"]
    p = [r["robust"]["demise_probability"] for r in front]
    samples = SCENARIO["uncertainty"]["samples"]
    notes = (f"{evaluated} designs evaluated, {result['cache_hits']} cache hits; model time "
             f"demise {model.get('demise', 0):.1f} s, survivability "
             f"{model.get('survivability', 0):.1f} s; front of {len(front)} designs, "
             f"P(all tanks demise) {min(p):.3f} to {max(p):.3f}; {backing}, two worker "
             "processes, 2 cores")
    return [
        {"name": f"robust optimisation: reference scenario, 80 x 60, {samples} samples per "
                 "design, through the stack", "value": wall, "unit": "s", "budget": 180.0,
         "notes": notes},
        {"name": "robust optimisation: demise half per design (N tank trajectories)",
         "value": model.get("demise", 0.0) / max(evaluated, 1) * 1e3, "unit": "ms",
         "notes": f"{samples} samples; the samples' parent phases are shared by every design"},
    ]
