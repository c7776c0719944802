"""Ground casualty risk (issue 11): what the risk step adds to a design's evaluation, the risk
block of a re-entry analysis, and a casualty assessment through the stack with Prefer: wait."""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import httpx

from benchmarks.stack import backing_services, gateway, workers
from benchmarks.timing import median_seconds
from models.casualty.population import default_grid
from models.materials import material_table
from services.analyses.casualty.risk import casualty_risk
from services.analyses.reentry.run import run_reentry
from services.analyses.reentry.schema import CasualtyConfig
from services.optimisation.design import Design
from services.optimisation.problem import design_layout, evaluate_demise, problem_context
from services.optimisation.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
CONFIG = json.loads((ROOT / "examples/casualty/reference.json").read_text())
SCENARIO = json.loads((ROOT / "examples/optimisation/reference.json").read_text())


def _per_design_us() -> tuple[float, float]:
    """(the risk step of one design, the first in a process: its tables) in microseconds."""
    materials = material_table()
    ctx = problem_context(Scenario.model_validate(SCENARIO), materials)
    design = Design("Ti-6Al-4V", 2, 2.0, "cylinder")
    half = evaluate_demise(ctx, design, design_layout(ctx, design))
    started = time.perf_counter()
    ctx.casualty_expectation(half["casualty_area_m2"])  # builds the tables once
    first = time.perf_counter() - started
    step = median_seconds(lambda: ctx.casualty_expectation(half["casualty_area_m2"]), 5000, warmup=10)
    return step * 1e6, first * 1e6


def _risk_block_ms() -> float:
    config = CasualtyConfig.model_validate(CONFIG)
    result = run_reentry(config, material_table())
    grid = default_grid()
    return median_seconds(lambda: casualty_risk(config, result, grid), 50, warmup=2) * 1e3


def _through_the_stack_s() -> list[float]:
    logs = tempfile.mkdtemp(prefix="demisurv-bench-casualty-")
    walls = []
    with backing_services() as (env, _), gateway(env) as base, workers(env, 1, logs):
        with httpx.Client(base_url=base, timeout=120) as c:
            for _ in range(6):
                started = time.perf_counter()
                response = c.post("/v1/casualty-assessments", json=CONFIG, headers={"Prefer": "wait=60"})
                walls.append(time.perf_counter() - started)
                assert response.status_code == 200, response.text
    return walls


def run() -> list[dict]:
    step_us, first_us = _per_design_us()
    block_ms = _risk_block_ms()
    walls = _through_the_stack_s()
    warm = sorted(walls[1:])
    return [
        {"name": "casualty: risk step per design (E_c of the tanks), median", "value": step_us / 1e3,
         "unit": "ms", "budget": 0.1, "notes": f"tables built once per process: {first_us / 1e3:.2f} ms"},
        {"name": "casualty: risk block of a re-entry analysis (5 objects), median", "value": block_ms,
         "unit": "ms", "notes": "latitude bands, population projected to the year, DCA, verdicts"},
        {"name": "casualty: assessment through the stack with Prefer: wait (median of 5)",
         "value": warm[len(warm) // 2], "unit": "s", "budget": 1.0,
         "notes": f"first request in a fresh worker: {walls[0]:.2f} s (report and figure included)"},
    ]
