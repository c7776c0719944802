"""Demisability index and the final cross-section of a surviving object (MODELS.md 3.10); its
casualty area is :func:`models.casualty.assessment.casualty_area`."""

from __future__ import annotations

from collections.abc import Iterable

from models.demise.geometry import wetted_area


def mean_cross_section(shape: int, a: float, b: float, c: float) -> float:
    """Mean projected area (m^2) of a randomly tumbling convex object: A_w / 4 (Cauchy's
    theorem); used as the final cross-section A_i of a surviving object."""
    return 0.25 * wetted_area(shape, a, b, c)


def liquid_mass_fraction(masses: Iterable[tuple[float, float, int]]) -> float:
    """LMF = 1 - sum_j q_j m_fin,j / sum_j q_j m_in,j over (m_in, m_fin, quantity) triples."""
    initial = final = 0.0
    for m_in, m_fin, quantity in masses:
        initial += quantity * m_in
        final += quantity * m_fin
    if initial <= 0.0:
        return float("nan")
    return 1.0 - final / initial
