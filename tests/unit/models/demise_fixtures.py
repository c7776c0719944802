"""Helpers shared by the demise tests (not a conftest: tests/unit/conftest.py is not ours)."""

from __future__ import annotations

import math

import numpy as np

from models.atmosphere import atmosphere_table
from models.constants import R_EARTH
from models.demise import coefficients as C
from models.demise import dynamics as D
from models.demise.integrator import integrate
from models.demise.objects import Component, InitialState, Options, Spacecraft
from models.demise.packing import environment, fragment_parameters, tolerance_vector
from models.demise.simulation import simulate
from models.materials import material_table

MATERIALS = material_table()
AL = MATERIALS["Al-6061-T6"]
TI = MATERIALS["Ti-6Al-4V"]
SS = MATERIALS["A316"]


def reference_parent(mass_kg=2000.0, side_m=2.7):
    return Component(0, "Spacecraft", "box", AL, length_m=side_m, width_m=side_m,
                     height_m=side_m, mass_kg=mass_kg, in_lmf=False)


def released_alone(component: Component, options: Options = Options(),
                   initial: InitialState = InitialState()):
    """The reference scenario (2000 kg, 2.7 m cube parent) with one component; its result."""
    craft = Spacecraft(reference_parent(), 2000.0, components=[component])
    result = simulate(craft, initial, options)
    return next(r for r in result.objects if r.id == component.id), result


def fly_free(y0, options: Options, t_end: float, shape="sphere", radius_m=0.5, mass_kg=1000.0):
    """Integrate a solid non-heated sphere from state y0 (6 trajectory components) to t_end
    or the first event; returns the integrator's tuple and the environment used."""
    comp = Component("probe", "probe", shape, TI, radius_m=radius_m, mass_kg=mass_kg)
    p = fragment_parameters(comp, mass_kg, 0.0)
    p[D.P_ALT_A] = -1e6  # no ground event
    env = environment(options)
    y = np.concatenate([y0, [300.0, mass_kg]])
    atol = tolerance_vector(options, 2, mass_kg)
    coef = C.coefficient_array()
    out = integrate(0.0, y, p, env, atmosphere_table(), coef, options.relative_tolerance, atol,
                    options.max_step_s, t_end, True, options.max_steps)
    return out, env


def circular_state(altitude_m, latitude_deg=0.0, heading_deg=90.0):
    from models.constants import MU_EARTH
    r = R_EARTH + altitude_m
    return np.array([r, math.radians(latitude_deg), 0.0, math.sqrt(MU_EARTH / r), 0.0,
                     math.radians(heading_deg)])
