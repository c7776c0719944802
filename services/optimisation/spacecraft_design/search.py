"""The search over a spacecraft design space: NSGA-II for two objectives (the tank problem's
step, :mod:`services.optimisation.optimiser`, unchanged) and NSGA-III for three (DEAP's
``selNSGA3`` on Das-Dennis uniform reference points, ``tools.uniform_reference_points(3, 12)``:
91 points), with the same genes, bounds, variation operators (SBX, polynomial mutation),
constrained domination and seeded, JSON-serialisable random state as the tank problem, so a
run is a pure function of (input, seed).

NSGA-III step: survivors by ``selNSGA3(pool, N, ref_points)``, then the survivors in a random
order (``selRandom``, DEAP's NSGA-III example varies the population itself) paired for SBX
and mutated, all inside the job's random state. Hypervolume: of the feasible objective vectors
(each in [0, 1], maximised) against the origin, in the unit square or cube (exact).
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from contextlib import contextmanager

import numpy as np

from deap import base, tools

from services.optimisation import optimiser, quality
from services.optimisation.optimiser import Bounds, OptimiserSettings, Step, job_random

#: Das-Dennis divisions of NSGA-III's reference points for three objectives (91 points)
REFERENCE_DIVISIONS = 12


@contextmanager
def _numpy_from_job_random():
    """selNSGA3's niching draws from numpy's global generator: seed it from the job's Python
    state (installed by ``job_random``), so the step stays a function of the stored state,
    and restore the caller's numpy state afterwards."""
    saved = np.random.get_state()
    np.random.seed(random.getrandbits(32))
    try:
        yield
    finally:
        np.random.set_state(saved)


def _nsga3(pool, n, reference_points):
    with _numpy_from_job_random():
        return tools.selNSGA3(pool, n, reference_points)


class _Fitness3(base.Fitness):
    weights = (1.0, 1.0, 1.0)


class _Individual(list):
    def __init__(self, genes, index):
        super().__init__(genes)
        self.fitness = _Fitness3()
        self.index = index


def normalise(value: Sequence, n_objectives: int) -> tuple:
    """(f_1 .. f_M, v) as floats; a feasible design needs finite objectives."""
    vals = list(value)
    if len(vals) != n_objectives + 1:
        raise ValueError(f"fitness must have {n_objectives} objectives and a violation")
    v = float(vals[-1])
    if not v >= 0.0:
        raise ValueError(f"the constraint violation must be >= 0, got {value!r}")
    objectives = [None if f is None else float(f) for f in vals[:-1]]
    if v == 0.0 and any(f is None for f in objectives):
        raise ValueError(f"a feasible design needs its objectives, got {value!r}")
    return (*objectives, v)


def constrained_values(fitnesses: Sequence[tuple], m: int) -> list[tuple]:
    """Constrained domination as Pareto dominance (the optimiser's transform, M objectives):
    infeasible designs below every feasible one, ranked by their violation."""
    feasible = [f for f in fitnesses if f[-1] == 0.0]
    floor = [min((f[j] for f in feasible), default=0.0) - 1.0 for j in range(m)]
    ranks = {v: r for r, v in enumerate(sorted({f[-1] for f in fitnesses if f[-1] > 0.0}))}
    return [tuple(f[:m]) if f[-1] == 0.0 else tuple(floor[j] - ranks[f[-1]] for j in range(m))
            for f in fitnesses]


class Search:
    """The engine's Algorithm (first / next / final rounds) for M = 2 or 3 objectives."""

    def __init__(self, settings: OptimiserSettings, bounds: Bounds, n_objectives: int):
        self.settings, self.bounds, self.m = settings, bounds, n_objectives
        self.rounds = settings.generations
        self.reference_points = (tools.uniform_reference_points(3, REFERENCE_DIVISIONS)
                                 if n_objectives == 3 else None)

    def first(self):
        return optimiser.initial_population(self.settings, self.bounds)

    def _pool(self, parents, parent_scores, offspring, offspring_scores):
        fits = [normalise(f, self.m) for f in (*parent_scores, *offspring_scores)]
        pool = [_Individual([float(x) for x in g], i) for i, g in enumerate([*parents, *offspring])]
        for ind, values in zip(pool, constrained_values(fits, self.m)):
            ind.fitness.values = values
        return pool, fits

    def next(self, parents, parent_scores, offspring, offspring_scores, rng_state) -> Step:
        if self.m == 2:
            return optimiser.next_generation(self.settings, self.bounds, parents, parent_scores,
                                             offspring, offspring_scores, rng_state)
        n = self.settings.population
        pool, fits = self._pool(parents, parent_scores, offspring, offspring_scores)
        with job_random(rng_state) as out:
            chosen = _nsga3(pool, n, self.reference_points)
            children = optimiser.vary(self.settings, self.bounds, tools.selRandom(chosen, n))
        survivors = [ind.index for ind in chosen]
        return Step([list(ind) for ind in chosen], [fits[i] for i in survivors],
                    [[float(x) for x in c] for c in children], out["state"], survivors)

    def final(self, parents, parent_scores, offspring, offspring_scores) -> list[int]:
        if self.m == 2:
            return optimiser.select_survivors(self.settings, self.bounds, parents, parent_scores,
                                              offspring, offspring_scores)
        # selNSGA3 draws when it niches the last front: seeded by the run's seed, reproducible
        pool, _ = self._pool(parents, parent_scores, offspring, offspring_scores)
        with job_random(optimiser.rng_state_to_json(random.Random(self.settings.seed).getstate())):
            chosen = _nsga3(pool, self.settings.population, self.reference_points)
        return [ind.index for ind in chosen]


def hypervolume(fitness: Sequence[Sequence]) -> float:
    """Hypervolume of the feasible objective vectors (maximised, in [0, 1]) against the origin:
    a share of the unit square or cube (:func:`..quality.unit_hypervolume`)."""
    return quality.unit_hypervolume([f[:-1] for f in fitness if f[-1] == 0.0])
