"""The search interface (services.optimisation.algorithm): NSGA-II behind it makes the very
populations the optimiser's own loop makes, the exhaustive sweep is its grid in one round, and
the job's input chooses between them."""

import json

from services.optimisation import optimiser
from services.optimisation.algorithm import (DesignSweep, Nsga2, algorithm_of,
                                             optimiser_settings, run_rounds)
from services.optimisation.design import design_space, encode, variable_bounds


def toy_fitness(genes):
    """Cheap, deterministic, conflicting objectives; genes past a thickness are infeasible."""
    return [(g[2], -g[2] * (1 + g[1]) + g[0], max(0.0, g[2] - 4.5)) for g in genes]


def small(scenario, generations=5, population=12):
    return scenario.model_copy(update={"optimiser": scenario.optimiser.model_copy(
        update={"generations": generations, "population": population})})


def test_nsga2_behind_the_interface_makes_the_optimisers_own_populations_byte_for_byte(scenario):
    sc = small(scenario)
    direct = optimiser.optimise(optimiser_settings(sc), optimiser.Bounds(*variable_bounds(sc)),
                                toy_fitness)
    population, fitness = run_rounds(Nsga2(sc), toy_fitness)
    assert json.dumps(population) == json.dumps(direct.population)
    assert json.dumps(fitness) == json.dumps(direct.fitness)


def test_nsga2_evaluates_population_times_generations_designs(scenario):
    sc = small(scenario, generations=4, population=8)
    evaluated = []
    run_rounds(Nsga2(sc), lambda genes: evaluated.extend(genes) or toy_fitness(genes))
    assert len(evaluated) == 4 * 8 == optimiser.evaluation_budget(optimiser_settings(sc))


def test_each_round_is_reported_once_with_the_population_kept(scenario):
    sc = small(scenario, generations=3, population=8)
    rounds = []
    _, fitness = run_rounds(Nsga2(sc), toy_fitness, lambda k, kept: rounds.append((k, kept)))
    assert [k for k, _ in rounds] == [0, 1, 2]
    assert all(len(kept) == 8 for _, kept in rounds) and rounds[-1][1] == fitness


def test_the_sweep_is_its_grid_evaluated_once_and_kept_whole(scenario):
    sweep = DesignSweep(scenario, thickness_points=3)
    grid = [encode(scenario, d) for d in design_space(scenario, 3)]
    evaluated = []
    population, fitness = run_rounds(sweep, lambda g: evaluated.append(g) or toy_fitness(g))
    assert sweep.rounds == 1 and evaluated == [grid]
    assert population == grid and fitness == [optimiser.normalise_fitness(f)
                                              for f in toy_fitness(grid)]


def test_the_sweep_reports_every_design_and_draws_its_trends(scenario):
    rows = [{"material": "Al-6061-T6", "shape": "sphere", "tanks": 1, "thickness_mm": 1.0,
             "liquid_mass_fraction": 0.5, "probability_of_no_penetration": 0.9,
             "mass_ratio": 0.2, "objectives": [0.5, 0.9], "constraint_violation": 0.0}]
    result, artifacts = DesignSweep(scenario, 2).outputs(rows)
    assert result == {"designs": rows}
    media_type, png = artifacts["trends.png"]
    assert media_type == "image/png" and png[:4] == b"\x89PNG"


def test_nsga2_adds_nothing_to_the_front(scenario):
    assert Nsga2(scenario).outputs([{"any": "row"}]) == ({}, {})


def test_the_jobs_input_chooses_the_search(scenario):
    document = {"scenario": scenario.model_dump(mode="json")}
    assert isinstance(algorithm_of(document, scenario), Nsga2)
    sweep = algorithm_of(document | {"thickness_points": 4}, scenario)
    assert isinstance(sweep, DesignSweep) and sweep.thickness_points == 4
    assert Nsga2(scenario).rounds == scenario.optimiser.generations
