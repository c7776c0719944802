"""Built-in and user environment: NASA-90/91 debris, Grun meteoroids, flux elements."""

import math
from pathlib import Path

import numpy as np
import pytest

from models.survivability.environment import (
    builtin_environment,
    earth_shielding_factor,
    grun_flux,
    meteoroid_velocity_bins,
    nasa91_debris_flux,
    nasa91_inclination_factor,
    read_user_environment,
)

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "environment"


def test_nasa90_flux_above_1cm_equals_the_published_equation_by_hand():
    # Kessler et al. NASA TM-100471: h = 500 km, i = 28.5 deg (Psi = 0.91), t = 1995, S = 70,
    # NASA-90 (no H(d)): Phi1 = 10^(2.5 - 0.5 - 1.5) = 3.162, Phi = 0.7597,
    # F1 = 1.22e-5, g1 = 1.02^7 = 1.1487, F2 = 8.1e10 * 701^-6 = 6.836e-7, g2 = 1.35
    expected = 0.7597 * 0.91 * (1.22e-5 * 1.1487 + 6.836e-7 * 1.35)
    assert nasa91_debris_flux(1.0, 500, 28.5, 1995, 70, size_factor=False) == pytest.approx(expected, rel=1e-3)


def test_nasa91_size_factor_is_1_29_at_1_cm():
    # H(1 cm) = sqrt(10^exp(-(0.78/0.637)^2)) = 1.293 (NASA-91 update)
    ratio = nasa91_debris_flux(1.0, 800, 98, 2000, 120) / nasa91_debris_flux(1.0, 800, 98, 2000, 120, size_factor=False)
    f2_share = 8.1e10 * 701 ** -6 * 1.6 / (1.22e-5 * 1.02 ** 12 + 8.1e10 * 701 ** -6 * 1.6)
    assert ratio == pytest.approx(1.293 * (1 - f2_share) + f2_share, rel=2e-3)


def test_nasa90_inclination_factor_table_value_at_90_deg():
    assert nasa91_inclination_factor(90) == pytest.approx(1.37)  # Kessler et al. table


def test_nasa90_flux_decreases_with_diameter_and_rises_with_altitude_below_1000_km():
    d = np.geomspace(1e-3, 10, 30)
    f = nasa91_debris_flux(d, 800, 98, 2020, 120)
    assert np.all(np.diff(f) < 0)
    assert nasa91_debris_flux(0.1, 900, 98, 2020, 120) > nasa91_debris_flux(0.1, 500, 98, 2020, 120)


def test_grun_interplanetary_flux_at_one_microgram():
    # Grun et al. 1985 (ECSS-E-ST-10-04C): about 1.5 impacts/m^2/yr above 1e-6 g at 1 AU,
    # about 95 above 1e-9 g.
    assert grun_flux(1e-6) == pytest.approx(1.49, rel=0.02)
    assert grun_flux(1e-9) == pytest.approx(95.1, rel=0.02)


def test_earth_shielding_factor_at_800_km():
    # ECSS-E-ST-10-04C: sin eta = (6378.137 + 100)/(6378.137 + 800) = 0.9025, sf = (1 + 0.4307)/2
    assert earth_shielding_factor(800) == pytest.approx(0.7154, abs=2e-4)


def test_meteoroid_speed_bins_have_the_ssp30425_mean_of_about_17_km_s():
    means, probs = meteoroid_velocity_bins(3)
    assert float(means @ probs) == pytest.approx(16.9, abs=0.3)


def test_debris_elements_sum_to_four_times_the_tumbling_surface_flux():
    env = builtin_environment(800, 98, meteoroids=False)
    assert env.flux_m2_yr.sum() == pytest.approx(4 * env.curves[0].total, rel=1e-9)


def test_debris_arrives_in_the_local_horizontal_plane_from_the_forward_half():
    env = builtin_environment(800, 98, meteoroids=False)
    assert np.allclose(env.velocity_m_s[:, 2], 0)
    assert np.all(env.velocity_m_s[:, 0] < 0)       # all travel towards -x: they hit the ram side


def test_debris_relative_speed_never_exceeds_twice_the_orbital_speed():
    env = builtin_environment(800, 98, meteoroids=False)
    v = math.sqrt(3.986004418e14 / (6378137 + 800e3))
    assert env.speed_m_s.max() <= 2 * v + 1e-6


def test_polar_orbit_debris_directions_are_symmetric_about_the_orbit_plane():
    env = builtin_environment(800, 90, meteoroids=False)
    az, _ = env.source_azimuth_elevation_deg()
    order = np.argsort(az)
    np.testing.assert_allclose(env.flux_m2_yr[order], env.flux_m2_yr[order][::-1], rtol=1e-9)


def test_meteoroid_elements_avoid_the_earth_disc():
    env = builtin_environment(800, 98, debris=False)
    _, el = env.source_azimuth_elevation_deg()
    eta = math.degrees(math.asin((6378.137 + 100) / (6378.137 + 800)))
    assert el.min() > -90 + eta - 15  # cell centres below the visible horizon band are dropped


def test_meteoroid_elements_sum_to_focused_shielded_flux():
    from models.survivability.environment import gravitational_focusing_factor
    env = builtin_environment(800, 98, debris=False)
    tot = grun_flux(np.pi * 2.5 * (1e-3) ** 3 / 6) * gravitational_focusing_factor(800) * earth_shielding_factor(800)
    assert env.flux_m2_yr.sum() == pytest.approx(4 * tot, rel=0.03)


def test_user_environment_csv_and_json_examples_agree():
    a = read_user_environment(EXAMPLES / "flux_elements.csv", EXAMPLES / "cumulative_flux.csv")
    b = read_user_environment(EXAMPLES / "environment.json")
    np.testing.assert_allclose(a.flux_m2_yr, b.flux_m2_yr)
    np.testing.assert_allclose(a.velocity_m_s, b.velocity_m_s)
    assert a.populations == b.populations
