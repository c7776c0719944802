"""``demisurv optimise --local`` of a spacecraft optimisation input: the search of
:mod:`.search` over the design space of :mod:`.space`, each design (a decoded document, keyed
by its canonical JSON's SHA-256) evaluated once by :mod:`.evaluate` in a process pool. Rounds in
the order the engine's records make them (first, next per generation, final), so the same input
and seed give the same front whatever the process count."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor

from services.optimisation.optimiser import Bounds
from services.optimisation.spacecraft_design import evaluate, margins, search, space
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation

_worker: dict = {}


def _init(request_json: dict, materials: dict, population) -> None:
    request = SpacecraftOptimisation.model_validate(request_json)
    _worker.update(request=request, materials=materials, population=population, samples=None)
    if request.uncertainty is not None:  # what every design shares of the samples, once
        from services.optimisation.spacecraft_design.robust import problem_samples

        _worker["samples"] = problem_samples(request, materials, population)


def _evaluate(doc: dict) -> dict:
    return evaluate.evaluate_design(_worker["request"], doc, _worker["materials"],
                                    _worker["population"], _worker["samples"])


def search_of(request: SpacecraftOptimisation, ds: space.DesignSpace) -> search.Search:
    from services.optimisation.algorithm import optimiser_settings

    return search.Search(optimiser_settings(request), Bounds(*ds.bounds()),
                         len(request.objectives))


def uncertainty_provenance(request: SpacecraftOptimisation) -> dict:
    """What a robust design's statistics come from: the block (samples, seed, method, inputs)
    and how every design meets its samples; nothing without one."""
    if request.uncertainty is None:
        return {}
    return {"uncertainty": request.uncertainty.model_dump(mode="json") | {
        "common_random_numbers": "sample k's inputs depend only on (seed, k): every design "
                                 "meets the same samples",
        "flown": "each sample is the design's whole re-entry configuration with the sample's "
                 "values applied as a campaign applies them, E_c over all its fragments"}}


def objective_scores(request: SpacecraftOptimisation) -> dict[str, str]:
    """What each objective's score is, and the grid it is ranked on (``resolution``)."""
    return {o: evaluate.OBJECTIVE_SCORES[o] + (
        f", ranked on a {request.resolution[o]:g} grid (the halves' figures exact)"
        if request.resolution.get(o) else "") for o in request.objectives}


def checked_front(front: list[dict], request: SpacecraftOptimisation,
                  materials: Mapping) -> list[dict]:
    """The front's designs, each with the step-halving check of its re-entry (the search
    scores a design from one simulation, :func:`.evaluate.evaluate_demise`) and its margin to
    every constraint of the request (:mod:`.margins`): what both the service and ``--local``
    return."""
    return [r | {"demise_convergence": evaluate.demise_convergence(r["document"], materials),
                 "margins": margins.design_margins(request, r, materials)}
            for r in front]


def front_rows(rows: list[dict]) -> list[dict]:
    """The feasible, non-dominated rows (all objectives maximised), by first objective."""
    feasible = [r for r in rows if r["feasible"]]

    def dominated(a, b):  # b dominates a
        return all(y >= x for x, y in zip(a, b)) and any(y > x for x, y in zip(a, b))

    front = [r for r in feasible
             if not any(dominated(r["objectives"], o["objectives"]) for o in feasible)]
    unique = {r["design_key"]: r for r in front}
    return sorted(unique.values(), key=lambda r: (-r["objectives"][0], r["design_key"]))


def run_local(request: SpacecraftOptimisation, materials: Mapping, processes: int,
              population=None,
              on_generation: Callable[[int, int, float], None] | None = None) -> dict:
    """The optimisation in this machine's processes; the front with each design's variable
    values, scores, violations and spacecraft document."""
    ds = space.design_space(request, materials)
    algorithm = search_of(request, ds)
    started = time.perf_counter()
    cache: dict[str, dict] = {}
    counts = {"evaluations": 0, "cache_hits": 0}
    with ProcessPoolExecutor(processes, initializer=_init,
                             initargs=(request.model_dump(mode="json", by_alias=True),
                                       dict(materials), population)) as pool:

        def scored(genes_list):
            designs = [space.Design(space.values_of(ds, g)) for g in genes_list]
            keys = [d.key() for d in designs]
            todo = {k: d for k, d in zip(keys, designs) if k not in cache}
            counts["cache_hits"] += len(designs) - len(todo)
            counts["evaluations"] += len(todo)
            docs = [space.document_of(ds, d.values) for d in todo.values()]
            for (key, design), doc, row in zip(todo.items(), docs, pool.map(_evaluate, docs)):
                cache[key] = row | {"design_key": key, "document": doc,
                                    "variables": space.variable_values(ds, design)}
            return [tuple(evaluate.fitness(cache[k])) for k in keys], keys

        genes, rng_state = algorithm.first()
        parents = genes
        parent_scores, _ = scored(genes)
        offspring, offspring_scores = [], []
        for k in range(1, algorithm.rounds):
            step = algorithm.next(parents, parent_scores, offspring, offspring_scores, rng_state)
            if on_generation:
                on_generation(k, algorithm.rounds, search.hypervolume(step.fitness))
            parents, parent_scores, rng_state = step.population, step.fitness, step.rng_state
            offspring = step.offspring
            offspring_scores, _ = scored(offspring)
        chosen = algorithm.final(parents, parent_scores, offspring, offspring_scores)
        pool_genes = [*parents, *offspring]
    # the final survivors were all evaluated: read them back, not counted again
    final_keys = [space.Design(space.values_of(ds, pool_genes[i])).key() for i in chosen]
    final_scores = [tuple(evaluate.fitness(cache[k])) for k in final_keys]
    rows = [cache[k] for k in sorted(set(final_keys))]
    hv = search.hypervolume(final_scores)
    if on_generation:
        on_generation(algorithm.rounds, algorithm.rounds, hv)
    return {"front": checked_front(front_rows(rows), request, materials), "hypervolume": hv,
            "objectives": list(request.objectives),
            "objective_scores": objective_scores(request),
            "algorithm": "NSGA-II" if len(request.objectives) == 2 else "NSGA-III",
            "variables": ds.counts, "evaluations": counts["evaluations"],
            "cache_hits": counts["cache_hits"], "generations": algorithm.rounds,
            **uncertainty_provenance(request),
            "timings": {"wall_s": time.perf_counter() - started},
            # what front.png draws beside the front (the service's finish draws the same)
            "final_population": [{"objectives": r["objectives"], "feasible": r["feasible"]}
                                 for r in rows]}
