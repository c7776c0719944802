"""Mission sizing at the JSON edge: the budget request/response and the mission-sizing sweep.

The same pydantic models validate the CLI's stdin and the gateway's body, so both report the
same field and rule (MODELS.md section 5; bounds below are the model's validity range).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import fields
from typing import Annotated, Any, Callable, Literal

from pydantic import ConfigDict, Field, field_validator

from models.mission import MissionParameters, cube_side_m, mission_budget
from services.platform.input_model import InputModel

_DEFAULTS = MissionParameters()
#: Altitude validity of the sizing model: below 200 km a circular orbit decays within days
#: and the drag-compensation model breaks down; above 2000 km the orbit is out of LEO.
MIN_ALTITUDE_KM, MAX_ALTITUDE_KM = 200.0, 2000.0

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]


class MissionConstants(InputModel):
    """Every constant of MODELS.md section 5, defaulted as there."""

    model_config = ConfigDict(extra="forbid")

    drag_coefficient: Positive = _DEFAULTS.drag_coefficient
    specific_impulse_s: Positive = _DEFAULTS.specific_impulse_s
    ground_track_tolerance_km: Positive = _DEFAULTS.ground_track_tolerance_km
    inclination_drift_deg_per_year: NonNegative = _DEFAULTS.inclination_drift_deg_per_year
    injection_altitude_error_km: Annotated[float, Field(ge=0, lt=MIN_ALTITUDE_KM)] = \
        _DEFAULTS.injection_altitude_error_km
    injection_inclination_error_deg: Annotated[float, Field(ge=0, le=90)] = \
        _DEFAULTS.injection_inclination_error_deg
    disposal_altitude_km: Annotated[float, Field(ge=0, le=MAX_ALTITUDE_KM)] = \
        _DEFAULTS.disposal_altitude_km
    pressurant_factor: Annotated[float, Field(ge=1, allow_inf_nan=False)] = \
        _DEFAULTS.pressurant_factor
    propellant_density_kg_m3: Positive = _DEFAULTS.propellant_density_kg_m3
    standard_gravity_m_s2: Positive = _DEFAULTS.standard_gravity_m_s2

    def parameters(self) -> MissionParameters:
        return MissionParameters(**{f.name: getattr(self, f.name) for f in fields(MissionParameters)})


Altitude = Annotated[float, Field(ge=MIN_ALTITUDE_KM, le=MAX_ALTITUDE_KM, allow_inf_nan=False)]
Inclination = Annotated[float, Field(ge=0, le=180, allow_inf_nan=False)]


class MissionBudgetRequest(MissionConstants):
    """A circular sun-synchronous mission to size."""

    spacecraft_mass_kg: Positive
    cross_section_m2: Positive
    altitude_km: Altitude
    inclination_deg: Inclination
    lifetime_years: Positive


def budget_response(request: MissionBudgetRequest) -> dict[str, Any]:
    b = mission_budget(request.spacecraft_mass_kg, request.cross_section_m2, request.altitude_km,
                       request.lifetime_years, request.parameters())
    return {
        "delta_v_m_s": {"decay": b.decay_m_s, "inclination": b.inclination_m_s,
                        "injection": b.injection_m_s, "disposal": b.disposal_m_s,
                        "total": b.total_m_s},
        "propellant_mass_kg": b.propellant_mass_kg,
        "tank_volume_m3": b.tank_volume_m3,
        "details": {
            "atmospheric_density_kg_m3": b.atmospheric_density_kg_m3,
            "orbital_period_s": b.orbital_period_s,
            "orbital_speed_m_s": b.orbital_speed_m_s,
            "decay_per_orbit_m": b.decay_per_orbit_m,
            "orbits_to_ground_track_tolerance": _finite_or_none(b.orbits_to_tolerance),
            "manoeuvre_interval_days": _finite_or_none(b.manoeuvre_interval_s / 86400.0),
            "manoeuvre_count": b.manoeuvre_count,
            "decay_delta_v_per_manoeuvre_m_s": b.decay_delta_v_per_manoeuvre_m_s,
        },
        "inputs": request.model_dump(),
    }


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _non_empty_unique(values: list[float]) -> list[float]:
    if len(set(values)) != len(values):
        raise ValueError("values must be unique")
    return values


class MissionSweepRequest(MissionConstants):
    """A grid of spacecraft masses x mission lifetimes x altitudes, sized point by point.

    Without ``cross_section_m2`` each mass gets the face area of its cube model,
    S = L^2 with L = (m_s / rho_s)^(1/3) (MODELS.md 6.1).
    """

    kind: Literal["mission_sizing"] = "mission_sizing"
    spacecraft_mass_kg: Annotated[list[Positive], Field(min_length=1)]
    lifetime_years: Annotated[list[Positive], Field(min_length=1)]
    altitude_km: Annotated[list[Altitude], Field(min_length=1)]
    inclination_deg: Inclination = 98.0
    cross_section_m2: Positive | None = None
    spacecraft_density_kg_m3: Positive = 100.0

    _unique = field_validator("spacecraft_mass_kg", "lifetime_years", "altitude_km")(
        _non_empty_unique)

    @property
    def size(self) -> int:
        return len(self.spacecraft_mass_kg) * len(self.lifetime_years) * len(self.altitude_km)


def run_mission_sweep(request: MissionSweepRequest,
                      on_progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Size every grid point; points ordered mass-major, then lifetime, then altitude."""
    constants = request.model_dump(include=set(MissionConstants.model_fields))
    total = request.size
    step = max(1, total // 20)
    points = []
    grid = itertools.product(request.spacecraft_mass_kg, request.lifetime_years,
                             request.altitude_km)
    for index, (mass, years, altitude) in enumerate(grid, start=1):
        area = request.cross_section_m2 or cube_side_m(mass, request.spacecraft_density_kg_m3) ** 2
        one = MissionBudgetRequest(spacecraft_mass_kg=mass, cross_section_m2=area,
                                   altitude_km=altitude, inclination_deg=request.inclination_deg,
                                   lifetime_years=years, **constants)
        out = budget_response(one)
        points.append({"spacecraft_mass_kg": mass, "lifetime_years": years,
                       "altitude_km": altitude, "cross_section_m2": area,
                       "delta_v_m_s": out["delta_v_m_s"],
                       "propellant_mass_kg": out["propellant_mass_kg"],
                       "tank_volume_m3": out["tank_volume_m3"]})
        if on_progress and (index % step == 0 or index == total):
            on_progress(index, total)
    return {"kind": request.kind, "count": len(points), "points": points}
