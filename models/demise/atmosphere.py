"""The U.S. Standard Atmosphere 1976 table of :mod:`models.atmosphere`, read by compiled code
(the trajectory's right-hand side, MODELS.md 3.5): its :func:`~models.atmosphere.interpolate`,
compiled."""

from __future__ import annotations

from numba import njit

from models.atmosphere import interpolate

#: Density, temperature, speed of sound and mean free path at an altitude (m), from the table.
atmosphere_at = njit(cache=True, nogil=True)(interpolate)


@njit(cache=True, nogil=True)
def density_at(table, altitude_m):
    """Density alone (kg/m^3), the common case in drag sums."""
    return atmosphere_at(table, altitude_m)[0]
