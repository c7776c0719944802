"""Optimiser step (services/optimisation/optimiser.py): the orchestrator's CPU per generation, population 80.

The step (NSGA-II survivor selection over population + offspring, DCD tournament, SBX and
polynomial mutation, RNG state in and out of JSON form) is one part of SERVICE.md 5's "queue
overhead per generation <= 20 ms" budget; the JSON round-trip of what the orchestrator stores per
generation is reported beside it. Also the optimiser's quality on ZDT1 (4800 evaluations) as a
sanity figure for the hypervolume measure.
"""

from __future__ import annotations

import json
import math
import random
import time

from services.optimisation.optimiser import (
    Bounds,
    OptimiserSettings,
    initial_population,
    next_generation,
    optimise,
)
from services.optimisation.quality import normalised_hypervolume
from benchmarks.timing import median_seconds

# the tank problem's gene layout: material (3), tanks 1..3, thickness 0.5..5 mm, shape (2)
TANK_LIKE = Bounds([0, 1, 0.5, 0], [2, 3, 5.0, 1], [True, True, False, True])


def _fitness(genes):
    m, n, t, s = (math.floor(genes[0] + 0.5), math.floor(genes[1] + 0.5), genes[2], math.floor(genes[3] + 0.5))
    violation = 0.2 if (n >= 3 and t > 4.5) else 0.0  # a few infeasible designs, as with the fit check
    return (1.0 - t / 5.0 + 0.05 * m, (t / 5.0) ** 0.5 + 0.03 * n - 0.02 * s, violation)


def _median_ms(fn, repeat=50, warmup=5):
    return median_seconds(fn, repeat, warmup) * 1e3


def _mid_run_state(settings, generations=10):
    genes, state = initial_population(settings, TANK_LIKE)
    step = next_generation(settings, TANK_LIKE, genes, [_fitness(g) for g in genes], [], [], state)
    for _ in range(generations):
        off_fit = [_fitness(g) for g in step.offspring]
        last = (step, off_fit)
        step = next_generation(settings, TANK_LIKE, step.population, step.fitness, step.offspring, off_fit,
                               step.rng_state)
    return last


def run() -> list[dict]:
    settings = OptimiserSettings(population=80, seed=1)
    rows = []
    step, off_fit = _mid_run_state(settings)
    t_step = _median_ms(lambda: next_generation(settings, TANK_LIKE, step.population, step.fitness,
                                                step.offspring, off_fit, step.rng_state))
    rows.append({"name": "optimiser: one NSGA-II step, population 80", "value": t_step, "unit": "ms",
                 "better": "lower",
                 "notes": "selNSGA2 over 160 + DCD tournament + SBX + polynomial mutation + RNG state; "
                          "part of the 20 ms per-generation queue-overhead budget (SERVICE 5)"})
    genes, state = initial_population(settings, TANK_LIKE)
    fit0 = [_fitness(g) for g in genes]
    rows.append({"name": "optimiser: generation-0 step (80, no offspring)", "value":
                 _median_ms(lambda: next_generation(settings, TANK_LIKE, genes, fit0, [], [], state)),
                 "unit": "ms", "better": "lower"})
    rows.append({"name": "optimiser: initial population (80)", "value":
                 _median_ms(lambda: initial_population(settings, TANK_LIKE)), "unit": "ms", "better": "lower"})
    stored = {"population": step.population, "fitness": step.fitness, "offspring": step.offspring,
              "offspring_fitness": off_fit, "rng_state": step.rng_state}
    rows.append({"name": "optimiser: JSON dump + load of one stored generation", "value":
                 _median_ms(lambda: json.loads(json.dumps(stored))), "unit": "ms", "better": "lower",
                 "notes": f"{len(json.dumps(stored))} bytes (population, fitness, offspring, RNG state)"})

    rng = random.Random(3)
    pool = [[rng.uniform(-0.5, 2.5), rng.uniform(0.5, 3.5), rng.uniform(0.5, 5.0), rng.uniform(-0.5, 1.5)]
            for _ in range(160)]
    pool_fit = [(rng.random(), rng.random(), 0.0) for _ in pool]
    rows.append({"name": "optimiser: one step, random fitness (many fronts)", "value":
                 _median_ms(lambda: next_generation(settings, TANK_LIKE, pool[:80], pool_fit[:80], pool[80:],
                                                    pool_fit[80:], state)),
                 "unit": "ms", "better": "lower", "notes": "worst case for the non-dominated sort"})

    def zdt1_max(g):
        f1 = g[0]
        gg = 1.0 + 9.0 * sum(g[1:]) / (len(g) - 1)
        return (-f1, -gg * (1.0 - math.sqrt(f1 / gg)))

    t0 = time.perf_counter()
    result = optimise(OptimiserSettings(seed=1), Bounds([0.0] * 10, [1.0] * 10, [False] * 10),
                      lambda genes: [zdt1_max(g) for g in genes])
    elapsed = time.perf_counter() - t0
    hv = normalised_hypervolume([f[:2] for f in result.fitness], (0.0, 0.0), (-1.0, -1.0))
    rows.append({"name": "optimiser: ZDT1 (10 genes) hypervolume / true front's", "value": hv / (0.1 + 2 / 3 + 0.11),
                 "unit": "ratio", "better": "higher",
                 "notes": f"reference settings, 4800 evaluations, seed 1, {elapsed:.2f} s in-process"})
    return rows


if __name__ == "__main__":
    for row in run():
        print(f"{row['name']:60} {row['value']:10.4g} {row['unit']}  {row.get('notes', '')}")
