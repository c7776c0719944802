"""Tank sizing and placement (MODELS.md 6.3-6.4): geometry checked against its definitions."""

import math

import numpy as np
import pytest

from models.shapes import hollow_sphere_mass
from models.tanks import (K2_POLYGON, layout_violation, max_storage_pressure_mpa, tank_layout,
                          tank_outer_radius, tank_positions)


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_the_tanks_inner_volumes_add_up_to_the_propellant_volume(n):
    volume, t = 0.5, 2e-3
    r_s = tank_outer_radius(volume, n, t, "sphere") - t
    assert n * 4 / 3 * math.pi * r_s ** 3 == pytest.approx(volume, rel=1e-12)
    r_c = tank_outer_radius(volume, n, t, "cylinder") - t  # inner height = inner diameter
    assert n * math.pi * r_c ** 2 * (2 * r_c) == pytest.approx(volume, rel=1e-12)


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_neighbouring_tanks_sit_one_polygon_side_apart(n):
    r = 0.3
    p = tank_positions(n, r)
    sides = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1)
    assert sides == pytest.approx(np.full(n, 2 * r * K2_POLYGON), rel=1e-12)
    assert np.linalg.norm(p.mean(axis=0)) == pytest.approx(0, abs=1e-12)  # centred


def test_two_tanks_are_a_segment_of_one_side_and_one_tank_sits_at_the_centre():
    p = tank_positions(2, 0.25, plane="zx")
    assert np.linalg.norm(p[0] - p[1]) == pytest.approx(2 * 0.25 * K2_POLYGON)
    assert not p[:, 1].any()  # in the z-x plane
    assert not tank_positions(1, 0.4).any()


def test_the_layout_violation_is_the_relative_protrusion():
    p = np.array([[0.3, 0.0, 0.0]])
    assert layout_violation(p, 0.2, 0.5) == 0.0  # touches the wall exactly
    assert layout_violation(p, 0.25, 0.5) == pytest.approx(0.1)


def test_a_sphere_holds_twice_the_pressure_of_a_cylinder_of_the_same_wall():
    # thin-wall membrane (sphere, 2 sigma t / r) against hoop stress (cylinder, sigma t / r)
    sphere = max_storage_pressure_mpa("sphere", 900.0, 2e-3, 0.3, 1.5)
    assert sphere == pytest.approx(2 * 900.0 * 2e-3 / (0.3 * 1.5))
    assert max_storage_pressure_mpa("cylinder", 900.0, 2e-3, 0.3, 1.5) == pytest.approx(sphere / 2)


def test_a_layout_carries_its_mass_ratio_and_cylinder_axis():
    lay = tank_layout("cylinder", 3, 1e-3, volume_m3=0.3, propellant_mass_kg=300.0,
                      inner_half_m=0.9, density_kg_m3=2700.0, ultimate_strength_mpa=310.0,
                      plane="yz")
    assert lay.axis == (1.0, 0.0, 0.0) and lay.length_m == 2 * lay.outer_radius_m
    assert lay.mass_ratio == pytest.approx(lay.tank_mass_kg / 300.0)
    sphere = tank_layout("sphere", 1, 1e-3, volume_m3=0.3, propellant_mass_kg=300.0,
                         inner_half_m=0.9, density_kg_m3=2700.0, ultimate_strength_mpa=310.0)
    assert sphere.fits and sphere.axis is None
    assert sphere.one_tank_mass_kg == hollow_sphere_mass(sphere.outer_radius_m, 1e-3, 2700.0)
