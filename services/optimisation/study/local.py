"""``demisurv study --local``: a study's cells optimised one after another in this machine's
processes (the ``--local`` run of the cell's input: :func:`services.optimisation.local
.run_local` for a tank scenario, :func:`services.optimisation.spacecraft_design.local
.run_local` for a spacecraft optimisation input), summarised as the service does. Same study,
same cell fronts as the service (each cell's input and seed)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from models.materials import Material
from services.optimisation.job_input import optimisation_input, optimisation_request
from services.optimisation.requests import is_spacecraft
from services.optimisation.study.schema import Cell
from services.optimisation.study.summary import cell_summary


def run_study_local(cells: list[Cell], materials: Mapping[str, Material], processes: int,
                    population=None,
                    on_progress: Callable[[int, int, int, int], None] | None = None
                    ) -> tuple[list[dict], list[list[dict]]]:
    """Each cell's summary row and front, in cell order. ``on_progress(cells done, cells,
    generation, generations)`` after each generation."""
    from services.optimisation.local import run_local as run_tank
    from services.optimisation.spacecraft_design.local import run_local as run_spacecraft

    rows, fronts = [], []
    for done, cell in enumerate(cells):
        def report(k: int, n: int, _hypervolume: float, done=done) -> None:
            if on_progress:
                on_progress(done, len(cells), k, n)

        run = run_spacecraft if is_spacecraft(cell.request) else run_tank
        result = run(cell.request, materials, processes, population=population,
                     on_generation=report)
        # summarised from the input as a cell's job stores it, as the service's summary is
        stored = optimisation_request(optimisation_input(cell.request))
        rows.append(cell_summary(cell.index, cell.values, None, "completed", result["front"],
                                 stored))
        fronts.append(result["front"])
    if on_progress and cells:
        on_progress(len(cells), len(cells), 0, 0)
    return rows, fronts
