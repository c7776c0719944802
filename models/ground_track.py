"""The ground track of a circular orbit on a spherical Earth: the latitude reached at each
argument of latitude, the heading of the track at a latitude, and the inclination of the track
through a point with a given heading. Plain numpy (the gateway may import it).

One relation, three uses:

* the casualty risk takes the inclination of a re-entry state's track as its orbit when the
  request gives none (:mod:`models.casualty.latitude`, :mod:`services.analyses.casualty.risk`);
* the survivability environment places the target along its orbit and finds the heading of
  every debris orbit crossing it (:func:`models.survivability.environment.debris_direction_weights`,
  MODELS.md 4.2);
* the impact latitude distribution of :mod:`models.casualty.latitude` is the time spent per
  latitude along the first relation, with u uniform.

Angles: inclination i in [0, 180] deg (prograde below 90), argument of latitude u from the
ascending node, latitude phi geocentric, heading (azimuth) chi clockwise from north.
"""

from __future__ import annotations

import math

import numpy as np


def ground_track_latitude_rad(inclination_rad, argument_of_latitude_rad):
    """Latitude of a circular orbit's sub-satellite point at an argument of latitude.

        sin(phi) = sin(i) sin(u)

    Parameters
    ----------
    inclination_rad : float or array_like
        i, rad.
    argument_of_latitude_rad : float or array_like
        u, rad from the ascending node (broadcast with ``inclination_rad``).

    Returns
    -------
    numpy.ndarray or float
        phi, rad, in [-i, i] (prograde).

    References
    ----------
    Napier's rules for the right spherical triangle of the ascending node, the sub-satellite
    point and the foot of its meridian on the equator; MODELS.md 4.2 (the target at argument of
    latitude u) and the impact latitude distribution of :mod:`models.casualty.latitude`.
    """
    return np.arcsin(np.sin(inclination_rad) * np.sin(argument_of_latitude_rad))


def ground_track_heading_sine(latitude_rad, inclination_rad):
    """Sine of the heading of a circular orbit's track where it crosses a latitude.

        sin(chi) = cos(i) / cos(phi)

    Parameters
    ----------
    latitude_rad : float or array_like
        phi, rad, within the latitudes the orbit reaches (|phi| <= i for prograde orbits).
    inclination_rad : float or array_like
        i, rad (broadcast with ``latitude_rad``).

    Returns
    -------
    numpy.ndarray or float
        sin(chi), clipped to [-1, 1] (at the turning latitude the track heads due east or west;
        beyond it the ratio would exceed 1). Two headings share it: chi on the ascending branch
        (northward, ``arcsin``) and pi - chi on the descending one.

    References
    ----------
    As :func:`ground_track_latitude_rad`; MODELS.md 4.2 ("the debris heading obeys
    sin A = cos i / cos beta"). The inverse is :func:`ground_track_inclination_deg`.
    """
    return np.clip(np.cos(inclination_rad) / np.cos(latitude_rad), -1, 1)


def ground_track_inclination_deg(latitude_deg: float, heading_deg: float) -> float:
    """Inclination of the orbit whose ground track passes a point with a given heading.

        cos(i) = cos(phi) sin(chi)

    Parameters
    ----------
    latitude_deg : float
        phi, geocentric latitude of the point, deg.
    heading_deg : float
        chi, heading of the velocity, deg clockwise from north (90 = due east).

    Returns
    -------
    float
        i, deg in [0, 180]: prograde below 90 (an eastward component), retrograde above. The
        cosine is clipped to [-1, 1] against round-off.

    Notes
    -----
    The relation of :func:`ground_track_heading_sine` solved for i. A re-entry state's heading
    is planet-relative (MODELS.md 3.2) and is used as it is given: the inertial heading differs
    by the Earth's rotation, up to about 3.5 deg at 7.5 km/s over the equator.

    References
    ----------
    As :func:`ground_track_latitude_rad`; the default orbit of a casualty assessment that gives
    neither an orbit nor a latitude distribution (a re-entry configuration's ``orbit``).
    """
    c = math.cos(math.radians(latitude_deg)) * math.sin(math.radians(heading_deg))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))
