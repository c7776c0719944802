"""Check 9: the ground casualty risk (issue 11) against the world.

* the population grid against its source's world total, the published hemispheric split and
  the land fraction of the Earth's surface;
* the impact latitude distribution's band integral against a numerical quadrature of its
  density (analytic form), and its mean |sin(latitude)| against the closed form 2 sin i / pi;
* the effective population density E_c / DCA of published assessments of real uncontrolled
  re-entries (validation/data/reentry_assessments.json) against the model's.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import integrate

from models.casualty import latitude, population
from models.casualty.assessment import casualty_expectation
from services.analyses.casualty.risk import BAND_EDGES_DEG, effective_density
from validation.common import read_json
from validation.report import row, section, table

NORTHERN_SHARE = 0.88  # W. Rankin, radicalcartography.net, "Population by latitude" (about 88 %)
LAND_FRACTION = 0.292  # land 148.9e6 km^2 of 510.1e6 km^2 (CIA World Factbook, "World: Geography")


def _latitude_rows() -> list[dict]:
    rows = []
    for inc in (28.5, 51.6, 98.0):
        lo, hi = 10.0, 20.0
        p = latitude.band_probabilities(inc, [-90.0, lo, hi, 90.0])[1]
        # the density is per radian of latitude
        quad, _ = integrate.quad(lambda phi, i=inc: float(latitude.impact_latitude_density(math.degrees(phi), i)),
                                 math.radians(lo), math.radians(hi))
        rows.append(row(f"impact latitude, i = {inc:g} deg: probability of the 10-20 deg band",
                        p, quad, source="numerical quadrature (scipy.integrate.quad) of the "
                        "density cos(phi) / (pi sqrt(sin^2 i - sin^2 phi))", reference_kind="analytic",
                        tolerance=1e-6))
        edges = np.linspace(-90.0, 90.0, 18001)
        centres = 0.5 * (edges[:-1] + edges[1:])
        probs = latitude.band_probabilities(inc, edges)
        mean = float(probs @ np.abs(np.sin(np.radians(centres))))
        i = math.radians(latitude.effective_inclination_deg(inc))
        rows.append(row(f"impact latitude, i = {inc:g} deg: mean |sin(latitude)|", mean,
                        2.0 * math.sin(i) / math.pi, source="closed form 2 sin(i) / pi of a "
                        "circular orbit (time-average of |sin(u) sin(i)|)", reference_kind="analytic",
                        tolerance=1e-3))
    return rows


def _population_rows() -> list[dict]:
    grid = population.default_grid()
    meta = population.default_grid_metadata()
    rows = [row("population grid: world total against its source (Natural Earth pop_est sum)",
                grid.total(), meta["world_total"], source=meta["source"], tolerance=1e-6)]
    north = grid.band_density_per_km2([-90.0, 0.0, 90.0])
    area = population.EARTH_MEAN_RADIUS_KM ** 2 * 2 * math.pi  # each hemisphere
    share = north[1] * area / grid.total()
    rows.append(row("population grid: northern hemisphere's share", share, NORTHERN_SHARE,
                    source="W. Rankin, radicalcartography.net, 'Population by latitude' (88 %)",
                    tolerance=3.0, note="country populations spread uniformly over their land"))
    populated = float((grid.count > 0).astype(float).ravel() @ grid.cell_area_km2().ravel()) \
        / (4 * math.pi * population.EARTH_MEAN_RADIUS_KM ** 2)
    rows.append(row("population grid: share of the Earth's area in populated 1-degree cells",
                    populated, LAND_FRACTION, source="CIA World Factbook: land 29.2 % of the "
                    "surface", reference_kind="bound", passed=LAND_FRACTION <= populated <= 0.35,
                    residual="absolute", note="passes when land <= populated <= 0.35: a coastal "
                    "cell counts whole"))
    return rows


def _assessment_rows() -> tuple[list[dict], list[list]]:
    rows, tab = [], []
    grid = population.default_grid()
    for a in read_json("reentry_assessments.json")["assessments"]:
        if not a["complete"]:
            tab.append([a["name"], a["inclination_deg"], a["year"], a["casualty_expectation"], "-",
                        "-", "-", "no published DCA"])
            continue
        # E_c is linear in the density: the density of the published E_c and DCA
        published = a["casualty_expectation"] / casualty_expectation(a["dca_m2"], 1.0)
        model = effective_density(grid, a["inclination_deg"], a["year"])
        rows.append(row(f"{a['name']} ({a['year']}, i = {a['inclination_deg']:g} deg): effective "
                        "population density E_c / DCA", model, published, unit="per km^2",
                        source="; ".join(a["sources"][:2]), tolerance=100 * a["tolerance_fraction"],
                        note=a["tolerance_reason"]))
        tab.append([a["name"], a["inclination_deg"], a["year"], a["casualty_expectation"], a["dca_m2"],
                    published, model, a.get("casualty_expectation_text", "")[:80]])
    return rows, tab


def section_casualty() -> dict:
    assessment_rows, tab = _assessment_rows()
    rows = _latitude_rows() + _population_rows() + assessment_rows
    return section(
        "casualty", "Ground casualty risk: latitude, population and published assessments",
        ["E_c = DCA x sum_b p_b rho_b: the latitude law and the population model together give "
         "the effective density E_c / DCA of an orbit and year, which published assessments of "
         "real re-entries state implicitly (their risk over their casualty area). "
         f"Bands of {BAND_EDGES_DEG[1] - BAND_EDGES_DEG[0]:g} deg; the population grid is "
         "Natural Earth 2019 country populations spread over their land at 1 deg "
         "(models/data/population_ne110m_2019_1deg.json), projected by the UN growth table."],
        rows, [table("Published assessments of uncontrolled re-entries",
                     ["re-entry", "inclination deg", "year", "E_c published", "DCA m^2",
                      "E_c/DCA per km^2", "model per km^2", "note"], tab)],
        sources=["validation/data/reentry_assessments.json (each entry's sources)"],
        not_found=["A published casualty area for ROSAT (2011) and BeppoSAX (2003): their risks are "
                   "listed without a check."])
