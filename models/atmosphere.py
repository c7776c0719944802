"""U.S. Standard Atmosphere 1976, 0 to 1000 km, as a table for compiled code (MODELS.md 3.5).

``ussa1976.compute`` costs tens of milliseconds per call, so the profile is tabulated once on a
uniform 100 m grid, cached on disk (``$DEMISURV_CACHE_DIR`` or ``$XDG_CACHE_HOME/demisurv``),
and read by interpolating linearly in altitude (:func:`interpolate`, plain Python that
:mod:`models.demise.atmosphere` also compiles for the integrator): log-density and log mean
free path (both near-exponential), temperature and speed of sound as they are.

The standard defines the speed of sound only up to 86 km. Above, it is computed from the
tabulated kinetic temperature and mean molecular mass as a = sqrt(1.4 k T / m_mean); the ratio
of specific heats of air is kept at 1.4 (an assumption: above ~150 km atomic oxygen raises it
towards 5/3, where the Mach number no longer affects any model of demisurv).

Above 86 km the package drifts from the standard's published Table I (by +1.1 % at 130 km and
+6.7 % at 500 km), so the densities are scaled by the published/computed ratio at the anchors
of ``models/data/ussa1976_table1_density.csv``, the ratio interpolated linearly in altitude
(below 86 km the package reproduces the standard and the ratio is 1). Mean free path and
temperature are kept as the package computes them (temperature matches the published table).

Outside the table: below 0 km the sea-level values are used; above 1000 km log-density and
log mean free path are extrapolated with the last interval's slope (exponential with the
local scale height) and temperature and speed of sound are held.
"""

from __future__ import annotations

import math
import os
from functools import lru_cache
from pathlib import Path

import numpy as np

#: Table layout: row index of each quantity in the (5, N) table.
ALTITUDE, LOG_DENSITY, TEMPERATURE, SPEED_OF_SOUND, LOG_MEAN_FREE_PATH = range(5)

TOP_ALTITUDE_M = 1_000_000.0
STEP_M = 100.0
_TABLE_VERSION = 2
_BOLTZMANN = 1.380649e-23  # J/K, SI exact (CODATA 2018)
_GAMMA_AIR = 1.4


def _cache_dir() -> Path:
    explicit = os.environ.get("DEMISURV_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "demisurv"


def build_table(step_m: float = STEP_M, top_m: float = TOP_ALTITUDE_M) -> np.ndarray:
    """Compute the (5, N) table with ``ussa1976`` (slow; use :func:`atmosphere_table`)."""
    import ussa1976

    z = np.arange(0.0, top_m + 0.5 * step_m, step_m)
    ds = ussa1976.compute(z=z, variables=["t", "rho", "mfp", "n_tot", "cs"])
    temperature = ds["t"].values
    density = ds["rho"].values
    sound = ds["cs"].values
    molecule_mass = density / ds["n_tot"].values
    derived = np.sqrt(_GAMMA_AIR * _BOLTZMANN * temperature / molecule_mass)
    sound = np.where(np.isfinite(sound), sound, derived)
    density = density * _published_density_ratio(z, ds)
    table = np.empty((5, z.size))
    table[ALTITUDE] = z
    table[LOG_DENSITY] = np.log(density)
    table[TEMPERATURE] = temperature
    table[SPEED_OF_SOUND] = sound
    table[LOG_MEAN_FREE_PATH] = np.log(ds["mfp"].values)
    return table


def published_densities() -> tuple[np.ndarray, np.ndarray]:
    """(altitude_m, density_kg_m3) of the standard's Table I anchors above 86 km."""
    from importlib import resources

    text = resources.files("models.data").joinpath("ussa1976_table1_density.csv").read_text()
    rows = [line.split(",") for line in text.splitlines()
            if line and not line.startswith("#") and not line.startswith("altitude")]
    data = np.array(rows, dtype=float)
    return data[:, 0] * 1e3, data[:, 1]


def _published_density_ratio(z: np.ndarray, ds) -> np.ndarray:
    import ussa1976

    anchor_z, anchor_rho = published_densities()
    computed = ussa1976.compute(z=anchor_z, variables=["rho"])["rho"].values
    ratio = np.interp(z, anchor_z, anchor_rho / computed)
    return np.where(z < anchor_z[0], 1.0, ratio)


@lru_cache(maxsize=1)
def atmosphere_table() -> np.ndarray:
    """The cached table: read from disk, or built once and written atomically."""
    import hashlib

    anchors = hashlib.sha256(np.concatenate(published_densities()).tobytes()).hexdigest()[:12]
    path = _cache_dir() / f"ussa1976-v{_TABLE_VERSION}-{int(STEP_M)}m-{anchors}.npy"
    try:
        table = np.load(path)
        if table.shape[0] == 5 and table[ALTITUDE, -1] == TOP_ALTITUDE_M:
            return table
    except (OSError, ValueError):
        pass
    table = build_table()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        with open(tmp, "wb") as handle:
            np.save(handle, table)
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only cache only costs the rebuild next time
    return table


def interpolate(table, altitude_m):
    """Density (kg/m^3), temperature (K), speed of sound (m/s), mean free path (m) at
    ``altitude_m`` from :func:`atmosphere_table`'s uniform-grid array, in O(1) (module
    docstring: linear in altitude, log-density and log mean free path extrapolated above).

    Plain Python that numba also compiles: :mod:`models.demise.atmosphere` wraps this same
    function for the trajectory integrator, so the mission-sizing model and the gateway read
    the table without loading numba and get the same numbers bit for bit.
    """
    z0 = table[0, 0]
    step = table[0, 1] - z0
    last = table.shape[1] - 1
    if altitude_m <= z0:
        return (math.exp(table[1, 0]), table[2, 0], table[3, 0], math.exp(table[4, 0]))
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
    return math.exp(log_rho), temperature, sound, math.exp(log_mfp)


def atmosphere(altitude_m: float) -> tuple[float, float, float, float]:
    """:func:`interpolate` on the cached table, as Python floats."""
    rho, temperature, sound, mfp = interpolate(atmosphere_table(), float(altitude_m))
    return float(rho), float(temperature), float(sound), float(mfp)


def density(altitude_m: float) -> float:
    """Density at one altitude, m -> kg/m^3."""
    return atmosphere(altitude_m)[0]


def properties(altitude_m: float) -> dict[str, float]:
    """All four quantities at one altitude (m)."""
    rho, temperature, sound, mfp = atmosphere(altitude_m)
    return {"density_kg_m3": rho, "temperature_k": temperature, "speed_of_sound_m_s": sound,
            "mean_free_path_m": mfp}
