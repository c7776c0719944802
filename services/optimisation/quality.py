"""Quality measures of a front (MODELS.md 7): Pareto filter and hypervolume, both objectives maximised.

* :func:`non_dominated` -- indices of the non-dominated points (O(n log n) sweep);
* :func:`hypervolume_2d` -- exact area dominated by a set of points and bounded by a reference
  point (sort-based sweep);
* :func:`normalised_hypervolume` -- points mapped by the ideal and nadir points of a reference
  front (ideal -> (1, 1), nadir -> (0, 0)), reference point at the nadir minus 10 % of the range,
  i.e. (-0.1, -0.1): a front reaching the ideal point alone scores 1.1^2 = 1.21;
* :func:`hypervolume_ratio` -- the optimiser's quality, a front's normalised hypervolume as a
  fraction of the reference front's (MODELS 7, third bullet);
* :func:`unit_hypervolume` -- the share of the unit square or cube that points in it dominate
  against the origin (a spacecraft optimisation's two or three objective scores).

Points are pairs ``(f1, f2)`` (in the tank problem: LMF, PNP). "a dominates b" (maximisation):
``a >= b`` in both objectives and ``a != b``. Equal points do not dominate each other, so
duplicates of a non-dominated point are all returned.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Point = tuple[float, float]

REFERENCE_MARGIN = 0.10  # MODELS 7: reference point at the nadir minus 10 % of the range


def _points(points: Sequence[Sequence[float]]) -> list[tuple[float, float]]:
    out = []
    for i, p in enumerate(points):
        if len(p) != 2:
            raise ValueError(f"point {i} must have two objectives, got {p!r}")
        x, y = float(p[0]), float(p[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"point {i} is not finite: {p!r}")
        out.append((x, y))
    return out


def non_dominated(points: Sequence[Sequence[float]]) -> list[int]:
    """Indices (ascending) of the points no other point dominates (maximisation; duplicates kept).

    Sweep in order of decreasing f1 (ties: decreasing f2): a point is dominated exactly when an
    earlier point has a larger f2, or the same f2 with a larger f1.
    """
    pts = _points(points)
    order = sorted(range(len(pts)), key=lambda i: (-pts[i][0], -pts[i][1]))
    keep = []
    best_y = -math.inf
    x_at_best = -math.inf
    for i in order:
        x, y = pts[i]
        if y > best_y:
            best_y, x_at_best = y, x
            keep.append(i)
        elif y == best_y and x == x_at_best:
            keep.append(i)  # a duplicate of the point that set best_y
    return sorted(keep)


def hypervolume_2d(points: Sequence[Sequence[float]], reference_point: Sequence[float]) -> float:
    """Exact 2-D hypervolume (maximisation): area of the union of the boxes
    ``[r1, f1] x [r2, f2]`` of the points that strictly exceed the reference point in both
    objectives (other points add nothing). Sort by decreasing f1, add the horizontal slabs.
    """
    r1, r2 = (float(reference_point[0]), float(reference_point[1]))
    pts = [(x, y) for x, y in _points(points) if x > r1 and y > r2]
    pts.sort(key=lambda p: (-p[0], -p[1]))
    area, y_prev = 0.0, r2
    for x, y in pts:
        if y > y_prev:
            area += (x - r1) * (y - y_prev)
            y_prev = y
    return area


def normalise(points: Sequence[Sequence[float]], ideal: Sequence[float], nadir: Sequence[float]) -> list[Point]:
    """Map ideal -> (1, 1), nadir -> (0, 0); an objective with ``ideal == nadir`` uses a unit range."""
    ranges = [(ideal[j] - nadir[j]) if ideal[j] != nadir[j] else 1.0 for j in range(2)]
    return [((p[0] - nadir[0]) / ranges[0], (p[1] - nadir[1]) / ranges[1]) for p in _points(points)]


def ideal_nadir(reference_front: Sequence[Sequence[float]]) -> tuple[Point, Point]:
    """Ideal (best in each objective) and nadir (worst in each objective over the non-dominated set)."""
    pts = _points(reference_front)
    if not pts:
        raise ValueError("the reference front is empty")
    nd = [pts[i] for i in non_dominated(pts)]
    ideal = (max(p[0] for p in nd), max(p[1] for p in nd))
    nadir = (min(p[0] for p in nd), min(p[1] for p in nd))
    return ideal, nadir


def normalised_hypervolume(points: Sequence[Sequence[float]], ideal: Sequence[float],
                           nadir: Sequence[float]) -> float:
    """Hypervolume of the normalised points with the reference point (-0.1, -0.1) (MODELS 7)."""
    ref = (-REFERENCE_MARGIN, -REFERENCE_MARGIN)
    return hypervolume_2d(normalise(points, ideal, nadir), ref)


def hypervolume_ratio(points: Sequence[Sequence[float]], reference_front: Sequence[Sequence[float]]) -> float:
    """Normalised hypervolume of ``points`` as a fraction of the reference front's (same ideal,
    nadir and reference point, those of the reference front)."""
    ideal, nadir = ideal_nadir(reference_front)
    hv_ref = normalised_hypervolume(reference_front, ideal, nadir)
    if hv_ref <= 0.0:
        raise ValueError("the reference front has zero hypervolume")
    return normalised_hypervolume(points, ideal, nadir) / hv_ref


def _unit_area(points: Sequence[Sequence[float]]) -> float:
    """Area dominated by maximised 2-D points in [0, 1]^2 against the origin."""
    area, best_y = 0.0, 0.0
    for x, y in sorted(((p[0], p[1]) for p in points), reverse=True):
        if y > best_y:  # x decreasing: each point adds its strip above best_y
            area += x * (y - best_y)
            best_y = y
    return area


def unit_hypervolume(points: Sequence[Sequence[float]]) -> float:
    """Share of the unit square (two objectives) or cube (three) that maximised points in it
    dominate against the origin: exact, three objectives by slabs along the third."""
    points = [tuple(float(x) for x in p) for p in points]
    if not points:
        return 0.0
    if len(points[0]) == 2:
        return _unit_area(points)
    volume, levels = 0.0, sorted({p[2] for p in points}, reverse=True)
    for z, below in zip(levels, [*levels[1:], 0.0]):  # the slab (below, z]: points reaching z
        volume += (z - below) * _unit_area([p for p in points if p[2] >= z])
    return volume
