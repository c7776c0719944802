"""Shared builders for the survivability tests (no conftest: plain functions)."""

import math

from models.materials import material_table
from models.survivability.environment import CumulativeFlux, FluxEnvironment
from models.survivability.geometry import Component, box_structure
from models.survivability.penetration import Scenario

import numpy as np

MATERIALS = material_table()
AL = MATERIALS["Al-6061-T6"]


def single_element_environment(flux=1.0, speed_km_s=10.0, direction=(-1.0, 0.0, 0.0)):
    """One element travelling along ``direction`` (default: into the +x face), flat curve."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    curve = CumulativeFlux(np.array([1e-5, 1e-3, 1e-1]), np.array([flux, flux * 1e-2, flux * 1e-6]))
    return FluxEnvironment(np.array([flux]), (d * speed_km_s * 1e3)[None, :], np.zeros(1),
                           np.array([2800.0]), np.zeros(1, int), ("debris",), (curve,), {})


def cube_scenario(env, side=1.7, thickness=0.003):
    return Scenario(box_structure([side] * 3, AL, thickness), env)


def sphere(k, centre, r=0.2, t=0.002, material=AL):
    return Component(str(k), f"tank {k}", "sphere", centre, material, t, radius_m=r)


def hexagon(r=0.2, n=6):
    side = 2 * r * 1.2
    R = side / (2 * math.sin(math.pi / n))
    return [sphere(k, (R * math.cos(2 * math.pi * k / n), R * math.sin(2 * math.pi * k / n), 0.0), r)
            for k in range(n)]
