"""Impact latitude distribution of an uncontrolled re-entry from a circular orbit.

An object on a circular orbit of inclination i whose decay is equally likely at every argument
of latitude u (the time along the orbit is uniform in u) is at the latitude phi with
sin(phi) = sin(i) sin(u) (:func:`models.ground_track.ground_track_latitude_rad`). Its probability
density in latitude (per radian) is

    p(phi) = cos(phi) / (pi sqrt(sin^2 i - sin^2 phi)),     |phi| < i  (i <= 90 deg),

and zero beyond the turning latitudes +-i, where p is infinite but integrable. The probability
of a band [phi1, phi2] is the closed-form integral

    P = (1/pi) [arcsin(sin phi2 / sin i) - arcsin(sin phi1 / sin i)]

with each ratio clipped to [-1, 1] (a band edge beyond the turning latitude counts as the
turning latitude). ``band_probabilities`` uses only this integral, never a point density, so
no band is NaN or infinite at the turning latitude.

Special cases, exact:

* i = 0: the object stays on the equator: all the probability is in the band that contains
  latitude 0; when 0 is an edge shared by two bands it is split half and half (the limit of the
  symmetric distribution as i -> 0).
* i = 90 deg: sin i = 1 and the integral is (phi2 - phi1)/pi: uniform in latitude over
  [-90, 90] deg (not uniform in area: a polar orbit spends as long over each degree of
  latitude, and the polar bands are small).
* retrograde 90 < i <= 180: the ground track of inclination i reaches the same latitudes, at the
  same rate, as that of 180 - i; i = 180 is the equatorial case.

Out of scope, on purpose: the shift of the fragment footprint along track (fragments land
downrange of the break-up point, up to some hundred km), the spread across track, the latitude
bias of the final decay of a real orbit (Bacon & Matney, IAASS 2016, NASA NTRS 20160006341:
decays are not exactly uniform in the argument of latitude), an eccentric orbit. The
distribution is that of the time spent per latitude band.

References: Patera, "Hazard analysis for uncontrolled space vehicle reentry", J. Spacecraft
Rockets 45 (2008), doi:10.2514/1.30173 (the impact probability density of a random decay);
the density and its band integral are also those of NASA-STD-8719.14 / DAS (latitude
weighting of the population).
"""

from __future__ import annotations

import numpy as np


def effective_inclination_deg(inclination_deg: float) -> float:
    """The inclination in [0, 90] deg whose ground track covers the same latitudes at the same
    rate: i for 0 <= i <= 90, 180 - i for 90 < i <= 180. ValueError outside [0, 180]."""
    i = float(inclination_deg)
    if not np.isfinite(i) or not 0.0 <= i <= 180.0:
        raise ValueError(f"inclination_deg must lie in [0, 180] deg (got {inclination_deg})")
    return 180.0 - i if i > 90.0 else i


def _validated_edges(edges_deg) -> np.ndarray:
    edges = np.asarray(edges_deg, dtype=float)
    if edges.ndim != 1 or edges.size < 2:
        raise ValueError("edges_deg must be a 1-D sequence of at least two latitudes")
    if not np.all(np.isfinite(edges)):
        raise ValueError("edges_deg must be finite")
    if edges[0] < -90.0 or edges[-1] > 90.0:
        raise ValueError("edges_deg must lie in [-90, 90] deg")
    if np.any(np.diff(edges) <= 0.0):
        raise ValueError("edges_deg must be strictly increasing")
    return edges


def _point_mass_split(latitude_deg: float, edges: np.ndarray) -> np.ndarray:
    """Fractions of a point mass at latitude_deg per band: 1 in the band that holds it, a half
    to each of two bands whose shared edge it is."""
    out = np.zeros(edges.size - 1)
    on_edge = np.flatnonzero(edges == latitude_deg)
    if on_edge.size:
        k = int(on_edge[0])
        if 0 < k < edges.size - 1:
            out[k - 1] = out[k] = 0.5
        else:  # the outermost edge: the single band beside it
            out[min(k, edges.size - 2)] = 1.0
        return out
    out[int(np.searchsorted(edges, latitude_deg)) - 1] = 1.0
    return out


def band_probabilities(inclination_deg: float, edges_deg) -> np.ndarray:
    """Probability that an uncontrolled re-entry from a circular orbit lands in each latitude band.

    Parameters
    ----------
    inclination_deg : float
        Orbit inclination, deg, in [0, 180] (retrograde maps to 180 - i).
    edges_deg : array_like, shape (n + 1,)
        Band edges, deg, strictly increasing, within [-90, 90], and covering the latitudes the
        orbit reaches: edges_deg[0] <= -i and edges_deg[-1] >= i (effective i), so that the
        result sums to 1.

    Returns
    -------
    numpy.ndarray, shape (n,)
        P(band) = (1/pi)[arcsin(sin phi2/sin i) - arcsin(sin phi1/sin i)], ratios clipped to
        [-1, 1]; sums to 1 (to rounding). i = 0: the band holding the equator (split evenly when
        0 is a shared edge).
    """
    i_deg = effective_inclination_deg(inclination_deg)
    edges = _validated_edges(edges_deg)
    if edges[0] > -i_deg or edges[-1] < i_deg:
        raise ValueError(f"edges_deg must cover the latitudes the orbit reaches, [-{i_deg:g}, {i_deg:g}] deg "
                         f"(got [{edges[0]:g}, {edges[-1]:g}])")
    if i_deg == 0.0:
        return _point_mass_split(0.0, edges)
    ratio = np.clip(np.sin(np.radians(edges)) / np.sin(np.radians(i_deg)), -1.0, 1.0)
    return np.diff(np.arcsin(ratio)) / np.pi


def impact_latitude_density(latitude_deg, inclination_deg: float) -> np.ndarray:
    """Point density p(phi), per radian of latitude, for plots only (band probabilities come from
    the integral in ``band_probabilities``): cos(phi)/(pi sqrt(sin^2 i - sin^2 phi)) for
    |phi| < i, 0 for |phi| >= i (infinite at phi = +-i, returned as inf). Undefined for i = 0
    (a point mass): ValueError."""
    i_deg = effective_inclination_deg(inclination_deg)
    if i_deg == 0.0:
        raise ValueError("the latitude density of an equatorial orbit (i = 0 or 180 deg) is a point mass "
                         "at the equator; use band_probabilities")
    phi = np.radians(np.asarray(latitude_deg, dtype=float))
    s2 = np.sin(np.radians(i_deg)) ** 2 - np.sin(phi) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(s2 > 0.0, np.cos(phi) / (np.pi * np.sqrt(np.where(s2 > 0.0, s2, 1.0))), 0.0)
    return np.where((s2 == 0.0) & (np.abs(phi) < np.pi / 2), np.inf, p)


def user_band_probabilities(latitudes_deg, weights, edges_deg) -> np.ndarray:
    """Band probabilities of a user-given impact latitude distribution.

    The distribution is a set of point masses: weights[k] is the (relative) probability that the
    debris lands at latitudes_deg[k], e.g. the impact latitudes of a Monte Carlo of re-entries
    with their weights. A mass on an edge shared by two bands is split evenly between them.

    Parameters
    ----------
    latitudes_deg : array_like, shape (m,)
        Impact latitudes, deg, finite, in [-90, 90] and within [edges_deg[0], edges_deg[-1]].
    weights : array_like, shape (m,)
        Non-negative finite weights, not all zero; normalised here.
    edges_deg : array_like, shape (n + 1,)
        Band edges as for ``band_probabilities``.

    Returns
    -------
    numpy.ndarray, shape (n,)
        Probability per band; sums to 1.

    Raises
    ------
    ValueError
        naming the rule broken.
    """
    edges = _validated_edges(edges_deg)
    lat = np.asarray(latitudes_deg, dtype=float)
    w = np.asarray(weights, dtype=float)
    if lat.ndim != 1 or w.ndim != 1:
        raise ValueError("latitudes_deg and weights must be 1-D sequences")
    if lat.size == 0:
        raise ValueError("latitudes_deg must hold at least one latitude")
    if lat.size != w.size:
        raise ValueError(f"latitudes_deg and weights must have the same length ({lat.size} != {w.size})")
    if not np.all(np.isfinite(lat)):
        raise ValueError("latitudes_deg must be finite")
    if np.any(np.abs(lat) > 90.0):
        raise ValueError("latitudes_deg must lie in [-90, 90] deg")
    if np.any(lat < edges[0]) or np.any(lat > edges[-1]):
        raise ValueError(f"latitudes_deg must lie within the band edges [{edges[0]:g}, {edges[-1]:g}] deg")
    if not np.all(np.isfinite(w)):
        raise ValueError("weights must be finite")
    if np.any(w < 0.0):
        raise ValueError("weights must be non-negative")
    total = w.sum()
    if total <= 0.0:
        raise ValueError("weights must not all be zero")
    n = edges.size - 1
    # Interior points: the band index by searchsorted; points exactly on an edge are split.
    k = np.searchsorted(edges, lat, side="right") - 1
    on_edge = np.isin(lat, edges)
    out = np.bincount(np.clip(k[~on_edge], 0, n - 1), weights=w[~on_edge], minlength=n).astype(float)
    for latitude, weight in zip(lat[on_edge], w[on_edge]):
        out += weight * _point_mass_split(float(latitude), edges)
    return out / total
