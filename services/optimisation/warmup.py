"""Worker warm-up: load the compiled model kernels before the first task arrives.

numba loads each kernel from its on-disk cache the first time it is called, about 0.4 s for
the demise and survivability kernels together. Without a warm-up the first generation of the
first job a fresh worker takes pays it (SERVICE.md 5: a job's first generation is on its
critical path like any other). One design of each shape, every half, on the default scenario
calls every kernel an optimisation, a re-entry analysis or a campaign uses. The figure modules
are imported and a small figure drawn as PNG and SVG: matplotlib's import, its fonts and its
backends are most of a first re-entry analysis's extra second.
"""

from __future__ import annotations

import logging
import time

log = logging.getLogger(__name__)


#: the modules that draw a job's figures (each imports matplotlib)
FIGURE_MODULES = ("services.analyses.reentry.plot", "services.analyses.survivability.plot",
                  "services.analyses.campaign.plots", "services.optimisation.plots",
                  "services.optimisation.study.plots")


def warm_up() -> float:
    """Evaluate one design of each shape (both halves); return the seconds it took."""
    import importlib

    from models.materials import material_table
    from services.optimisation import problem
    from services.optimisation.design import design_space
    from services.optimisation.scenario import Scenario

    started = time.perf_counter()
    scenario = Scenario.model_validate({})
    materials = material_table()
    shapes: dict[str, object] = {}
    for design in design_space(scenario, 2):
        shapes.setdefault(design.shape, design)
    for design in shapes.values():
        problem.evaluate_design(scenario, materials, design, None)
    for module in FIGURE_MODULES:
        importlib.import_module(module)
    _draw_once()
    seconds = time.perf_counter() - started
    log.info("model kernels loaded in %.2f s", seconds)
    return seconds


def _draw_once() -> None:
    import io

    from matplotlib.figure import Figure

    figure = Figure(figsize=(2, 2))
    axes = figure.add_subplot()
    axes.plot([0, 1], [0, 1], label="warm-up")
    axes.set_xlabel("x")
    axes.legend()
    for fmt in ("png", "svg"):
        figure.savefig(io.BytesIO(), format=fmt)
