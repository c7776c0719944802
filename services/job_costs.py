"""The built-in kinds' cost estimates (``JobKind.cost``, services.platform.costs): model seconds
on one core from the per-unit figures of services/platform/unit_costs.json.

Each is ``cost(body, figures) -> Cost`` on the validated (and checked) request: work x
figure, plus the plots a finished job draws. They err high: a design the cache holds or a
campaign that stops at its target half-width costs less than its estimate, never more.
"""

from __future__ import annotations

from collections.abc import Mapping

from services.platform.costs import Cost

Figures = Mapping[str, float]


def _plots(count: int, figures: Figures) -> float:
    return count * figures["artifacts_s"]


def _objects(body) -> int:
    from services.spacecraft.requests import component_count

    return component_count(body)


def design_halves_s(scenario, figures: Figures) -> dict[str, float]:
    """Model seconds of one design's demise and survivability halves (each on its queue): a
    robust scenario's demise half runs one tank trajectory per sample and the nominal one."""
    uncertainty = scenario.uncertainty
    demise = (figures["demise_design_s"] if uncertainty is None
              else (uncertainty.samples + 1) * figures["robust_trajectory_s"])
    return {"demise": demise, "survivability": figures["survivability_design_s"]}


def spacecraft_halves_s(request, figures: Figures) -> dict[str, float]:
    """Model seconds of one spacecraft design's halves, per component of its document (the
    structure counted): the demise half its re-entry, once nominal and with robust design once
    per sample (each sample a whole re-entry, the parent phase included); the survivability
    half by its ballistic-limit method, the polygon method's about 25 times the circle's."""
    from services.spacecraft.requests import component_count

    n = component_count(request.document)
    samples = 0 if request.uncertainty is None else request.uncertainty.samples
    method = request.document.survivability.options.cf_ball_method
    return {"demise": (samples + 1) * n * figures["spacecraft_demise_component_s"],
            "survivability": n * figures[f"spacecraft_survivability_{method}_component_s"]}


def setup_s(scenario, figures: Figures) -> dict[str, float]:
    """Model seconds the first task of a job in a worker process pays before its designs, per
    half: a robust scenario's samples' shared parent phases (the demise half)."""
    uncertainty = scenario.uncertainty
    parent = (0.0 if uncertainty is None
              else uncertainty.samples * figures["robust_parent_phase_s"])
    return {"demise": parent, "survivability": 0.0}


def _designs_cost(designs: int, scenario, plots: int, figures: Figures, label: str) -> Cost:
    halves, setup = design_halves_s(scenario, figures), setup_s(scenario, figures)
    per_design = sum(halves.values())
    samples = (f", {scenario.uncertainty.samples} samples each"
               if scenario.uncertainty is not None else "")
    # the smallest task: one design, after the set-up its process may have to pay first
    return Cost(total_s=designs * per_design + sum(setup.values()) + _plots(plots, figures),
                unit_s=max(halves[h] + setup[h] for h in halves), unit_limit="evaluation",
                what=f"{designs} designs ({label}{samples}) x {per_design * 1e3:.3g} ms a design"
                     f" + {plots} plots")


def optimisation_cost(scenario, figures: Figures) -> Cost:
    """Population x generations designs (every evaluated population, the first included),
    each a demise and a survivability half; the front's two plots. A spacecraft input's design
    costs its document's casualty assessment and survivability analysis."""
    designs = scenario.optimiser.population * scenario.optimiser.generations
    if getattr(scenario, "kind", None) == "spacecraft":
        halves = spacecraft_halves_s(scenario, figures)
        per_design = sum(halves.values())
        samples = (f", {scenario.uncertainty.samples} samples each"
                   if scenario.uncertainty is not None else "")
        return Cost(total_s=designs * per_design + _plots(2, figures), unit_s=max(halves.values()),
                    unit_limit="evaluation",
                    what=f"{designs} spacecraft designs (population x generations{samples}) x "
                         f"{per_design * 1e3:.3g} ms a design + 2 plots")
    return _designs_cost(designs, scenario, 2, figures, "population x generations")


def design_sweep_cost(body, figures: Figures) -> Cost:
    """Every point of the design-space grid, evaluated once; its three plots."""
    return _designs_cost(body.size, body.scenario, 3, figures, "the design-space grid")


def mission_sweep_cost(body, figures: Figures) -> Cost:
    total = body.size * figures["mission_point_s"]
    return Cost(total_s=total, unit_s=total, unit_limit="analysis",
                what=f"{body.size} points x {figures['mission_point_s'] * 1e6:.3g} us")


def _single_task(objects_s: float, what: str, plots: int, figures: Figures) -> Cost:
    total = objects_s + _plots(plots, figures)
    return Cost(total_s=total, unit_s=total, unit_limit="analysis", what=f"{what} + {plots} plot")


def reentry_cost(body, figures: Figures) -> Cost:
    """The analysis's simulations and passes, and every object's trajectory after break-up;
    the trajectory plot."""
    n, fixed, each = _objects(body), figures["reentry_analysis_s"], figures["reentry_object_s"]
    return _single_task(fixed + n * each, f"{fixed:.3g} s + {n} objects x {each:.3g} s", 1,
                        figures)


def casualty_cost(body, figures: Figures) -> Cost:
    """A re-entry analysis and its risk block (a small part of it); the report."""
    return reentry_cost(body, figures)


def survivability_cost(body, figures: Figures) -> Cost:
    """The analysis's environment and passes, each component's penetration, and each pair, as
    each component shields the others; the flux plot."""
    n, fixed = _objects(body), figures["survivability_analysis_s"]
    each, pair = figures["survivability_component_s"], figures["survivability_component_pair_s"]
    return _single_task(fixed + n * each + n * n * pair,
                        f"{fixed:.3g} s + {n} components x {each:.3g} s + {n}^2 pairs x "
                        f"{pair * 1e6:.3g} us", 1, figures)


def campaign_cost(body, figures: Figures) -> Cost:
    """Samples x objects; one sample is the unit a chunk cannot split; the eight plots."""
    from services.spacecraft.requests import campaign_samples

    n, samples = _objects(body), campaign_samples(body)
    per_sample = n * figures["campaign_sample_object_s"]
    return Cost(total_s=samples * per_sample + _plots(8, figures), unit_s=per_sample,
                unit_limit="evaluation",
                what=f"{samples} samples x {n} objects x "
                     f"{figures['campaign_sample_object_s'] * 1e3:.3g} ms + 8 plots")


def study_cost(cells: list[Cost]) -> Cost:
    """A study: its cells' estimates together (each cell is an optimisation)."""
    return Cost(total_s=sum(c.total_s for c in cells), unit_s=max(c.unit_s for c in cells),
                unit_limit="evaluation",
                what=f"{len(cells)} cells, the largest "
                     f"{max(c.total_s for c in cells):.4g} s: {max(cells, key=lambda c: c.total_s).what}")
