"""The equations of the ground casualty risk, each against an analytic limit or a closed form
(models/casualty/assessment.py, models/casualty/latitude.py): the casualty area of a fragment
(NASA-STD-8719.14), the effective population density and E_c, and the impact latitude density
of a circular orbit."""

import math

import numpy as np
import pytest
from scipy import integrate

from models.casualty.assessment import casualty_area, casualty_expectation, effective_density_per_km2
from models.casualty.latitude import band_probabilities, impact_latitude_density

#: A_h, the cross-section of a standing person (NASA-STD-8719.14 section 4.7)
A_H = 0.36
EDGES_1DEG = np.arange(-90.0, 90.5, 1.0)


# --- casualty area A_c = (sqrt(A_h) + sqrt(A_i))^2 -------------------------------------------

def test_casualty_area_of_a_point_fragment_is_the_human_cross_section():
    # A_i -> 0: a person is hit only if the fragment lands within their own cross-section
    assert casualty_area(0.0, A_H) == pytest.approx(0.36, rel=1e-15)


def test_casualty_area_of_a_one_square_metre_fragment():
    # (sqrt(0.36) + sqrt(1))^2 = (0.6 + 1)^2 = 2.56 m^2
    assert casualty_area(1.0, A_H) == pytest.approx(2.56, rel=1e-15)


def test_casualty_area_of_a_tumbling_sphere_uses_its_disc():
    # a sphere of diameter 1 m shows its disc pi/4 m^2 from every side:
    # (0.6 + sqrt(pi)/2)^2 = 2.20887... m^2
    assert casualty_area(math.pi / 4, A_H) == pytest.approx((0.6 + math.sqrt(math.pi) / 2) ** 2, rel=1e-15)
    assert casualty_area(math.pi / 4, A_H) == pytest.approx(2.20887, abs=1e-5)


def test_casualty_area_of_a_large_fragment_tends_to_its_cross_section():
    # (sqrt(A_h) + sqrt(A_i))^2 / A_i = (1 + sqrt(A_h / A_i))^2 -> 1 as A_i >> A_h
    for a_i in (1e2, 1e4, 1e6):
        assert casualty_area(a_i, A_H) / a_i == pytest.approx((1 + math.sqrt(A_H / a_i)) ** 2, rel=1e-14)
    assert casualty_area(1e6, A_H) / 1e6 == pytest.approx(1.0, abs=2e-3)


def test_casualty_area_counts_a_negative_cross_section_as_a_point():
    # a round-off negative final cross-section must not raise (sqrt of a negative number)
    assert casualty_area(-1e-18, A_H) == casualty_area(0.0, A_H)


def test_casualty_area_without_a_person_is_the_fragment_itself():
    assert casualty_area(2.5, 0.0) == pytest.approx(2.5, rel=1e-15)


# --- effective density sum_b p_b rho_b and E_c = DCA x it -----------------------------------

def test_effective_density_of_a_uniform_world_is_its_density():
    # the band probabilities sum to 1, so a uniform density is met whatever the orbit
    rho = np.full(EDGES_1DEG.size - 1, 16.7)
    for inclination in (28.5, 51.6, 98.0):
        p = band_probabilities(inclination, EDGES_1DEG)
        assert effective_density_per_km2(p, rho) == pytest.approx(16.7, rel=1e-12)


def test_effective_density_of_an_equatorial_orbit_is_the_equators():
    # i = 0: all the probability in the two bands beside the equator, half each
    rho = np.arange(EDGES_1DEG.size - 1, dtype=float)
    p = band_probabilities(0.0, EDGES_1DEG)
    assert effective_density_per_km2(p, rho) == pytest.approx(0.5 * (rho[89] + rho[90]), rel=1e-15)


def test_casualty_expectation_of_one_square_kilometre_among_one_person_per_square_kilometre_is_one():
    assert casualty_expectation(1e6, 1.0) == pytest.approx(1.0, rel=1e-15)


def test_casualty_expectation_is_linear_in_the_population_density():
    rho = np.linspace(0.0, 400.0, EDGES_1DEG.size - 1)
    p = band_probabilities(51.6, EDGES_1DEG)
    base = casualty_expectation(8.0, effective_density_per_km2(p, rho))
    for k in (0.0, 0.5, 3.0, 10.0):
        assert casualty_expectation(8.0, effective_density_per_km2(p, k * rho)) == pytest.approx(k * base, rel=1e-12)


def test_casualty_expectation_is_linear_in_the_casualty_area():
    # fragments falling together: E_c of their total area is the sum of their E_c
    areas = [0.36, 2.56, 11.0]
    assert casualty_expectation(sum(areas), 23.0) == pytest.approx(
        sum(casualty_expectation(a, 23.0) for a in areas), rel=1e-14)
    assert casualty_expectation(0.0, 23.0) == 0.0


def test_casualty_expectation_at_the_licensing_limit():
    # NASA-STD-8719.14 limit E_c = 1e-4: at 20 people per km^2 a DCA of 5 m^2 reaches it
    assert casualty_expectation(5.0, 20.0) == pytest.approx(1e-4, rel=1e-14)


# --- the impact latitude density cos(phi) / (pi sqrt(sin^2 i - sin^2 phi)) -----------------

@pytest.mark.parametrize("inclination", [10.0, 51.6, 80.0])
def test_latitude_density_integrates_to_one(inclination):
    # the 1/sqrt singularities at +-i are integrable; adaptive quadrature converges on them
    i = math.radians(inclination)
    total, _ = integrate.quad(lambda phi: float(impact_latitude_density(math.degrees(phi), inclination)),
                              -i, i, limit=200)
    assert total == pytest.approx(1.0, abs=1e-7)


def test_latitude_density_is_singular_at_the_turning_latitudes():
    # near phi = i the density grows as 1 / sqrt(i - phi): quartering the distance doubles it
    i = 51.6
    near = impact_latitude_density([i - 1e-4, i - 0.25e-4], i)
    assert near[1] / near[0] == pytest.approx(2.0, rel=1e-3)
    assert np.isinf(impact_latitude_density(i, i)) and np.isinf(impact_latitude_density(-i, i))
    assert impact_latitude_density(i + 0.1, i) == 0.0
