"""The ground track of a circular orbit (models/ground_track.py), against the tracks whose
inclination and heading are known without the formula and against each other's inverse."""

import math

import numpy as np
import pytest

from models.ground_track import (ground_track_heading_sine, ground_track_inclination_deg,
                                 ground_track_latitude_rad)


# --- ground-track inclination cos i = cos(phi) sin(chi) -------------------------------------

@pytest.mark.parametrize("latitude_deg, heading_deg, inclination_deg", [
    (0.0, 90.0, 0.0),      # due east on the equator: equatorial, prograde
    (0.0, -90.0, 180.0),   # due west on the equator: equatorial, retrograde
    (0.0, 0.0, 90.0),      # due north: polar
    (0.0, 180.0, 90.0),    # due south: polar
    (0.0, -8.0, 98.0),     # the reference re-entry state: sun-synchronous-like
    (30.0, 90.0, 30.0),    # heading east at the turning latitude: i = phi
    (-30.0, 90.0, 30.0),   # the same in the south
    (60.0, -90.0, 120.0),  # heading west at the turning latitude of a retrograde orbit
])
def test_ground_track_inclination_of_known_tracks(latitude_deg, heading_deg, inclination_deg):
    assert ground_track_inclination_deg(latitude_deg, heading_deg) == pytest.approx(inclination_deg, abs=1e-9)


def test_ground_track_never_reaches_beyond_its_inclination():
    # a great circle of inclination i stays within |phi| <= i (prograde) or 180 - i (retrograde)
    rng = np.random.default_rng(20)
    for phi, chi in zip(rng.uniform(-89.0, 89.0, 200), rng.uniform(-180.0, 180.0, 200)):
        i = ground_track_inclination_deg(phi, chi)
        assert abs(phi) <= min(i, 180.0 - i) + 1e-9


def test_ground_track_inclination_inverts_the_heading_of_the_track():
    # along an orbit of inclination i, latitude sin(phi) = sin(i) sin(u) and azimuth from north
    # tan(chi) = cos(i) / (sin(i) cos(u)) ... equivalently sin(chi) = cos(i) / cos(phi)
    for i_deg in (28.5, 51.6, 97.8):
        i = math.radians(i_deg)
        for u in np.radians([5.0, 40.0, 80.0, 130.0]):
            phi = math.asin(math.sin(i) * math.sin(u))
            chi = math.atan2(math.cos(i), math.sin(i) * math.cos(u))
            assert ground_track_inclination_deg(math.degrees(phi), math.degrees(chi)) == pytest.approx(i_deg, abs=1e-9)


def test_track_latitude_peaks_at_the_inclination_a_quarter_orbit_after_the_node():
    i = math.radians(51.6)
    assert ground_track_latitude_rad(i, 0.0) == 0.0
    assert ground_track_latitude_rad(i, math.pi / 2) == pytest.approx(i, abs=1e-12)
    assert ground_track_latitude_rad(i, -math.pi / 2) == pytest.approx(-i, abs=1e-12)
    # a polar orbit's latitude is its argument of latitude (first quarter)
    u = np.radians([10.0, 45.0, 80.0])
    np.testing.assert_allclose(ground_track_latitude_rad(math.pi / 2, u), u, atol=1e-12)


def test_track_heads_due_north_on_a_polar_orbit_and_east_at_its_turning_latitude():
    assert ground_track_heading_sine(math.radians(40.0), math.pi / 2) == pytest.approx(0.0, abs=1e-15)
    i = math.radians(28.5)
    assert ground_track_heading_sine(i, i) == pytest.approx(1.0, abs=1e-12)
    # beyond the turning latitude the ratio exceeds 1: clipped
    assert ground_track_heading_sine(i + 0.1, i) == 1.0
    # at the equator the heading is 90 deg - i on the ascending branch
    assert math.degrees(math.asin(ground_track_heading_sine(0.0, i))) == pytest.approx(90.0 - 28.5, abs=1e-9)


def test_heading_and_inclination_are_each_others_inverse():
    for i_deg in (5.0, 51.6, 97.8, 140.0):
        for phi_deg in (-0.9 * min(i_deg, 180 - i_deg), 0.0, 0.5 * min(i_deg, 180 - i_deg)):
            chi = math.degrees(math.asin(float(ground_track_heading_sine(math.radians(phi_deg), math.radians(i_deg)))))
            for heading in (chi, 180.0 - chi):  # ascending and descending branch
                assert ground_track_inclination_deg(phi_deg, heading) == pytest.approx(i_deg, abs=1e-8)
