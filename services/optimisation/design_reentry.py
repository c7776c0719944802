"""A tank design as a re-entry configuration (services.analyses.reentry.schema.ReentryConfig):
what ``POST /v1/reentry-analyses`` or a campaign (``POST /v1/reentry-campaigns``) would fly
for it. Imports no model kernel.

The configuration is the scenario's structure (MODELS.md 6.1: a box of side L, the
spacecraft's mass, its single wall generated as six panels of the wall's material and
thickness) with the design's n tanks as one internal component of quantity n (outer radius
from the sizing, the design's wall thickness and material), the scenario's initial state,
break-up altitude and demise coefficients, the orbit's inclination and the re-entry year of
the casualty block; ``lmf_object_ids`` is the tank. The robust half (:mod:`.robust`) flies each
sample of this configuration as a campaign does (its values applied by
:func:`services.analyses.campaign.paths.apply_values`), so its statistics are those of a
campaign of this configuration with the same uncertainties and seed.
"""

from __future__ import annotations

from models.tanks import TankLayout
from services.optimisation.design import Design
from services.optimisation.scenario import Scenario

SPACECRAFT_ID = 0
TANK_ID = 1


def spacecraft_reentry_document(scenario: Scenario) -> dict:
    """The configuration without its tanks (what every design shares: the parent phase)."""
    sc = scenario
    re = sc.reentry
    side = sc.spacecraft.side_m
    return {
        "initial_state": re.initial_state.model_dump(mode="json"),
        "options": {"breakup_altitude_km": re.breakup_altitude_km,
                    "coefficients": dict(re.coefficients),
                    "box_equivalent_diameter": re.box_equivalent_diameter},
        "objects": [{"id": SPACECRAFT_ID, "name": "Spacecraft", "parent": None, "shape": "box",
                     "mass_kg": sc.spacecraft.mass_kg, "length_m": side, "width_m": side,
                     "height_m": side, "thickness_mm": sc.spacecraft.wall.thickness_mm,
                     "material": sc.spacecraft.wall.material}],
        "orbit": {"inclination_deg": sc.orbit.inclination_deg},
        "reentry_year": sc.casualty.reentry_year,
    }


def tank_object(design: Design, layout: TankLayout) -> dict:
    """The design's n identical tanks as one object row of quantity n."""
    return {"id": TANK_ID, "name": "Tank", "parent": SPACECRAFT_ID, "shape": design.shape,
            "radius_m": layout.outer_radius_m, "thickness_mm": design.thickness_mm,
            "material": design.material, "quantity": design.tanks}


def design_reentry_document(scenario: Scenario, design: Design, layout: TankLayout) -> dict:
    """The design's re-entry configuration (module docstring), as JSON."""
    doc = spacecraft_reentry_document(scenario)
    doc["objects"] = [*doc["objects"], tank_object(design, layout)]
    doc["lmf_object_ids"] = [TANK_ID]
    return doc
