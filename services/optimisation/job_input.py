"""What an optimisation or design-space sweep job stores as its input, and its kinds. Imports
nothing heavy: the gateway creates jobs with it."""

from __future__ import annotations

KIND_OPTIMISATION = "optimisation"
KIND_DESIGN_SWEEP = "design_sweep"
KINDS = (KIND_OPTIMISATION, KIND_DESIGN_SWEEP)


def job_input(scenario: dict, thickness_points: int | None = None) -> dict:
    """The job's input document: the scenario (JSON), and a sweep's thickness grid size."""
    return {"scenario": scenario} | ({"thickness_points": thickness_points}
                                     if thickness_points else {})
