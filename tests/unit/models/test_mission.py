"""Mission sizing (MODELS.md section 5) against analytic results and published examples."""

import math

import pytest

from models.atmosphere import density
from models.constants import MU_EARTH, R_EARTH, SECONDS_PER_YEAR
from models.mission import (MissionParameters, hohmann_burns, hohmann_delta_v,
                            hohmann_with_plane_change, mission_budget, propellant_mass)


def test_hohmann_matches_vallado_example_6_1():
    # Vallado, Fundamentals of Astrodynamics and Applications, 4th ed., example 6-1:
    # 191.34411 km to 35 781.34857 km altitude: 2.457038 + 1.478187 = 3.935224 km/s.
    r1, r2 = R_EARTH + 191.34411e3, R_EARTH + 35_781.34857e3
    dv1, dv2 = hohmann_burns(r1, r2)
    assert dv1 == pytest.approx(2457.038, abs=0.01)
    assert dv2 == pytest.approx(1478.187, abs=0.01)
    assert hohmann_delta_v(r1, r2) == pytest.approx(3935.224, abs=0.01)


def test_hohmann_is_symmetric_in_direction():
    assert hohmann_delta_v(7.0e6, 7.2e6) == pytest.approx(hohmann_delta_v(7.2e6, 7.0e6), rel=1e-12)


def test_plane_change_alone_is_the_isosceles_velocity_triangle():
    r = R_EARTH + 800e3
    di = math.radians(0.2)
    expected = 2 * math.sqrt(MU_EARTH / r) * math.sin(di / 2)
    assert hohmann_with_plane_change(r, r, di) == pytest.approx(expected, rel=1e-9)


def test_injection_without_plane_change_is_a_plain_hohmann():
    r1, r2 = R_EARTH + 765e3, R_EARTH + 800e3
    assert hohmann_with_plane_change(r1, r2, 0.0) == pytest.approx(hohmann_delta_v(r1, r2), rel=1e-9)


def test_drag_makeup_per_manoeuvre_equals_the_drag_impulse_over_the_interval():
    # Momentum balance: the reboost replaces what drag took, D/m * (time between manoeuvres),
    # with D = 0.5 rho V^2 S C_D (first order in the decay, which is ~100 m here).
    mass, area, altitude = 1000.0, 10.0, 400.0
    b = mission_budget(mass, area, altitude, 5.0)
    rho = density(altitude * 1e3)
    v = math.sqrt(MU_EARTH / (R_EARTH + altitude * 1e3))
    drag_accel = 0.5 * rho * v**2 * area * 2.2 / mass
    assert b.decay_delta_v_per_manoeuvre_m_s == pytest.approx(drag_accel * b.manoeuvre_interval_s,
                                                              rel=0.01)
    assert b.decay_m_s == pytest.approx(drag_accel * b.manoeuvre_interval_s * b.manoeuvre_count,
                                        rel=0.01)


def test_total_decay_delta_v_approaches_drag_times_lifetime_when_manoeuvres_are_frequent():
    mass, area, altitude, years = 500.0, 5.0, 300.0, 2.0
    b = mission_budget(mass, area, altitude, years)
    rho = density(altitude * 1e3)
    v = math.sqrt(MU_EARTH / (R_EARTH + altitude * 1e3))
    drag_accel = 0.5 * rho * v**2 * area * 2.2 / mass
    assert b.manoeuvre_count > 100
    assert b.decay_m_s == pytest.approx(drag_accel * years * SECONDS_PER_YEAR, rel=0.02)


def test_inclination_maintenance_is_speed_times_drift_for_small_angles():
    b = mission_budget(2000.0, 7.29, 800.0, 10.0)
    v = math.sqrt(MU_EARTH / (R_EARTH + 800e3))
    assert b.inclination_m_s == pytest.approx(v * math.radians(0.05) * 10, rel=1e-6)


def test_disposal_is_a_hohmann_down_to_600_km_and_nothing_below_it():
    b = mission_budget(2000.0, 7.29, 800.0, 10.0)
    assert b.disposal_m_s == pytest.approx(hohmann_delta_v(R_EARTH + 800e3, R_EARTH + 600e3))
    assert mission_budget(2000.0, 7.29, 550.0, 10.0).disposal_m_s == 0.0


def test_propellant_mass_inverts_to_the_rocket_equation():
    m_f = propellant_mass(2000.0, 200.0, 200.0)
    assert 200.0 * 9.81 * math.log(2000.0 / (2000.0 - m_f)) == pytest.approx(200.0, rel=1e-12)


def test_tank_volume_is_pressurant_factor_times_propellant_volume():
    b = mission_budget(2000.0, 7.29, 800.0, 10.0)
    assert b.tank_volume_m3 == pytest.approx(1.4 * b.propellant_mass_kg / 1020.0, rel=1e-12)


def test_budget_grows_with_lifetime_and_area_and_falls_with_altitude():
    base = mission_budget(1000.0, 5.0, 500.0, 5.0)
    assert mission_budget(1000.0, 5.0, 500.0, 10.0).decay_m_s > base.decay_m_s
    assert mission_budget(1000.0, 10.0, 500.0, 5.0).decay_m_s > base.decay_m_s
    assert mission_budget(1000.0, 5.0, 450.0, 5.0).decay_m_s > base.decay_m_s
    assert mission_budget(1000.0, 5.0, 500.0, 5.0).total_m_s == pytest.approx(base.total_m_s)


def test_every_constant_is_a_setting():
    default = mission_budget(2000.0, 7.29, 800.0, 10.0)
    higher_isp = mission_budget(2000.0, 7.29, 800.0, 10.0, MissionParameters(specific_impulse_s=300))
    assert higher_isp.total_m_s == pytest.approx(default.total_m_s)
    assert higher_isp.propellant_mass_kg < default.propellant_mass_kg
    no_injection_error = MissionParameters(injection_altitude_error_km=0,
                                           injection_inclination_error_deg=0)
    assert mission_budget(2000.0, 7.29, 800.0, 10.0, no_injection_error).injection_m_s == 0.0


def test_reference_mission_budget_is_in_the_published_range():
    # A MetOp-class mission (4085 kg, 18 m^2, 817 km, 98.7 deg, 5 years):
    # the hydrazine load of such a satellite is some 300-400 kg (MetOp-A carried 316 kg of
    # hydrazine for a 5-year design life, ESA MetOp fact sheet), so the model's budget must fall
    # in that range; most of it is disposal, then injection and inclination.
    b = mission_budget(4085.0, 18.0, 817.0, 5.0)
    assert 250.0 < b.propellant_mass_kg < 450.0
    assert b.disposal_m_s > b.injection_m_s > b.inclination_m_s > b.decay_m_s
