"""The U.S. Standard Atmosphere 1976 table of :mod:`models.atmosphere`, read by compiled code
(the trajectory's right-hand side, MODELS.md 3.5)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def atmosphere_at(table, altitude_m):
    """Density (kg/m^3), temperature (K), speed of sound (m/s), mean free path (m) at altitude_m.

    ``table`` is :func:`atmosphere_table`'s uniform-grid array; the lookup is O(1).
    """
    z0 = table[0, 0]
    step = table[0, 1] - z0
    last = table.shape[1] - 1
    if altitude_m <= z0:
        return (np.exp(table[1, 0]), table[2, 0], table[3, 0], np.exp(table[4, 0]))
    u = (altitude_m - z0) / step
    i = int(u)
    if i >= last:
        i = last - 1
    w = u - i  # > 1 above the table: log quantities extrapolate linearly
    log_rho = table[1, i] + w * (table[1, i + 1] - table[1, i])
    log_mfp = table[4, i] + w * (table[4, i + 1] - table[4, i])
    if w > 1.0:
        w = 1.0
    temperature = table[2, i] + w * (table[2, i + 1] - table[2, i])
    sound = table[3, i] + w * (table[3, i + 1] - table[3, i])
    return np.exp(log_rho), temperature, sound, np.exp(log_mfp)


@njit(cache=True, nogil=True)
def density_at(table, altitude_m):
    """Density alone (kg/m^3), the common case in drag sums."""
    return atmosphere_at(table, altitude_m)[0]
