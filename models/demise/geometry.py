"""Compiled shape kernels: reference length and wetted area (MODELS.md 3.6-3.7).

Every kernel describes a shape by a code and three dimensions ``(a, b, c)`` in metres, as
tabulated in :mod:`models.shapes` (with the reference length L_ref of each shape), where the
codes, volumes, masses and extents live in plain Python.
"""

from __future__ import annotations

import math

from numba import njit

from models.shapes import BOX, CYLINDER, FLAT_PLATE, SPHERE

__all__ = ["BOX", "CYLINDER", "FLAT_PLATE", "SPHERE", "reference_length", "wetted_area"]


@njit(cache=True, nogil=True)
def reference_length(shape, a, b, c):
    """L_ref (m) for the Knudsen number: the object's largest dimension (module table)."""
    if shape == SPHERE:
        return 2.0 * a
    if shape == CYLINDER:
        return max(2.0 * a, b)
    return a


@njit(cache=True, nogil=True)
def wetted_area(shape, a, b, c):
    """Wetted (heated) area A_w (m^2), MODELS.md 3.7 table.

    sphere pi D^2; cylinder pi D (D/2 + L); box 2 (LW + LH + WH); flat plate both faces 2 L W.
    """
    if shape == SPHERE:
        return 4.0 * math.pi * a * a
    if shape == CYLINDER:
        return 2.0 * math.pi * a * (a + b)
    if shape == BOX:
        return 2.0 * (a * b + a * c + b * c)
    return 2.0 * a * b
