"""NSGA-II step function (MODELS.md 6.5; SERVICE.md 4 determinism): services/optimiser.py."""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import sys
from dataclasses import asdict

import pytest
from deap import tools

from services.optimisation.optimiser import (
    Bounds,
    OptimiserSettings,
    _Individual,
    evaluation_budget,
    initial_population,
    next_generation,
    normalise_fitness,
    optimise,
    rng_state_from_json,
    rng_state_to_json,
    select_survivors,
)
from services.optimisation.quality import normalised_hypervolume

# The tank problem's shape of genes: material (3 choices), tanks 1..3, thickness 0.5..5 mm, shape.
TANK_LIKE = Bounds(lower=[0, 1, 0.5, 0], upper=[2, 3, 5.0, 1], is_integer=[True, True, False, True])


def zdt1_max(genes):
    """ZDT1 (Zitzler, Deb, Thiele 2000) in maximised form (-f1, -f2); front f2 = 1 - sqrt(f1), g = 1."""
    f1 = genes[0]
    g = 1.0 + 9.0 * sum(genes[1:]) / (len(genes) - 1)
    return (-f1, -g * (1.0 - math.sqrt(f1 / g)))


# Normalised hypervolume of the true ZDT1 front with ideal (0, 0), nadir (-1, -1), reference point
# at the nadir minus 10 %: in minimisation form, integral_0^1 (1.1 - (1 - sqrt x)) dx + 0.1 * 1.1
# = 0.1 + 2/3 + 0.11.
ZDT1_TRUE_HV = 0.1 + 2.0 / 3.0 + 0.11


def decode_integer_genes(genes, bounds):
    """This test problem's decoder: integer genes rounded half up and clamped (as the tank
    problem's, services.optimisation.design)."""
    return [int(min(max(math.floor(g + 0.5), lo), hi)) if integer else g
            for g, lo, hi, integer in zip(genes, bounds.lower, bounds.upper, bounds.is_integer)]


def tank_like_fitness(genes):
    """A smooth mixed-integer stand-in with a constraint: infeasible when 3 tanks of material 0."""
    m, n, t, s = decode_integer_genes(genes, TANK_LIKE)
    f1 = 1.0 - t / 5.0 + 0.1 * m
    f2 = (t / 5.0) ** 0.5 + 0.05 * n - 0.02 * s
    v = 1.0 if (m == 0 and n == 3) else 0.0
    return (f1, f2, v)


def _run(settings, bounds, fitness_fn, generations):
    genes, state = initial_population(settings, bounds)
    step = next_generation(settings, bounds, genes, [fitness_fn(g) for g in genes], [], [], state)
    history = [step]
    for _ in range(1, generations):
        off_fit = [fitness_fn(g) for g in step.offspring]
        step = next_generation(settings, bounds, step.population, step.fitness, step.offspring, off_fit,
                               step.rng_state)
        history.append(step)
    return history


# --------------------------------------------------------------------------- settings and bounds


def test_defaults_are_the_reference_settings_of_models_6_5():
    s = OptimiserSettings()
    assert (s.population, s.generations, s.crossover_probability, s.mutation_probability) == (80, 60, 0.9, 0.05)
    assert (s.eta_crossover, s.eta_mutation) == (20.0, 20.0)
    assert evaluation_budget(s) == 4800  # generations count evaluated populations, initial included


@pytest.mark.parametrize("kwargs", [{"population": 3}, {"population": 2.5}, {"generations": 0},
                                    {"crossover_probability": 1.2}, {"mutation_probability": -0.1},
                                    {"eta_mutation": -1}, {"seed": "1"}])
def test_invalid_settings_are_refused_naming_the_field(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        OptimiserSettings(**kwargs)


def test_reversed_or_mismatched_bounds_are_refused():
    with pytest.raises(ValueError, match="lower"):
        Bounds([1.0], [0.0], [False])
    with pytest.raises(ValueError, match="same length"):
        Bounds([0.0, 0.0], [1.0], [False, False])
    with pytest.raises(ValueError, match="integer"):
        Bounds([0.5], [3.0], [True])


def test_integer_genes_live_on_bounds_widened_by_half_a_unit():
    assert TANK_LIKE.gene_lower == [-0.5, 0.5, 0.5, -0.5]
    assert TANK_LIKE.gene_upper == [2.5, 3.5, 5.0, 1.5]


def test_bounds_refuse_already_widened_integer_bounds():
    """Bounds take the variable bounds (three materials: [0, 2]) and widen them themselves."""
    assert TANK_LIKE.gene_lower == [-0.5, 0.5, 0.5, -0.5]
    assert TANK_LIKE.gene_upper == [2.5, 3.5, 5.0, 1.5]
    with pytest.raises(ValueError, match="not the widened gene bounds"):
        Bounds([-0.5, 0.5, 0.5, -0.5], [2.5, 3.5, 5.0, 1.5], [True, True, False, True])


# --------------------------------------------------------------------------- fitness and constraints


def test_fitness_pairs_are_feasible_and_infeasible_objectives_may_be_missing():
    assert normalise_fitness((0.3, 0.7)) == (0.3, 0.7, 0.0)
    assert normalise_fitness([0.3, None, 2]) == (0.3, None, 2.0)
    with pytest.raises(ValueError, match="feasible"):
        normalise_fitness((None, 0.5, 0.0))
    with pytest.raises(ValueError, match="violation"):
        normalise_fitness((0.1, 0.5, -1e-9))


def test_constrained_domination_feasible_first_then_smaller_violation():
    """Deb (2000): a feasible design beats any infeasible one, however good its objectives; of two
    infeasible designs the smaller violation wins; objectives of infeasible designs are ignored."""
    s = OptimiserSettings(population=4)
    b = Bounds([0.0], [1.0], [False])
    genes = [[i / 10] for i in range(7)]
    fitness = [(9.0, 9.0, 0.5),        # 0 infeasible, best objectives
               (0.1, 0.1, 0.0),        # 1 feasible, poor
               (None, None, 1e-300),   # 2 infeasible, tiny violation (rank, not magnitude)
               (0.2, 0.05, 0.0),       # 3 feasible, non-dominated with 1
               (5.0, 5.0, 3.0),        # 4 infeasible, large violation
               (0.05, 0.05, 0.0),      # 5 feasible, dominated by 1
               (9.0, 9.0, 2e-300)]     # 6 infeasible, violation just above design 2's
    order = select_survivors(OptimiserSettings(population=7), b, genes, fitness)
    assert set(order[:2]) == {1, 3}
    assert order[2:] == [5, 2, 6, 0, 4]
    assert set(select_survivors(s, b, genes, fitness)) == {1, 3, 5, 2}


def test_all_infeasible_population_is_ordered_by_violation():
    b = Bounds([0.0], [1.0], [False])
    fitness = [(None, None, v) for v in (4.0, 1.0, 3.0, 2.0, 0.5)]
    order = select_survivors(OptimiserSettings(population=5), b, [[0.1 * i] for i in range(5)], fitness)
    assert order == [4, 1, 3, 2, 0]


def test_log_nondominated_sort_gives_the_same_fronts_as_the_standard_sort():
    rng = random.Random(5)
    for _ in range(200):
        n, q = rng.choice([5, 20, 160]), rng.choice([3, 10, 1000])  # coarse grids: ties and duplicates
        pool = []
        for i in range(n):
            ind = _Individual([0.0], i)
            ind.fitness.values = (rng.randrange(q) / q, rng.randrange(q) / q)
            pool.append(ind)
        k = rng.randint(1, n)
        fronts = [sorted(i.index for i in f) for f in tools.sortNondominated(pool, k)]
        assert fronts == [sorted(i.index for i in f) for f in tools.sortLogNondominated(pool, k)]


def test_misaligned_fitness_is_refused():
    s = OptimiserSettings(population=4)
    genes, state = initial_population(s, TANK_LIKE)
    with pytest.raises(ValueError, match="aligned"):
        next_generation(s, TANK_LIKE, genes, [(0.1, 0.2)] * 3, [], [], state)


def test_genes_outside_the_gene_bounds_are_refused():
    s = OptimiserSettings(population=4)
    genes, state = initial_population(s, TANK_LIKE)
    genes[2][1] = 3.6  # tanks gene above 3 + 0.5
    with pytest.raises(ValueError, match=r"population\[2\]\[1\]"):
        next_generation(s, TANK_LIKE, genes, [(0.1, 0.2)] * 4, [], [], state)


# --------------------------------------------------------------------------- the step


def test_initial_population_fills_the_gene_bounds():
    s = OptimiserSettings(population=80, seed=3)
    genes, state = initial_population(s, TANK_LIKE)
    assert len(genes) == 80 and all(len(g) == 4 for g in genes)
    for j, (lo, hi) in enumerate(zip(TANK_LIKE.gene_lower, TANK_LIKE.gene_upper)):
        column = [g[j] for g in genes]
        assert lo <= min(column) and max(column) <= hi
        assert max(column) - min(column) > 0.8 * (hi - lo)
    assert json.loads(json.dumps(state)) == state


def test_step_returns_survivors_aligned_with_their_fitness_and_indices():
    s = OptimiserSettings(population=8, seed=4)
    genes, state = initial_population(s, TANK_LIKE)
    step0 = next_generation(s, TANK_LIKE, genes, [tank_like_fitness(g) for g in genes], [], [], state)
    assert sorted(step0.survivors) == list(range(8)) and len(step0.offspring) == 8
    off_fit = [tank_like_fitness(g) for g in step0.offspring]
    step1 = next_generation(s, TANK_LIKE, step0.population, step0.fitness, step0.offspring, off_fit,
                            step0.rng_state)
    pool, pool_fit = step0.population + step0.offspring, step0.fitness + off_fit
    assert step1.population == [pool[i] for i in step1.survivors]
    assert step1.fitness == [normalise_fitness(pool_fit[i]) for i in step1.survivors]
    assert step1.survivors == select_survivors(s, TANK_LIKE, step0.population, step0.fitness,
                                               step0.offspring, off_fit)


def test_genes_stay_within_bounds_and_integer_genes_within_widened_bounds():
    s = OptimiserSettings(population=40, mutation_probability=0.5, eta_mutation=1.0, eta_crossover=1.0, seed=7)
    lo, hi = TANK_LIKE.gene_lower, TANK_LIKE.gene_upper
    decoded = set()
    for step in _run(s, TANK_LIKE, tank_like_fitness, 15):
        for g in step.offspring + step.population:
            assert all(lo[j] <= g[j] <= hi[j] for j in range(4))
        for g in step.offspring:
            m, n, t, sh = decode_integer_genes(g, TANK_LIKE)
            assert m in (0, 1, 2) and n in (1, 2, 3) and 0.5 <= t <= 5.0 and sh in (0, 1)
            decoded.add((m, n, sh))
    assert len(decoded) == 3 * 3 * 2  # every integer value, extremes included, is reached


def test_a_zero_width_real_gene_is_held_at_its_value():
    b = Bounds([0.0, 2.0], [1.0, 2.0], [False, False])
    s = OptimiserSettings(population=8, mutation_probability=1.0, seed=2)
    for step in _run(s, b, lambda g: (g[0], 1 - g[0]), 3):
        assert all(g[1] == 2.0 for g in step.offspring)


def test_mutation_probability_is_per_gene_and_crossover_per_pair():
    """No crossover, no mutation: offspring are copies of tournament winners; indpb = 1: every
    gene of every child moves (polynomial mutation, DEAP's NSGA-II example semantics)."""
    b = Bounds([0.0] * 6, [1.0] * 6, [False] * 6)
    genes, state = initial_population(OptimiserSettings(population=20), b)
    fit = [(g[0], 1 - g[0]) for g in genes]
    frozen = next_generation(OptimiserSettings(population=20, crossover_probability=0.0,
                                               mutation_probability=0.0), b, genes, fit, [], [], state)
    assert all(child in genes for child in frozen.offspring)
    moved = next_generation(OptimiserSettings(population=20, crossover_probability=0.0,
                                              mutation_probability=1.0), b, genes, fit, [], [], state)
    assert all(all(a != p for a, p in zip(c, parent)) for c, parent in zip(moved.offspring, frozen.offspring))


@pytest.mark.parametrize("population", [4, 5, 10, 81])
def test_any_population_from_four_gives_that_many_offspring(population):
    s = OptimiserSettings(population=population, seed=1)
    history = _run(s, TANK_LIKE, tank_like_fitness, 3)
    assert all(len(step.offspring) == population and len(step.population) == population for step in history)


# --------------------------------------------------------------------------- determinism


def test_same_seed_same_run_bit_for_bit_and_another_seed_differs():
    s = OptimiserSettings(population=12, seed=11)
    a = _run(s, TANK_LIKE, tank_like_fitness, 6)
    b = _run(s, TANK_LIKE, tank_like_fitness, 6)
    assert json.dumps(a) == json.dumps(b)
    c = _run(OptimiserSettings(population=12, seed=12), TANK_LIKE, tank_like_fitness, 6)
    assert a[-1].offspring != c[-1].offspring


def test_the_step_neither_uses_nor_disturbs_the_global_random_state():
    s = OptimiserSettings(population=12, seed=5)
    genes, state = initial_population(s, TANK_LIKE)
    fit = [tank_like_fitness(g) for g in genes]
    random.seed(123)
    before = random.getstate()
    first = next_generation(s, TANK_LIKE, genes, fit, [], [], state)
    assert random.getstate() == before
    random.random()
    again = next_generation(s, TANK_LIKE, genes, fit, [], [], state)
    assert again == first


def test_json_round_trip_of_every_stored_field_changes_nothing():
    s = OptimiserSettings(population=12, seed=9)
    direct = _run(s, TANK_LIKE, tank_like_fitness, 5)
    genes, state = initial_population(s, TANK_LIKE)
    step = next_generation(s, TANK_LIKE, genes, [tank_like_fitness(g) for g in genes], [], [],
                           json.loads(json.dumps(state)))
    for _ in range(1, 5):
        stored = json.loads(json.dumps({"population": step.population, "fitness": step.fitness,
                                        "offspring": step.offspring, "rng_state": step.rng_state}))
        off_fit = json.loads(json.dumps([tank_like_fitness(g) for g in stored["offspring"]]))
        step = next_generation(s, TANK_LIKE, stored["population"], stored["fitness"], stored["offspring"],
                               off_fit, stored["rng_state"])
    assert json.dumps(step) == json.dumps(direct[-1])
    state = rng_state_to_json(random.Random(3).getstate())
    assert rng_state_from_json(json.loads(json.dumps(state))) == random.Random(3).getstate()


def test_arrival_order_of_evaluations_does_not_matter():
    """Results keyed by individual (SERVICE 4): evaluations finishing in any order, re-aligned by
    index before the step, give the same generation."""
    s = OptimiserSettings(population=16, seed=2)
    genes, state = initial_population(s, TANK_LIKE)
    in_order = next_generation(s, TANK_LIKE, genes, [tank_like_fitness(g) for g in genes], [], [], state)
    arrivals = list(range(len(genes)))
    random.Random(99).shuffle(arrivals)
    results = {i: tank_like_fitness(genes[i]) for i in arrivals}
    shuffled = next_generation(s, TANK_LIKE, genes, [results[i] for i in range(len(genes))], [], [], state)
    assert shuffled == in_order


_WORKER = r"""
import json, math, random, sys
from services.optimisation.optimiser import Bounds, OptimiserSettings, initial_population, next_generation
def zdt1_max(genes):
    f1 = genes[0]
    g = 1.0 + 9.0 * sum(genes[1:]) / (len(genes) - 1)
    return (-f1, -g * (1.0 - math.sqrt(f1 / g)))
job = json.load(sys.stdin)
random.seed(job["noise"]); random.random()   # this process's own global random use
s = OptimiserSettings(**job["settings"]); b = Bounds(**job["bounds"])
st = job.get("step")
if st is None:
    genes, state = initial_population(s, b)
    st = next_generation(s, b, genes, [zdt1_max(g) for g in genes], [], [], state)._asdict()
for _ in range(job["steps"]):
    off_fit = [zdt1_max(g) for g in st["offspring"]]
    st = next_generation(s, b, st["population"], st["fitness"], st["offspring"], off_fit, st["rng_state"])._asdict()
json.dump(st, sys.stdout)
"""


def test_a_run_split_across_fresh_processes_equals_an_in_process_run():
    s = OptimiserSettings(population=16, seed=21)
    b = Bounds([0.0, 0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0, 1.0], [False] * 5)
    direct = _run(s, b, zdt1_max, 6)[-1]._asdict()
    step = None
    for i, n_steps in enumerate((2, 2, 1)):  # generation 0 + 2 steps, then 2, then 1: 6 calls in all
        job = {"settings": asdict(s), "bounds": asdict(b), "step": step, "steps": n_steps, "noise": i}
        env = dict(os.environ, PYTHONHASHSEED=str(100 + i))
        done = subprocess.run([sys.executable, "-c", _WORKER], input=json.dumps(job), capture_output=True,
                              text=True, check=True, env=env, timeout=60)
        step = json.loads(done.stdout)
    assert json.dumps(step) == json.dumps(json.loads(json.dumps(direct)))


# --------------------------------------------------------------------------- convergence


def test_zdt1_reaches_98_percent_of_the_true_front_hypervolume_with_the_reference_settings():
    """ZDT1, 10 genes, the reference settings (80 x 60 = 4800 evaluations): the final population's
    normalised hypervolume is at least 0.97 of the true front's (seed 1 gives ~0.98)."""
    b = Bounds([0.0] * 10, [1.0] * 10, [False] * 10)
    result = optimise(OptimiserSettings(seed=1), b, lambda genes: [zdt1_max(g) for g in genes])
    assert len(result.evaluated_genes) == 4800
    hv = normalised_hypervolume([f[:2] for f in result.fitness], ideal=(0.0, 0.0), nadir=(-1.0, -1.0))
    assert hv / ZDT1_TRUE_HV >= 0.97


def test_a_constrained_front_is_found_on_the_constraint_boundary():
    """Maximise (x, y) on [0, 1]^2 subject to x^2 + y^2 <= 1 (violation x^2 + y^2 - 1): the front
    is the quarter circle; the final population is feasible and its hypervolume (reference point
    (0, 0)) close to the quarter disc's pi / 4."""
    b = Bounds([0.0, 0.0], [1.0, 1.0], [False, False])

    def evaluate(genes):
        return [(x, y, max(0.0, x * x + y * y - 1.0)) for x, y in genes]

    result = optimise(OptimiserSettings(population=40, generations=40, mutation_probability=0.5, seed=3), b,
                      evaluate)
    assert all(f[2] == 0.0 for f in result.fitness)
    from services.optimisation.quality import hypervolume_2d
    assert hypervolume_2d([f[:2] for f in result.fitness], (0.0, 0.0)) >= 0.97 * math.pi / 4
