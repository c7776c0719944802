"""The search an optimisation job runs, behind one interface (pymoo's ``Algorithm``, ask/tell):
how many rounds of evaluation, the first population, the next population from the scored one,
and the final population. The orchestrator (one round per generation record), the local run
and the job's problem drive an :class:`Algorithm` and never ask which one it is.

* :class:`Nsga2` -- the NSGA-II step of :mod:`.optimiser`, ``generations`` rounds;
* :class:`DesignSweep` -- the exhaustive grid of MODELS.md 7 (:func:`.design.design_space`):
  one round, every design of the grid kept, and the sweep's trends with its result.

:func:`algorithm_of` chooses from the job's input: a thickness grid size asks for the sweep.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

from services.optimisation import optimiser
from services.optimisation.design import design_space, encode, variable_bounds
from services.optimisation.optimiser import Genes, RngState, Step
from services.optimisation.scenario import Scenario


class Algorithm(Protocol):
    """What the engine asks of a search. Genes and fitness are those of :mod:`.optimiser`;
    between calls everything lives in the caller's records (any process may make the next
    call)."""

    #: evaluated populations, the first one included
    rounds: int

    def first(self) -> tuple[list[Genes], RngState]:
        """The first population to evaluate and the random state to carry."""

    def next(self, parents: list[Genes], parent_scores: Sequence, offspring: list[Genes],
             offspring_scores: Sequence, rng_state: RngState) -> Step:
        """The population kept and the next one to evaluate, from the scored pool (for the
        first round: the first population as parents, no offspring)."""

    def final(self, parents: list[Genes], parent_scores: Sequence, offspring: list[Genes],
              offspring_scores: Sequence) -> list[int]:
        """Indices into ``parents + offspring`` of the final population, after the last round."""

    def outputs(self, rows: list[dict]) -> tuple[dict, dict[str, tuple[str, bytes]]]:
        """What the job's result and artifacts add to the front for these final rows."""


class Nsga2:
    """NSGA-II (:mod:`.optimiser`) on the scenario's variables, with its optimiser block."""

    def __init__(self, scenario: Scenario):
        self.settings = optimiser_settings(scenario)
        self.bounds = optimiser.Bounds(*variable_bounds(scenario))
        self.rounds = self.settings.generations

    def first(self) -> tuple[list[Genes], RngState]:
        return optimiser.initial_population(self.settings, self.bounds)

    def next(self, parents, parent_scores, offspring, offspring_scores, rng_state) -> Step:
        return optimiser.next_generation(self.settings, self.bounds, parents, parent_scores,
                                         offspring, offspring_scores, rng_state)

    def final(self, parents, parent_scores, offspring, offspring_scores) -> list[int]:
        return optimiser.select_survivors(self.settings, self.bounds, parents, parent_scores,
                                          offspring, offspring_scores)

    def outputs(self, rows: list[dict]) -> tuple[dict, dict[str, tuple[str, bytes]]]:
        return {}, {}


class DesignSweep:
    """Every design of the scenario's grid (``thickness_points`` thicknesses), evaluated once."""

    rounds = 1

    def __init__(self, scenario: Scenario, thickness_points: int):
        self.scenario, self.thickness_points = scenario, thickness_points

    def first(self) -> tuple[list[Genes], RngState]:
        return [encode(self.scenario, d) for d in design_space(self.scenario,
                                                                self.thickness_points)], {}

    def next(self, parents, parent_scores, offspring, offspring_scores, rng_state) -> Step:
        raise RuntimeError("a design sweep has one round: there is no next population")

    def final(self, parents, parent_scores, offspring, offspring_scores) -> list[int]:
        return list(range(len(parents) + len(offspring)))  # the grid, whole

    def outputs(self, rows: list[dict]) -> tuple[dict, dict[str, tuple[str, bytes]]]:
        from services.optimisation.plots import trend_figure  # matplotlib: on the worker only

        return {"designs": rows}, {"trends.png": ("image/png", trend_figure(rows, "png"))}


def algorithm_of(job_input: dict, scenario: Scenario) -> Algorithm:
    """The search a job's input asks for: the sweep when it gives a thickness grid size."""
    points = job_input.get("thickness_points")
    return DesignSweep(scenario, points) if points else Nsga2(scenario)


def run_rounds(algorithm: Algorithm, evaluate: Callable[[list[Genes]], Sequence[Sequence]],
        on_round: Callable[[int, list[tuple]], None] | None = None
        ) -> tuple[list[Genes], list[tuple]]:
    """The rounds in this process (``demisurv optimise --local``, tests): ``evaluate(genes) ->
    fitness`` (aligned), ``on_round(k, kept fitness)`` after round k; returns the final
    population and its fitness. The same calls, in the same order, as the orchestrator's
    records make, hence the same population."""
    genes, rng_state = algorithm.first()
    parents, parent_scores = genes, _scored(evaluate, genes)
    offspring: list[Genes] = []
    offspring_scores: list[tuple] = []
    for k in range(1, algorithm.rounds):
        step = algorithm.next(parents, parent_scores, offspring, offspring_scores, rng_state)
        if on_round:
            on_round(k - 1, step.fitness)
        parents, parent_scores, rng_state = step.population, step.fitness, step.rng_state
        offspring, offspring_scores = step.offspring, _scored(evaluate, step.offspring)
    chosen = algorithm.final(parents, parent_scores, offspring, offspring_scores)
    pool, pool_scores = [*parents, *offspring], [*parent_scores, *offspring_scores]
    population, fitness = [pool[i] for i in chosen], [pool_scores[i] for i in chosen]
    if on_round:
        on_round(algorithm.rounds - 1, fitness)
    return population, fitness


def _scored(evaluate, genes: list[Genes]) -> list[tuple]:
    return [optimiser.normalise_fitness(f) for f in evaluate(genes)]


def optimiser_settings(scenario: Scenario) -> optimiser.OptimiserSettings:
    o = scenario.optimiser
    return optimiser.OptimiserSettings(
        population=o.population, generations=o.generations,
        crossover_probability=o.crossover_probability,
        mutation_probability=o.mutation_probability, eta_crossover=o.eta_crossover,
        eta_mutation=o.eta_mutation, seed=o.seed)
