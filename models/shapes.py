"""Primitive shapes in plain Python: codes, volumes, hollow-shell masses and extents
(MODELS.md 3.1, 3.8).

Shared by the demise model (whose compiled kernels in :mod:`models.demise.geometry` take the
same codes and ``(a, b, c)`` dimensions), the tank sizing of :mod:`models.tanks` and the
gateway's configuration checks, which must not load the compiled kernels.

=========== ==================== ==========================================================
shape       (a, b, c)            reference length L_ref for the Knudsen number
=========== ==================== ==========================================================
sphere      (R, -, -)            diameter 2R
cylinder    (R, L, -)            max(2R, L)
box         (L, W, H), L>=W>=H   L, the longest edge
flat plate  (L, W, t), L>=W      L
=========== ==================== ==========================================================

(MODELS.md 3.6 leaves L_ref as "the largest dimension, documented per shape": this table.)
"""

from __future__ import annotations

import math

SPHERE, BOX, CYLINDER, FLAT_PLATE = 0, 1, 2, 3
SHAPE_CODES = {"sphere": SPHERE, "box": BOX, "cylinder": CYLINDER, "flat_plate": FLAT_PLATE}
SHAPE_NAMES = {v: k for k, v in SHAPE_CODES.items()}


def hollow_sphere_mass(outer_radius_m: float, thickness_m: float, density_kg_m3: float) -> float:
    """m = rho (4/3) pi (r_o^3 - r_i^3), MODELS.md 3.8."""
    inner = outer_radius_m - thickness_m
    return density_kg_m3 * 4.0 / 3.0 * math.pi * (outer_radius_m ** 3 - inner ** 3)


def hollow_cylinder_mass(outer_radius_m: float, thickness_m: float, density_kg_m3: float,
                         length_m: float | None = None) -> float:
    """Closed cylinder with flat end caps of thickness t, MODELS.md 3.8.

    With ``length_m`` None it is the tank of the specification: inner height 2 r_i, so
    m = rho [pi (r_o^2 - r_i^2)(2 r_i) + 2 pi r_o^2 t]. With an outer length L the wall is
    L - 2t long: m = rho [pi (r_o^2 - r_i^2)(L - 2t) + 2 pi r_o^2 t].
    """
    inner = outer_radius_m - thickness_m
    wall = 2.0 * inner if length_m is None else length_m - 2.0 * thickness_m
    return density_kg_m3 * (math.pi * (outer_radius_m ** 2 - inner ** 2) * wall
                            + 2.0 * math.pi * outer_radius_m ** 2 * thickness_m)


def hollow_box_mass(length_m: float, width_m: float, height_m: float, thickness_m: float,
                    density_kg_m3: float) -> float:
    """Closed box shell of wall thickness t (outer minus inner volume) times density."""
    inner = max(length_m - 2 * thickness_m, 0.0) * max(width_m - 2 * thickness_m, 0.0) * max(
        height_m - 2 * thickness_m, 0.0)
    return density_kg_m3 * (length_m * width_m * height_m - inner)


def solid_volume(shape: int, a: float, b: float, c: float) -> float:
    """Volume (m^3) of the solid shape."""
    if shape == SPHERE:
        return 4.0 / 3.0 * math.pi * a ** 3
    if shape == CYLINDER:
        return math.pi * a * a * b
    return a * b * c


def extents(shape: int, a: float, b: float, c: float) -> tuple[float, float, float]:
    """Bounding-box edges (m), longest first, for the fit-inside-parent check."""
    if shape == SPHERE:
        return (2 * a, 2 * a, 2 * a)
    if shape == CYLINDER:
        return tuple(sorted((2 * a, 2 * a, b), reverse=True))
    return tuple(sorted((a, b, c), reverse=True))
