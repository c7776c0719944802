"""``demisurv study --local``: a study's cells optimised one after another in this machine's
processes (:func:`services.optimisation.local.run_local`), summarised as the service does.
Same study, same cell fronts as the service (each cell's scenario and seed)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from models.materials import Material
from services.optimisation.local import run_local
from services.optimisation.study.schema import Cell
from services.optimisation.study.summary import cell_summary


def run_study_local(cells: list[Cell], materials: Mapping[str, Material], processes: int,
                    population=None,
                    on_progress: Callable[[int, int, int, int], None] | None = None
                    ) -> tuple[list[dict], list[list[dict]]]:
    """Each cell's summary row and front, in cell order. ``on_progress(cells done, cells,
    generation, generations)`` after each generation."""
    rows, fronts = [], []
    for done, cell in enumerate(cells):
        def report(k: int, n: int, _hypervolume: float, done=done) -> None:
            if on_progress:
                on_progress(done, len(cells), k, n)

        result = run_local(cell.scenario, materials, processes, on_generation=report,
                           population=population)
        rows.append(cell_summary(cell.index, cell.values, None, "completed", result["front"],
                                 cell.scenario.design_space.model_dump(mode="json")))
        fronts.append(result["front"])
    if on_progress and cells:
        on_progress(len(cells), len(cells), 0, 0)
    return rows, fronts
