"""pymoo's NSGA-II on a problem given as a Python callable over genes (the front's
hypervolume "reported beside pymoo's NSGA-II on the same problem with the same number of
evaluations").

pymoo is optional (``pip install pymoo``; tested with pymoo 0.6.2), imported only when called.
The run mirrors :mod:`services.optimisation.optimiser` as closely as pymoo allows:

* same gene space (``bounds.gene_lower`` / ``gene_upper``: integer genes real-coded on bounds
  widened by 0.5, decoded by the callable), same population;
* ``SBX(prob=crossover_probability, eta=eta_crossover)`` (per pair; each variable crossed with
  probability 0.5, as DEAP's ``cxSimulatedBinaryBounded``);
* ``PM(prob=1.0, prob_var=mutation_probability, eta=eta_mutation)``: every child mutated, each
  gene with ``mutation_probability`` (DEAP's ``indpb``);
* maximisation by negating the objectives; the violation ``v`` as one inequality constraint
  ``G = v <= 0`` (pymoo ranks feasible first, then by violation: Deb's rule);
* termination after ``n_evaluations`` evaluations (``("n_eval", n)``; pymoo stops at the end of
  the generation that reaches it, so a multiple of the population size is exact); pymoo's default
  duplicate elimination is kept (it replaces duplicate offspring before evaluation);
* seeded with ``settings.seed`` (pymoo's own RNG: its numbers are not DEAP's, only the settings
  are shared).

Usage (the tank problem wired by the caller)::

    front = pymoo_nsga2_front(lambda genes: [fitness_of(g) for g in genes], bounds, settings,
                              n_evaluations=settings.population * settings.generations)
    # -> [(f1, f2, 0.0), ...]: the feasible non-dominated set, objectives maximised
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from services.optimisation.optimiser import Bounds, OptimiserSettings, normalise_fitness


def pymoo_nsga2_front(evaluate_genes: Callable[[list[list[float]]], Sequence[Sequence]], bounds: Bounds,
                      settings: OptimiserSettings, n_evaluations: int, *, return_genes: bool = False) -> list:
    """Run pymoo's NSGA-II; return the fitness ``(f1, f2, v)`` of its final non-dominated feasible
    set (``res.opt``), objectives maximised; with ``return_genes=True``, ``(genes, fitness)`` pairs.

    ``evaluate_genes(list of gene lists) -> list of (f1, f2[, v])`` aligned with its input.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.optimize import minimize

    lo = np.array(bounds.gene_lower, dtype=float)
    hi = np.array(bounds.gene_upper, dtype=float)
    fixed = hi <= lo
    hi_op = np.where(fixed, lo + 1.0, hi)  # zero-width real gene: unit width, held at its value

    def genes_of(x: np.ndarray) -> list[list[float]]:
        x = np.where(fixed, lo, np.clip(x, lo, hi))
        return [[float(v) for v in row] for row in x]

    class _GeneProblem(Problem):
        def __init__(self):
            super().__init__(n_var=bounds.size, n_obj=2, n_ieq_constr=1, xl=lo, xu=hi_op)

        def _evaluate(self, x, out, *args, **kwargs):
            fits = [normalise_fitness(f) for f in evaluate_genes(genes_of(x))]
            if len(fits) != len(x):
                raise ValueError("evaluate_genes must return one fitness per gene vector")
            out["F"] = np.array([[-(f[0] if f[0] is not None else 0.0), -(f[1] if f[1] is not None else 0.0)]
                                 for f in fits], dtype=float)
            out["G"] = np.array([[f[2]] for f in fits], dtype=float)

    algorithm = NSGA2(pop_size=settings.population,
                      crossover=SBX(prob=settings.crossover_probability, eta=settings.eta_crossover),
                      mutation=PM(prob=1.0, prob_var=settings.mutation_probability, eta=settings.eta_mutation))
    res = minimize(_GeneProblem(), algorithm, ("n_eval", int(n_evaluations)), seed=settings.seed, verbose=False)
    if res.opt is None or res.F is None:
        return []
    X = np.atleast_2d(res.opt.get("X"))
    F = np.atleast_2d(res.opt.get("F"))
    G = np.atleast_2d(res.opt.get("G"))
    out = []
    for x, f, g in zip(X, F, G):
        v = max(0.0, float(g[0]))
        if v > 0.0 or not all(math.isfinite(float(c)) for c in f):
            continue  # pymoo returns the least-violating design when none is feasible
        fitness = (-float(f[0]) + 0.0, -float(f[1]) + 0.0, 0.0)
        out.append((genes_of(np.array([x]))[0], fitness) if return_genes else fitness)
    return out


if __name__ == "__main__":  # ZDT1 (10 genes), reference settings: pymoo beside services.optimisation.optimiser
    from services.optimisation.optimiser import optimise
    from services.optimisation.quality import normalised_hypervolume

    def zdt1_max(g):
        f1 = g[0]
        gg = 1.0 + 9.0 * sum(g[1:]) / (len(g) - 1)
        return (-f1, -gg * (1.0 - math.sqrt(f1 / gg)))

    b = Bounds([0.0] * 10, [1.0] * 10, [False] * 10)
    s = OptimiserSettings(seed=1)
    true_hv = 0.1 + 2.0 / 3.0 + 0.11
    front = pymoo_nsga2_front(lambda genes: [zdt1_max(g) for g in genes], b, s, s.population * s.generations)
    ours = optimise(s, b, lambda genes: [zdt1_max(g) for g in genes]).fitness
    for name, fits in (("pymoo NSGA-II", front), ("demisurv DEAP NSGA-II", ours)):
        hv = normalised_hypervolume([f[:2] for f in fits], (0.0, 0.0), (-1.0, -1.0))
        print(f"{name:24} ZDT1 hypervolume / true front's: {hv / true_hv:.4f} ({len(fits)} points)")
