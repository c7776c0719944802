"""Tank design problem benchmark: one design evaluation, and each half, after warm-up.

Reference scenario (``examples/optimisation/reference.json``: 2000 kg, 10 years, at most 3
tanks). Timed over the 180 designs of the design-space grid (3 materials x 2 shapes x 3 tank
counts x 10 thicknesses), each evaluated once after a warm-up evaluation in this process (the
numba cache is loaded, the context, flux elements and parent phase are built). The implied
per-design budget is the 60 s wall for 80 x 61 evaluations on 2 workers (24.6 ms per
design, every overhead included); the problem's share should be a small part of it.
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

REFERENCE = Path(__file__).resolve().parents[1] / "examples" / "optimisation" / "reference.json"
#: 60 s wall, 2 workers, population 80, 60 generations (+ the initial one)
IMPLIED_BUDGET_MS = 60.0 * 2 / (80 * 61) * 1e3


def run() -> list[dict]:
    from models.materials import material_table
    from services.optimisation.design import design_space
    from services.optimisation.problem import (build_context, combine, design_layout,
                                               evaluate_demise, evaluate_survivability,
                                               problem_context)
    from services.optimisation.scenario import Scenario
    scenario = Scenario.model_validate_json(REFERENCE.read_text())
    materials = material_table()
    designs = design_space(scenario, 10)

    t0 = time.perf_counter()
    ctx = build_context(scenario, materials)
    first_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    ctx = build_context(scenario, materials)
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    ctx.survivability_scenario  # noqa: B018 - flux elements and panels, built lazily
    surv_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    evaluate_demise(ctx, designs[0], design_layout(ctx, designs[0]))  # parent phase + numba load
    warm = time.perf_counter() - t0
    ctx = problem_context(scenario, materials)
    evaluate_demise(ctx, designs[0], design_layout(ctx, designs[0]))
    evaluate_survivability(ctx, designs[0], design_layout(ctx, designs[0]))

    full, dem, sur = [], [], []
    for d in designs:
        t0 = time.perf_counter()
        a = evaluate_demise(ctx, d, design_layout(ctx, d))  # each half sizes its design once
        t1 = time.perf_counter()
        layout = design_layout(ctx, d)
        b = evaluate_survivability(ctx, d, layout)
        t2 = time.perf_counter()
        json.dumps(combine(ctx, d, layout, a, b))
        t3 = time.perf_counter()
        dem.append(t1 - t0)
        sur.append(t2 - t1)
        full.append(t3 - t0)

    def ms(values, q=None):
        if q is None:
            return statistics.median(values) * 1e3
        return sorted(values)[int(q * (len(values) - 1))] * 1e3

    note = f"reference scenario, median over {len(designs)} grid designs after warm-up"
    return [
        {"name": "tank problem: one design, both halves + combine (median)", "value": ms(full),
         "unit": "ms", "budget": IMPLIED_BUDGET_MS, "better": "lower",
         "notes": note + "; budget = 60 s x 2 workers / (80 x 61) designs, all overheads"},
        {"name": "tank problem: one design, both halves + combine (p95)", "value": ms(full, 0.95),
         "unit": "ms", "better": "lower", "notes": note},
        {"name": "tank problem: demise half (median)", "value": ms(dem), "unit": "ms",
         "better": "lower", "notes": note},
        {"name": "tank problem: survivability half (median)", "value": ms(sur), "unit": "ms",
         "better": "lower", "notes": note},
        {"name": "tank problem: first context in a process", "value": first_build * 1e3,
         "unit": "ms", "better": "lower",
         "notes": "mission budget, including the one-off model-atmosphere table load"},
        {"name": "tank problem: context (mission budget)", "value": build * 1e3, "unit": "ms",
         "better": "lower", "notes": "once per scenario and process (cached)"},
        {"name": "tank problem: survivability scenario (flux elements)", "value": surv_build * 1e3,
         "unit": "ms", "better": "lower", "notes": "once per scenario and process, lazily"},
        {"name": "tank problem: first demise half (parent phase, numba cache load)",
         "value": warm * 1e3, "unit": "ms", "better": "lower",
         "notes": "once per scenario and process (numba cache already on disk)"},
    ]


if __name__ == "__main__":
    for row in run():
        print(f"{row['name']:<70} {row['value']:9.2f} {row['unit']}")
