"""JSON-level entry points of the survivability model (MODELS.md section 4; issue 4).

* :class:`SurvivabilityRequest` / :func:`check_survivability_request` /
  :func:`run_survivability` -- ``demisurv survivability``;
* :data:`BleRequest` / :func:`critical_diameter` -- ``demisurv ble``;
* the optimiser's fast entry (issue 5)::

      scenario = tank_scenario(side_m, wall_material, wall_thickness_m, altitude_km,
                               inclination_deg, environment=None, formulation="poisson")
      result = tank_design_pnp(scenario, n_tanks, shape, radius_m, thickness_m, material,
                               mission_years)          # -> {"pnp", "probability": [...], "feasible"}

  ``tank_scenario`` builds the panels of the cube of side L (single Al wall by default) and the
  flux elements once (cache it per scenario; ``builtin_environment`` is memoised on its
  arguments); ``tank_design_pnp`` places n identical tanks on the regular polygon of MODELS.md
  6.3 (x-y plane, first vertex on +x, polygon side 2 r_t K2 with K2 = 1.2, cylinder axes along
  z, cylinder length = 2 r_t) and returns PNP. A layout that does not fit is returned with
  ``feasible = False`` and ``pnp = None``, never evaluated.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from models.ballistic_limit import (
    critical_diameter_single_wall,
    critical_diameter_srl_double_wall,
    critical_diameter_srl_triple_wall,
)
from models.materials import Material
from models.survivability.environment import builtin_environment, user_environment
from models.survivability.geometry import Component, box_structure, components_overlap
from models.survivability.penetration import (
    ALPHA_MAX_DEG,
    Scenario,
    component_penetration,
    structure_penetration,
)
from services.platform.errors import InputError, register_union_tags

K2_POLYGON = 1.2  # MODELS.md 6.3


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


# ------------------------------------------------------------------------------------------
# demisurv ble


class _Plate(_Model):
    thickness_cm: float = Field(gt=0)
    density_g_cm3: float = Field(gt=0)


class _RearWall(_Plate):
    yield_strength_ksi: float = Field(gt=0)


class _SingleRearWall(_Plate):
    brinell_hardness: float = Field(gt=0)
    speed_of_sound_km_s: float = Field(gt=0)


class _BleCommon(_Model):
    velocity_km_s: float = Field(gt=0)
    impact_angle_deg: float = Field(ge=0, lt=90)
    projectile_density_g_cm3: float = Field(gt=0)


class TripleWallBle(_BleCommon):
    equation: Literal["srl_triple_wall"]
    outer_bumper: _Plate
    inner_bumper: _Plate
    rear_wall: _RearWall
    spacing_1_cm: float = Field(gt=0)
    spacing_2_cm: float = Field(gt=0)
    mli_areal_density_g_cm2: float = Field(default=0.0, ge=0)


class DoubleWallBle(_BleCommon):
    equation: Literal["srl_double_wall"]
    bumper: _Plate
    rear_wall: _RearWall
    spacing_cm: float = Field(gt=0)
    mli_areal_density_g_cm2: float = Field(default=0.0, ge=0)


class SingleWallBle(_BleCommon):
    equation: Literal["single_wall"]
    rear_wall: _SingleRearWall
    damage: Literal["perforation", "detached_spall", "incipient_spall"] = "perforation"


register_union_tags("srl_triple_wall", "srl_double_wall", "single_wall")
BleRequest = Annotated[Union[TripleWallBle, DoubleWallBle, SingleWallBle], Field(discriminator="equation")]


def critical_diameter(req) -> dict:
    """``{"critical_diameter_cm": d_c}`` of a validated BleRequest (one of the three models)."""
    if req.equation == "srl_triple_wall":
        d = critical_diameter_srl_triple_wall(
            req.velocity_km_s, req.impact_angle_deg, req.projectile_density_g_cm3,
            req.outer_bumper.thickness_cm, req.inner_bumper.thickness_cm, req.inner_bumper.density_g_cm3,
            req.rear_wall.thickness_cm, req.rear_wall.yield_strength_ksi, req.spacing_1_cm,
            req.spacing_2_cm, req.mli_areal_density_g_cm2)
    elif req.equation == "srl_double_wall":
        d = critical_diameter_srl_double_wall(
            req.velocity_km_s, req.impact_angle_deg, req.projectile_density_g_cm3,
            req.bumper.thickness_cm, req.bumper.density_g_cm3, req.rear_wall.thickness_cm,
            req.rear_wall.yield_strength_ksi, req.spacing_cm, req.mli_areal_density_g_cm2)
    else:
        d = critical_diameter_single_wall(
            req.velocity_km_s, req.impact_angle_deg, req.projectile_density_g_cm3,
            req.rear_wall.thickness_cm, req.rear_wall.density_g_cm3, req.rear_wall.brinell_hardness,
            req.rear_wall.speed_of_sound_km_s, req.damage)
    return {"critical_diameter_cm": float(d)}


# ------------------------------------------------------------------------------------------
# demisurv survivability


class WallSpec(_Model):
    type: Literal["single", "honeycomb"] = "single"
    material: str = "Al-6061-T6"
    thickness_mm: float = Field(default=3.0, gt=0, description="single wall, or each face sheet")
    core_depth_mm: float = Field(default=0.0, ge=0, description="honeycomb core depth")


class StructureSpec(_Model):
    shape: Literal["cube", "box"] = "cube"
    side_m: float | None = Field(default=None, gt=0)
    size_m: tuple[float, float, float] | None = None
    wall: WallSpec = WallSpec()


class ComponentSpec(_Model):
    id: str | None = None
    name: str = ""
    shape: Literal["sphere", "cylinder", "box"]
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float | None = Field(default=None, gt=0)
    length_m: float | None = Field(default=None, gt=0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    size_m: tuple[float, float, float] | None = None
    material: str
    thickness_mm: float = Field(gt=0)


class OrbitSpec(_Model):
    altitude_km: float = Field(gt=100, le=2000)
    inclination_deg: float = Field(ge=0, le=180)


class UserElement(_Model):
    population: str
    azimuth_deg: float
    elevation_deg: float = Field(ge=-90, le=90)
    speed_km_s: float = Field(gt=0)
    flux_m2_yr: float = Field(ge=0)
    diameter_mm: float = Field(default=0.0, ge=0)
    density_g_cm3: float | None = Field(default=None, gt=0)


class UserCurve(_Model):
    diameter_mm: list[float]
    flux_m2_yr: list[float]


class InclinationDistribution(_Model):
    inclination_deg: list[float]
    weight: list[float]


class EnvironmentSpec(_Model):
    model: Literal["builtin", "user"] = "builtin"
    debris: bool = True
    meteoroids: bool = True
    year: float | None = Field(default=None, ge=1988, le=2100)
    solar_flux_sfu: float | None = Field(default=None, gt=0)
    debris_inclination_distribution: InclinationDistribution | None = None
    n_azimuth_debris: int = Field(default=36, ge=4, le=360)
    n_azimuth_meteoroid: int = Field(default=8, ge=4, le=72)
    n_elevation_meteoroid: int = Field(default=6, ge=2, le=36)
    n_speed_meteoroid: int = Field(default=3, ge=1, le=20)
    elements: list[UserElement] | None = None
    cumulative_flux: dict[str, UserCurve] | None = None


class OptionsSpec(_Model):
    formulation: Literal["poisson", "trisolini2018"] = "poisson"
    d_p_max_mm: float = Field(default=10.0, gt=0)
    alpha_max_deg: float = Field(default=ALPHA_MAX_DEG, gt=0, lt=90)
    cf_ball_method: Literal["circle", "polygon"] = "polygon"
    include_elements: bool = False


class SurvivabilityRequest(_Model):
    structure: StructureSpec
    components: list[ComponentSpec] = []
    orbit: OrbitSpec
    mission_years: float = Field(gt=0, le=100)
    environment: EnvironmentSpec = EnvironmentSpec()
    options: OptionsSpec = OptionsSpec()


def _structure_size(req: SurvivabilityRequest) -> np.ndarray:
    st = req.structure
    if st.shape == "cube":
        if st.side_m is None:
            raise InputError("a cube needs side_m", loc=("structure", "side_m"))
        return np.full(3, st.side_m)
    if st.size_m is None:
        raise InputError("a box needs size_m", loc=("structure", "size_m"))
    return np.asarray(st.size_m, dtype=float)


def _material(materials, name, loc) -> Material:
    if name not in materials:
        raise InputError(f"unknown material {name!r}", loc=loc)
    return materials[name]


def _components(req: SurvivabilityRequest, materials) -> list[Component]:
    out = []
    for k, c in enumerate(req.components):
        loc = ("components", k)
        mat = _material(materials, c.material, loc + ("material",))
        if c.shape in ("sphere", "cylinder") and c.radius_m is None:
            raise InputError(f"a {c.shape} needs radius_m", loc=loc + ("radius_m",))
        if c.shape == "cylinder" and c.length_m is None:
            raise InputError("a cylinder needs length_m", loc=loc + ("length_m",))
        if c.shape == "box" and c.size_m is None:
            raise InputError("a box needs size_m", loc=loc + ("size_m",))
        if c.shape == "cylinder" and np.linalg.norm(c.axis) == 0:
            raise InputError("axis must not be zero", loc=loc + ("axis",))
        out.append(Component(c.id or str(k), c.name or f"component {k}", c.shape, c.position_m, mat,
                             c.thickness_mm / 1e3, radius_m=c.radius_m or 0.0, length_m=c.length_m or 0.0,
                             axis=c.axis if c.shape == "cylinder" else None, size_m=c.size_m))
    return out


def check_survivability_request(req: SurvivabilityRequest, materials: dict[str, Material]) -> None:
    """Semantic checks; raises InputError naming the field."""
    size = _structure_size(req)
    wall = req.structure.wall
    wall_mat = _material(materials, wall.material, ("structure", "wall", "material"))
    if wall.type == "single" and wall_mat.brinell_hardness is None:
        raise InputError(f"material {wall.material!r} has no Brinell hardness, needed by the single-wall equation",
                         loc=("structure", "wall", "material"))
    if wall.type == "honeycomb" and wall.core_depth_mm <= 0:
        raise InputError("a honeycomb wall needs core_depth_mm > 0", loc=("structure", "wall", "core_depth_mm"))
    comps = _components(req, materials)
    depth = (wall.thickness_mm * (2 if wall.type == "honeycomb" else 1) + wall.core_depth_mm) / 1e3
    for k, c in enumerate(comps):
        for axis in range(3):
            n = np.eye(3)[axis]
            if abs(float(c.centre @ n)) + c.extent_along(n) > size[axis] / 2 - depth + 1e-12:
                raise InputError("component lies outside the structure (behind the wall)",
                                 loc=("components", k, "position_m"))
    ids = [c.id for c in comps]
    for k, c in enumerate(comps):
        if ids.count(c.id) > 1:
            raise InputError(f"duplicate component id {c.id!r}", loc=("components", k, "id"))
        for kk in range(k):
            if components_overlap(c, comps[kk]):
                raise InputError(f"component overlaps components[{kk}]", loc=("components", k, "position_m"))
    env = req.environment
    if env.model == "user":
        if not env.elements:
            raise InputError("a user environment needs elements", loc=("environment", "elements"))
        if not env.cumulative_flux:
            raise InputError("a user environment needs cumulative_flux", loc=("environment", "cumulative_flux"))
        for i, e in enumerate(env.elements):
            if e.population not in env.cumulative_flux:
                raise InputError(f"population {e.population!r} has no cumulative flux curve",
                                 loc=("environment", "elements", i, "population"))
        for name, curve in env.cumulative_flux.items():
            d, f = np.asarray(curve.diameter_mm), np.asarray(curve.flux_m2_yr)
            if d.size < 2 or d.size != f.size or np.any(np.diff(d) <= 0) or np.any(d <= 0) \
                    or np.any(np.diff(f) > 0) or np.any(f < 0):
                raise InputError("needs >= 2 points, diameters increasing and positive, flux non-increasing",
                                 loc=("environment", "cumulative_flux", name))


@lru_cache(maxsize=32)
def _cached_builtin(altitude_km, inclination_deg, year, solar, n_az_d, n_az_m, n_el_m, n_v_m, debris,
                    meteoroids, inc_key):
    dist = None if inc_key is None else {"inclination_deg": list(inc_key[0]), "weight": list(inc_key[1])}
    return builtin_environment(altitude_km, inclination_deg, year=year, solar_flux_sfu=solar,
                               n_azimuth_debris=n_az_d, n_azimuth_meteoroid=n_az_m,
                               n_elevation_meteoroid=n_el_m, n_speed_meteoroid=n_v_m, debris=debris,
                               meteoroids=meteoroids, debris_inclination_distribution=dist)


def build_environment(req: SurvivabilityRequest):
    env = req.environment
    if env.model == "user":
        return user_environment([e.model_dump(exclude_none=True) for e in env.elements],
                                {k: v.model_dump() for k, v in env.cumulative_flux.items()})
    inc = env.debris_inclination_distribution
    inc_key = None if inc is None else (tuple(inc.inclination_deg), tuple(inc.weight))
    return _cached_builtin(req.orbit.altitude_km, req.orbit.inclination_deg, env.year, env.solar_flux_sfu,
                           env.n_azimuth_debris, env.n_azimuth_meteoroid, env.n_elevation_meteoroid,
                           env.n_speed_meteoroid, env.debris, env.meteoroids, inc_key)


def run_survivability(req: SurvivabilityRequest, materials: dict[str, Material]) -> dict:
    """The issue-4 output: components' P_p with debris/meteoroid split, the structure's P_p,
    PNP and the environment totals; plus per-face structure risk and (option) the elements."""
    check_survivability_request(req, materials)
    size = _structure_size(req)
    wall = req.structure.wall
    panels = box_structure(size, materials[wall.material], wall.thickness_mm / 1e3, wall.type,
                           wall.core_depth_mm / 1e3)
    env = build_environment(req)
    opts = req.options
    scenario = Scenario(panels, env, d_p_max_m=opts.d_p_max_mm / 1e3, alpha_max_deg=opts.alpha_max_deg,
                        cf_ball_method=opts.cf_ball_method)
    comps = _components(req, materials)
    structure = structure_penetration(scenario, req.mission_years)
    result = component_penetration(scenario, comps, req.mission_years, opts.formulation)
    pops = list(env.populations)

    def share(row, name):
        return float(row[pops.index(name)]) if name in pops else 0.0

    summary = env.summary()
    out = {
        "components": [{"id": c.id, "name": c.name, "penetration_probability": float(p),
                        "debris": share(result["by_population"][k], "debris"),
                        "meteoroid": share(result["by_population"][k], "meteoroid")}
                       for k, (c, p) in enumerate(zip(comps, result["probability"]))],
        "structure_penetration_probability": structure["probability"],
        "probability_of_no_penetration": result["pnp"],
        "environment": {k: summary[k] for k in ("total_flux_m2_yr", "flux_above_1mm_m2_yr", "flux_above_1cm_m2_yr")},
        "structure": {"debris": structure["by_population"].get("debris", 0.0),
                      "meteoroid": structure["by_population"].get("meteoroid", 0.0),
                      "faces": [{"face": p.name, "penetration_probability": float(pp), "impacts": float(ni)}
                                for p, pp, ni in zip(panels, structure["per_face"], structure["impacts_per_face"])]},
        "formulation": opts.formulation,
        "n_flux_elements": env.n,
        "environment_by_population": summary["by_population"],
    }
    if opts.include_elements:
        az, el = env.source_azimuth_elevation_deg()
        out["flux_elements"] = [{"population": pops[p], "azimuth_deg": float(a), "elevation_deg": float(e),
                                 "speed_km_s": float(s / 1e3), "flux_m2_yr": float(f)}
                                for p, a, e, s, f in zip(env.population, az, el, env.speed_m_s, env.flux_m2_yr)]
    return out


# ------------------------------------------------------------------------------------------
# fast entry for the optimiser (issue 5)


def tank_scenario(side_m: float, wall_material: Material, wall_thickness_m: float = 0.003,
                  altitude_km: float = 800.0, inclination_deg: float = 98.0, environment=None,
                  d_p_max_m: float = 0.010) -> Scenario:
    """Panels of the cube and flux elements, built once per scenario (MODELS.md 6.1)."""
    if environment is None:
        environment = _cached_builtin(altitude_km, inclination_deg, None, None, 36, 8, 6, 3, True, True, None)
    return Scenario(box_structure([side_m] * 3, wall_material, wall_thickness_m), environment, d_p_max_m=d_p_max_m)


def tank_positions(n_tanks: int, radius_m: float, k2: float = K2_POLYGON) -> np.ndarray:
    """Tank centres on the regular n-gon of side 2 r_t K2 in the x-y plane, first vertex on +x."""
    side = 2 * radius_m * k2
    if n_tanks == 1:
        return np.zeros((1, 3))
    circum = side / 2 if n_tanks == 2 else side / (2 * math.sin(math.pi / n_tanks))
    ang = 2 * math.pi * np.arange(n_tanks) / n_tanks
    return np.c_[circum * np.cos(ang), circum * np.sin(ang), np.zeros(n_tanks)]


def tank_design_pnp(scenario: Scenario, n_tanks: int, shape: str, radius_m: float, thickness_m: float,
                    material: Material, mission_years: float, formulation: str = "poisson") -> dict:
    """PNP of n identical tanks (outer radius r_t) placed as in MODELS.md 6.3."""
    pos = tank_positions(n_tanks, radius_m)
    length = 2 * radius_m if shape == "cylinder" else 0.0
    comps = [Component(str(k), f"tank {k}", shape, p, material, thickness_m, radius_m=radius_m,
                       length_m=length, axis=(0, 0, 1) if shape == "cylinder" else None)
             for k, p in enumerate(pos)]
    half = scenario.panels[0].offset_m - scenario.panels[0].thickness_m
    for c in comps:
        for axis in range(3):
            n = np.eye(3)[axis]
            if abs(float(c.centre @ n)) + c.extent_along(n) > half:
                return {"feasible": False, "pnp": None, "probability": None}
    res = component_penetration(scenario, comps, mission_years, formulation)
    return {"feasible": True, "pnp": res["pnp"], "probability": [float(p) for p in res["probability"]],
            "by_population": res["by_population"].tolist()}
