"""The atmosphere table against the U.S. Standard Atmosphere 1976's published values.

Source of every value: U.S. Standard Atmosphere, 1976, NOAA-S/T 76-1562 (NASA-TM-X-74335),
Part 4, Table I (geometric altitude), four or five significant figures as printed.
"""

import math

import numpy as np
import pytest

from models.atmosphere import atmosphere, atmosphere_table, properties, published_densities
from models.demise.atmosphere import atmosphere_at

# (altitude km, density kg/m^3) from Table I. Below 86 km the table comes from ussa1976 alone;
# above, these altitudes are NOT among the correction anchors (models/data/...csv), so they
# check the correction and the interpolation between anchors.
TABLE_I_DENSITY_BELOW_150_KM = [
    (0, 1.2250), (1, 1.1117), (5, 0.73643), (10, 0.41351), (15, 0.19476), (20, 0.088910),
    (30, 0.018410), (40, 3.9957e-3), (50, 1.0269e-3), (60, 3.0968e-4), (70, 8.2829e-5),
    (80, 1.8458e-5), (91, 2.860e-6), (95, 1.393e-6), (115, 4.289e-8), (140, 3.831e-9),
]
TABLE_I_DENSITY_ABOVE_150_KM = [(180, 5.194e-10), (250, 6.073e-11), (350, 7.014e-12),
                                (450, 1.184e-12)]
TABLE_I_TEMPERATURE_K = [(0, 288.15), (10, 223.25), (20, 216.65), (50, 270.65), (86, 186.87),
                         (100, 195.08), (120, 360.00), (150, 634.39), (500, 999.24),
                         (1000, 1000.0)]
TABLE_I_SPEED_OF_SOUND = [(0, 340.29), (10, 299.53), (20, 295.07), (50, 329.80), (80, 282.54),
                          (86, 274.10)]


@pytest.mark.parametrize("altitude_km, published", TABLE_I_DENSITY_BELOW_150_KM)
def test_density_within_one_percent_of_table_i_below_150_km(altitude_km, published):
    assert properties(altitude_km * 1e3)["density_kg_m3"] == pytest.approx(published, rel=0.01)


@pytest.mark.parametrize("altitude_km, published", TABLE_I_DENSITY_ABOVE_150_KM)
def test_density_within_half_a_percent_of_table_i_above_150_km(altitude_km, published):
    assert properties(altitude_km * 1e3)["density_kg_m3"] == pytest.approx(published, rel=0.005)


def test_density_reproduces_every_correction_anchor():
    for z, rho in zip(*published_densities()):
        assert properties(z)["density_kg_m3"] == pytest.approx(rho, rel=1e-6)


@pytest.mark.parametrize("altitude_km, published", TABLE_I_TEMPERATURE_K)
def test_temperature_matches_table_i(altitude_km, published):
    assert properties(altitude_km * 1e3)["temperature_k"] == pytest.approx(published, abs=0.1)


@pytest.mark.parametrize("altitude_km, published", TABLE_I_SPEED_OF_SOUND)
def test_speed_of_sound_matches_table_i(altitude_km, published):
    assert properties(altitude_km * 1e3)["speed_of_sound_m_s"] == pytest.approx(published, abs=0.02)


def test_sea_level_mean_free_path_matches_table_i():
    # Table I: 6.6328e-8 m at sea level
    assert properties(0.0)["mean_free_path_m"] == pytest.approx(6.6328e-8, rel=1e-3)


def test_density_falls_monotonically_over_the_whole_range():
    table = atmosphere_table()
    assert np.all(np.diff(table[1]) < 0)


def test_speed_of_sound_is_finite_and_continuous_at_86_km():
    below = properties(85_950.0)["speed_of_sound_m_s"]
    above = properties(86_050.0)["speed_of_sound_m_s"]
    assert math.isfinite(above) and above == pytest.approx(below, rel=2e-3)


def test_below_sea_level_clamps_and_above_top_extrapolates_exponentially():
    table = atmosphere_table()
    assert atmosphere_at(table, -500.0)[0] == pytest.approx(1.225, rel=1e-6)
    rho_999, rho_1000 = (atmosphere_at(table, z)[0] for z in (999_000.0, 1_000_000.0))
    rho_1001 = atmosphere_at(table, 1_001_000.0)[0]
    assert rho_1001 < rho_1000
    assert rho_1001 / rho_1000 == pytest.approx(rho_1000 / rho_999, rel=1e-3)


def test_plain_python_lookup_equals_the_compiled_kernel_bit_for_bit():
    # The mission-sizing model (and the gateway) read the table in plain Python, the
    # integrator through the numba kernel: the same design must see the same density.
    import numpy as np

    table = atmosphere_table()
    altitudes = np.concatenate([np.random.default_rng(7).uniform(-2e3, 1.3e6, 20000),
                                np.arange(0.0, 1.01e6, 4999.0), [0.0, 86e3, 1e6, 1.2e6]])
    for z in altitudes:
        assert atmosphere(float(z)) == tuple(float(v) for v in atmosphere_at(table, float(z))), z
