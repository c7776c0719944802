"""The tank design problem of MODELS.md section 6 (issue 5): scenario, variables, evaluation.

This module is the *problem* in the pymoo sense (../shared/STYLE.md): it knows the variables,
how to decode genes, how to size and place a design, how to evaluate it and how feasible it is.
It knows nothing about the optimiser (DEAP NSGA-II step) nor about the evaluator (Celery tasks,
process pools); every function is pure given its arguments and the per-process caches below.

Scenario (:class:`Scenario`, pydantic, ``extra="forbid"``, every field defaulted as MODELS.md 6)::

    {"spacecraft": {"mass_kg": 2000, "density_kg_m3": 100,
                    "wall": {"material": "Al-6061-T6", "thickness_mm": 3, "type": "single"}},
     "orbit": {"altitude_km": 800, "inclination_deg": 98},
     "mission": {"lifetime_years": 10, ...every constant of services.mission.MissionConstants},
     "design_space": {"materials": ["Al-6061-T6", "Ti-6Al-4V", "A316"],
                      "tanks": {"min": 1, "max": 3}, "thickness_mm": {"min": 0.5, "max": 5},
                      "shapes": ["sphere", "cylinder"]},
     "optimiser": {"population": 80, "generations": 60, "crossover_probability": 0.9,
                   "mutation_probability": 0.05, "seed": 1, "eta_crossover": 20,
                   "eta_mutation": 20},
     "reentry": {"initial_state": {MODELS.md 3.2 defaults, services.reentry.InitialStateIn},
                 "breakup_altitude_km": 78},
     "environment": {services.survivability.EnvironmentSpec: "model": "builtin", ...},
     "placement": {"plane": "xy", "k2": 1.2},
     "sizing": {"safety_factor": 1.5},
     "constraints": {"min_pressure_mpa": null, "max_mass_ratio": null,
                     "max_impact_energy_j": null},
     "survivability": {"formulation": "poisson", "d_p_max_mm": 10, "alpha_max_deg": 63.15,
                       "cf_ball_method": "circle"},
     "objectives": {"lmf_resolution": 0.001, "pnp_resolution": 0}}

``objectives`` (:class:`ObjectivesSpec`): the grid on which LMF and PNP are compared when
designs are ranked (LMF on the 1e-3 of the demise model's convergence by default); the reported
values are exact.

Field rules enforced by pydantic (error on the field): a range with ``min > max``; the thickness
range must also be non-empty (``min < max``: DEAP's bounded polynomial mutation divides by the
range); ``population`` >= 4 **and a multiple of 4** (DEAP's ``selTournamentDCD(pop, len(pop))``
raises otherwise); ``generations`` >= 1; ``tanks.max`` <= 6; thickness > 0; materials and shapes
non-empty and unique; ``placement.k2`` >= 1 (adjacent tanks never overlap). Rules needing the
material table or the sizing are in :func:`check_scenario` (raises ``InputError`` naming the
field): unknown material (``design_space.materials[i]``, ``spacecraft.wall.material``), a wall
material without Brinell hardness (single-wall BLE), a wall thicker than half the cube, a
break-up altitude not below the initial altitude, a user environment without its curves
(``environment.*``), and a design space in which **no** tank count and shape fits inside the
structure even at the minimum thickness (``design_space.tanks``).

The optimiser block is only carried (the optimiser consumes it). The ``optimiser`` and
``design_space`` blocks do not change the evaluation of a given design and are left out of
:func:`scenario_key` (the design cache key).

Variables and genes (MODELS.md 6.2, 6.5): ``[material index, number of tanks, thickness_mm,
shape index]``; integer genes are real-coded with bounds widened by 0.5 on each side
(:func:`gene_space`) and decoded by rounding half up, then clamped (:func:`decode`). A
:class:`Design` is canonical: thickness rounded to 1e-9 mm, so that equal keys mean equal
evaluations (bit-for-bit reproducibility whatever the cache hits).

Sizing and placement (MODELS.md 5, 6.1, 6.3; :func:`tank_sizing`):

* cube side ``L = (m_s / rho_s)^(1/3)``; the mission budget's mean cross-section is the cube's
  face area ``S = L^2`` (the same choice as the mission-sizing sweep); tank volume v_p and
  propellant mass m_f from ``models.mission.mission_budget``;
* outer radius of each of n tanks: sphere ``((3/(4 pi)) v_p/n)^(1/3) + t``, cylinder
  ``((1/(2 pi)) v_p/n)^(1/3) + t`` (inner height = inner diameter, outer length 2 r_t);
* centres on the regular n-gon of side ``2 r_t K2`` in the placement plane, centred on the
  spacecraft centre, first vertex on the plane's first axis (``xy``: +x, ``yz``: +y, ``zx``: +z),
  cylinder axes along the plane's normal; n = 1 at the centre, n = 2 a segment of length l;
* fit: every tank's support extent along each body axis within ``L/2 - t_wall`` (the inside of
  the wall, as in ``services.survivability.tank_design_pnp``). A design that does not fit is
  infeasible: its halves return ``{"feasible": False}`` without running any model.

PNP is MODELS.md 4.5's ``1 - sum_k P_p,k`` as ``models.survivability.penetration`` returns it:
with several thin tanks the sum can exceed 1 and PNP is then negative (e.g. three 0.5 mm Al
spheres in the reference scenario: -1.07). It is kept unclipped (clipping would flatten the
objective); it still orders designs correctly.

Derived metrics (MODELS.md 6.4): one tank's mass from its geometry (models.demise.geometry,
the same formulas as the demise model); ``tank_mass_kg`` is the assembly (n tanks);
``mass_ratio = tank_mass_kg / propellant_mass_kg``; maximum storage pressure
``p = sigma_u t / (r_i SF)`` (cylinder, hoop stress) or ``2 sigma_u t / (r_i SF)`` (sphere),
``r_i = r_t - t``, sigma_u the material's ultimate strength, SF = 1.5 by default
(``sizing.safety_factor``). ``impact_energy_j`` is each surviving tank's ground impact energy
(the tanks are identical; 0 when demised); ``casualty_area_m2`` is the total over the n tanks
(those with impact energy >= 15 J).

Evaluation, split for the two queues (each half needs only the context, never the other's
output; JSON-able dicts)::

    ctx = problem_context(scenario, materials)        # cached per process, lazy per half
    d = evaluate_demise(ctx, design)                  # one fragment trajectory, ~1 ms
    s = evaluate_survivability(ctx, design)           # PNP of the n tanks
    r = combine(ctx, design, d, s)                    # the record below
    r == evaluate_design(scenario, materials, design)

``combine`` returns exactly the issue's ``demisurv evaluate`` fields ``feasible,
liquid_mass_fraction, probability_of_no_penetration, tank_mass_kg, propellant_mass_kg,
mass_ratio, max_pressure_mpa, impact_energy_j, casualty_area_m2``, the variables ``material,
tanks, thickness_mm, shape``, ``objectives = [LMF, PNP]`` (both maximised) and
``constraint_violation`` (>= 0). ``feasible`` is ``constraint_violation == 0``: the layout fits
and every configured constraint holds. The violation is the sum of dimensionless relative
violations, so constrained domination (feasible first, then smaller violation) ranks designs:

* layout: ``max(extent - L/2 + t_wall) / (L/2 - t_wall)`` over tanks and axes (> 0 when it does
  not fit; such a design has LMF, PNP, impact energy and casualty area ``None`` and
  ``objectives = [0, 0]``, the worst values, which the optimiser must not rank by);
* ``min_pressure_mpa``: ``max(0, 1 - p_max / p_min)``;
* ``max_mass_ratio``: ``max(0, ratio / ratio_max - 1)``;
* ``max_impact_energy_j``: ``max(0, E / E_max - 1)`` (only for designs that fit; pressure and
  mass ratio are geometry and count for every design).

Also: :func:`design_space` (the exhaustive sweep of MODELS.md 7), :func:`parse_design` /
:func:`check_design` (the CLI's ``--design``), :data:`TYPICAL_MASS_RATIO` and
:data:`TYPICAL_PRESSURE_MPA` (the "typical ranges" of MODELS.md 6.4, for plots).
"""

from __future__ import annotations

import hashlib
import json
import math
import threading
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from models.demise import coefficients as C
from models.demise.geometry import hollow_cylinder_mass, hollow_sphere_mass
from models.demise.objects import InitialState, Options
from models.demise.tanks import cached_parent_phase, tank_design_demise, tank_outer_radius
from models.materials import Material, material_table
from models.mission import MissionBudget, cube_side_m, mission_budget
from models.survivability.geometry import Component as SurvComponent
from models.survivability.geometry import box_structure
from models.survivability.penetration import ALPHA_MAX_DEG, D_P_MAX_M
from models.survivability.penetration import Scenario as SurvScenario
from models.survivability.penetration import component_penetration
from services.platform.errors import InputError
from services.analyses.mission import MAX_ALTITUDE_KM, MIN_ALTITUDE_KM, MissionConstants
from services.analyses.reentry import InitialStateIn
from services.analyses.survivability import (
    EnvironmentSpec,
    OrbitSpec,
    StructureSpec,
    SurvivabilityRequest,
    WallSpec,
    build_environment,
    check_survivability_request,
)

#: Bump when the evaluation of a design changes (model or formula): part of scenario_key, so
#: cached designs of an older problem are not reused.
PROBLEM_VERSION = 2  # 2: the design cache stores the halves' scores

#: MODELS.md 6.4: safety factor on the ultimate strength in the storage-pressure formulas.
SAFETY_FACTOR = 1.5
#: MODELS.md 6.3: polygon side l = 2 r_t K2.
K2_POLYGON = 1.2
#: MODELS.md 6.2: at most 6 tanks.
MAX_TANKS = 6
#: MODELS.md 6.4 "typical" ranges (for highlighting in plots; not constraints).
TYPICAL_MASS_RATIO = (0.10, 0.20)  # tank mass / propellant mass; up to 0.5 for high pressure
TYPICAL_PRESSURE_MPA = (2.0, 4.0)  # typical storage pressure

SHAPES = ("sphere", "cylinder")
DEFAULT_MATERIALS = ("Al-6061-T6", "Ti-6Al-4V", "A316")
#: Decoded thickness is rounded to this many decimals of a millimetre (1e-9 mm).
THICKNESS_DECIMALS = 9

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Probability = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


# ------------------------------------------------------------------------------------------
# scenario


class TankWall(_Model):
    """The spacecraft's external wall (MODELS.md 6.1). Only a single wall: the demise model's
    fast tank entry builds single-wall panels (``wall_panels``)."""

    material: str = "Al-6061-T6"
    thickness_mm: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)] = 3.0
    type: Literal["single"] = "single"


class SpacecraftSpec(_Model):
    mass_kg: Annotated[float, Field(gt=0, le=1e5, allow_inf_nan=False)] = 2000.0
    density_kg_m3: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)] = 100.0
    wall: TankWall = TankWall()

    @property
    def side_m(self) -> float:
        return cube_side_m(self.mass_kg, self.density_kg_m3)


class TankOrbit(_Model):
    """Circular SSO (the mission-sizing model's altitude validity range)."""

    altitude_km: Annotated[float, Field(ge=MIN_ALTITUDE_KM, le=MAX_ALTITUDE_KM,
                                        allow_inf_nan=False)] = 800.0
    inclination_deg: Annotated[float, Field(ge=0, le=180, allow_inf_nan=False)] = 98.0


class MissionSpec(MissionConstants):
    """Mission lifetime plus every mission-sizing constant of MODELS.md 5 (defaulted)."""

    lifetime_years: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)] = 10.0


class IntRange(_Model):
    min: Annotated[int, Field(ge=1, le=MAX_TANKS)] = 1
    max: Annotated[int, Field(ge=1, le=MAX_TANKS)] = 3

    @model_validator(mode="after")
    def _ordered(self):
        if self.min > self.max:
            raise ValueError(f"min ({self.min}) must not exceed max ({self.max})")
        return self


class ThicknessRange(_Model):
    min: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)] = 0.5
    max: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)] = 5.0

    @model_validator(mode="after")
    def _ordered(self):
        if self.min > self.max:
            raise ValueError(f"min ({self.min}) must not exceed max ({self.max})")
        if self.min == self.max:
            raise ValueError("min must be smaller than max (a real variable needs a range)")
        return self


def _unique(values: list) -> list:
    if len(set(values)) != len(values):
        raise ValueError("values must be unique")
    return values


class DesignSpaceSpec(_Model):
    materials: Annotated[list[str], Field(min_length=1)] = list(DEFAULT_MATERIALS)
    tanks: IntRange = IntRange()
    thickness_mm: ThicknessRange = ThicknessRange()
    shapes: Annotated[list[Literal["sphere", "cylinder"]], Field(min_length=1)] = list(SHAPES)

    _u = field_validator("materials", "shapes")(_unique)


class OptimiserSpec(_Model):
    """NSGA-II settings (MODELS.md 6.5 reference defaults); carried, consumed by the optimiser."""

    population: Annotated[int, Field(ge=4, le=10_000)] = 80
    generations: Annotated[int, Field(ge=1, le=10_000)] = 60
    crossover_probability: Probability = 0.9
    mutation_probability: Probability = 0.05
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 1
    eta_crossover: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 20.0
    eta_mutation: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 20.0

    @field_validator("population")
    @classmethod
    def _multiple_of_four(cls, value: int) -> int:
        if value % 4:
            raise ValueError("population must be a multiple of 4 (DEAP selTournamentDCD "
                             "selects len(population) individuals four at a time)")
        return value


class ReentrySpec(_Model):
    initial_state: InitialStateIn = InitialStateIn()
    breakup_altitude_km: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 78.0


class PlacementSpec(_Model):
    plane: Literal["xy", "yz", "zx"] = "xy"
    k2: Annotated[float, Field(ge=1, le=10, allow_inf_nan=False)] = K2_POLYGON


class SizingSpec(_Model):
    safety_factor: Annotated[float, Field(gt=0, le=20, allow_inf_nan=False)] = SAFETY_FACTOR


class ConstraintsSpec(_Model):
    """Optional constraints (MODELS.md 6.4), none by default (the reference problem)."""

    min_pressure_mpa: Positive | None = None
    max_mass_ratio: Positive | None = None
    max_impact_energy_j: Positive | None = None


class SurvivabilityOptions(_Model):
    formulation: Literal["poisson", "trisolini2018"] = "poisson"
    d_p_max_mm: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = D_P_MAX_M * 1e3
    alpha_max_deg: Annotated[float, Field(gt=0, lt=90)] = ALPHA_MAX_DEG
    cf_ball_method: Literal["circle", "polygon"] = "circle"


class ObjectivesSpec(_Model):
    """How finely the objectives are told apart when designs are ranked. The demise model's
    LMF is converged to 1e-3 (MODELS.md 3.9: halving the tolerances changes it by less), so by
    default LMF values are compared on a 1e-3 grid: tanks that all melt to a remnant of a few
    grams otherwise "differ" by 1e-6 and crowd the front with designs a user would call equal
    (thinner walls, lower PNP, the same demise). The reported LMF and PNP stay exact; 0 turns
    the rounding off."""

    lmf_resolution: Annotated[float, Field(ge=0, le=0.1)] = 1e-3
    pnp_resolution: Annotated[float, Field(ge=0, le=0.1)] = 0.0


def ranked(value: float, resolution: float) -> float:
    """``value`` on the grid of ``resolution`` (the value itself when it is 0)."""
    return round(value / resolution) * resolution if resolution > 0 else value


class Scenario(_Model):
    """A tank design problem (MODELS.md 6.1); see the module docstring for the JSON."""

    spacecraft: SpacecraftSpec = SpacecraftSpec()
    orbit: TankOrbit = TankOrbit()
    mission: MissionSpec = MissionSpec()
    design_space: DesignSpaceSpec = DesignSpaceSpec()
    optimiser: OptimiserSpec = OptimiserSpec()
    reentry: ReentrySpec = ReentrySpec()
    environment: EnvironmentSpec = EnvironmentSpec()
    placement: PlacementSpec = PlacementSpec()
    sizing: SizingSpec = SizingSpec()
    constraints: ConstraintsSpec = ConstraintsSpec()
    survivability: SurvivabilityOptions = SurvivabilityOptions()
    objectives: ObjectivesSpec = ObjectivesSpec()


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _material_payload(scenario: Scenario, materials: Mapping[str, Material] | None) -> dict:
    if materials is None:
        return {}
    names = sorted({scenario.spacecraft.wall.material, *scenario.design_space.materials})
    out = {}
    for name in names:
        if name in materials:
            d = materials[name].to_dict()
            d.pop("source", None)
            out[name] = d
    return out


def scenario_key(scenario: Scenario, materials: Mapping[str, Material] | None = None) -> str:
    """sha256 of the canonical JSON of what changes a design's evaluation (the design cache
    key): every block except ``optimiser``, ``design_space`` and ``objectives``, plus :data:`PROBLEM_VERSION`
    and, when ``materials`` is given, the properties of the materials the scenario names (pass
    it when user materials may be redefined)."""
    payload = scenario.model_dump(mode="json", exclude={"optimiser", "design_space", "objectives"})
    payload["problem_version"] = PROBLEM_VERSION
    mats = _material_payload(scenario, materials)
    if mats:
        payload["materials"] = mats
    return hashlib.sha256(_canonical(payload).encode()).hexdigest()


# ------------------------------------------------------------------------------------------
# designs and genes


def _design_key(material: str, shape: str, tanks: int, thickness_mm: float) -> str:
    """:meth:`Design.key` of canonical values (read back by :meth:`Design.from_key`)."""
    return f"{material}|{shape}|{tanks}|{thickness_mm:.{THICKNESS_DECIMALS}f}"


@dataclass(frozen=True)
class Design:
    """One tank design: all tanks share material, shape and wall thickness (MODELS.md 6.3).
    Canonical on construction: ``tanks`` an int, ``thickness_mm`` rounded to 1e-9 mm."""

    material: str
    tanks: int
    thickness_mm: float
    shape: str

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {SHAPES}, not {self.shape!r}")
        tanks = int(self.tanks)
        if tanks != self.tanks or not 1 <= tanks <= MAX_TANKS:
            raise ValueError(f"tanks must be an integer in 1..{MAX_TANKS}")
        t = float(self.thickness_mm)
        if not (math.isfinite(t) and t > 0):
            raise ValueError("thickness_mm must be a positive number")
        object.__setattr__(self, "tanks", tanks)
        object.__setattr__(self, "thickness_mm", round(t, THICKNESS_DECIMALS) + 0.0)
        # formatted once: the orchestrator looks designs up by key several times per step
        object.__setattr__(self, "_key", _design_key(self.material, self.shape, tanks,
                                                     self.thickness_mm))

    @classmethod
    def _from_valid(cls, material: str, tanks: int, thickness_mm: float, shape: str) -> Design:
        """A design from values :func:`decode` has made valid (a known shape, an int tanks in
        range, a positive finite thickness): canonical as ``Design(...)``, without its checks,
        which cost the orchestrator half of its decoding time (80 designs per step)."""
        design = object.__new__(cls)
        thickness_mm = round(thickness_mm, THICKNESS_DECIMALS) + 0.0
        for name, value in (("material", material), ("tanks", tanks),
                            ("thickness_mm", thickness_mm), ("shape", shape),
                            ("_key", _design_key(material, shape, tanks, thickness_mm))):
            object.__setattr__(design, name, value)
        return design

    def key(self) -> str:
        return self._key

    @classmethod
    def from_key(cls, key: str) -> Design:
        """The design of a :meth:`key` (the thickness printed to the decimal it was rounded to
        reads back as the same float; a material name may itself hold ``|``)."""
        material, shape, tanks, thickness = key.rsplit("|", 3)
        return cls(material, int(tanks), float(thickness), shape)

    def to_dict(self) -> dict:
        # not dataclasses.asdict: it deep-copies, and the orchestrator calls this per design
        return {"material": self.material, "tanks": self.tanks,
                "thickness_mm": self.thickness_mm, "shape": self.shape}

    @classmethod
    def from_dict(cls, data: Mapping) -> Design:
        return parse_design(data)


class DesignIn(_Model):
    """A design as JSON (``demisurv evaluate --design``)."""

    material: str
    tanks: Annotated[int, Field(ge=1, le=MAX_TANKS)]
    thickness_mm: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)]
    shape: Literal["sphere", "cylinder"]


def parse_design(data: Mapping) -> Design:
    """Validate a design dict (pydantic ValidationError on a bad field)."""
    return Design(**DesignIn.model_validate(data).model_dump())


def check_design(design: Design, materials: Mapping[str, Material],
                 loc: tuple = ("design",)) -> None:
    """InputError naming ``design.material`` when the material is unknown. A design need not lie
    inside the scenario's design space to be evaluated."""
    if design.material not in materials:
        raise InputError(f"unknown material {design.material!r}", loc=loc + ("material",))


def gene_space(scenario: Scenario) -> tuple[list[float], list[float], list[bool]]:
    """(lower, upper, is_integer) of the genes [material index, tanks, thickness_mm, shape
    index]; integer genes' bounds widened by 0.5 on each side (MODELS.md 6.5)."""
    ds = scenario.design_space
    lower = [-0.5, ds.tanks.min - 0.5, float(ds.thickness_mm.min), -0.5]
    upper = [len(ds.materials) - 0.5, ds.tanks.max + 0.5, float(ds.thickness_mm.max),
             len(ds.shapes) - 0.5]
    return lower, upper, [True, True, False, True]


def decoder(scenario: Scenario) -> Callable[[Sequence[float]], Design]:
    """:func:`decode` for one scenario, its choices and bounds looked up once (the orchestrator
    decodes every generation's offspring)."""
    ds = scenario.design_space
    materials, shapes = tuple(ds.materials), tuple(ds.shapes)
    last_material, last_shape = len(materials) - 1, len(shapes) - 1
    tanks_min, tanks_max = ds.tanks.min, ds.tanks.max
    thickness_min, thickness_max = ds.thickness_mm.min, ds.thickness_mm.max
    floor, isfinite, make = math.floor, math.isfinite, Design._from_valid

    def decode_one(genes: Sequence[float]) -> Design:
        if len(genes) != 4:
            raise ValueError("a tank design has 4 genes: material, tanks, thickness_mm, shape")
        g0, g1, g2, g3 = float(genes[0]), float(genes[1]), float(genes[2]), float(genes[3])
        if not (isfinite(g0) and isfinite(g1) and isfinite(g2) and isfinite(g3)):
            raise ValueError(f"genes must be finite: {list(genes)}")
        # integer genes round half up (deterministic, symmetric), then clamp to their choices
        return make(materials[min(max(floor(g0 + 0.5), 0), last_material)],
                    min(max(floor(g1 + 0.5), tanks_min), tanks_max),
                    min(max(g2, thickness_min), thickness_max),
                    shapes[min(max(floor(g3 + 0.5), 0), last_shape)])

    return decode_one


def decode(scenario: Scenario, genes: Sequence[float]) -> Design:
    """The design of a gene vector: integer genes rounded (half up) and clamped to their
    choices, thickness clamped to its bounds (and rounded to 1e-9 mm by :class:`Design`)."""
    return decoder(scenario)(genes)


def encode(scenario: Scenario, design: Design) -> list[float]:
    """Genes decoding to ``design`` (the design must be in the design space)."""
    ds = scenario.design_space
    return [float(ds.materials.index(design.material)), float(design.tanks),
            float(design.thickness_mm), float(ds.shapes.index(design.shape))]


def design_space(scenario: Scenario, thickness_points: int) -> list[Design]:
    """Every material x shape x tank count, thickness on a uniform grid of ``thickness_points``
    from min to max inclusive (the exhaustive sweep of MODELS.md 7), in that nesting order."""
    if thickness_points < 2:
        raise ValueError("thickness_points must be at least 2")
    ds = scenario.design_space
    grid = np.linspace(ds.thickness_mm.min, ds.thickness_mm.max, thickness_points)
    return [Design(m, n, float(t), s) for m in ds.materials for s in ds.shapes
            for n in range(ds.tanks.min, ds.tanks.max + 1) for t in grid]


# ------------------------------------------------------------------------------------------
# context (built once per scenario and process)


@dataclass
class ProblemContext:
    """What every evaluation of a scenario shares. The survivability scenario (flux elements)
    and the demise parent phase are built lazily, so a worker of one queue never pays for the
    other half. Cached contexts are shared by scenarios that differ only in their optimiser
    block: do not read ``ctx.scenario.optimiser``."""

    scenario: Scenario
    materials: dict[str, Material]
    key: str  # scenario_key(scenario, materials)
    side_m: float  # cube side L (MODELS.md 6.1)
    inner_half_m: float  # L/2 - wall thickness: the room for the tanks along each axis
    cross_section_m2: float  # L^2, the mission budget's mean cross-section
    budget: MissionBudget
    initial: InitialState
    options: Options
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def tank_volume_m3(self) -> float:
        return self.budget.tank_volume_m3

    @property
    def propellant_mass_kg(self) -> float:
        return self.budget.propellant_mass_kg

    @property
    def wall_material(self) -> Material:
        return self.materials[self.scenario.spacecraft.wall.material]

    @cached_property
    def survivability_scenario(self) -> SurvScenario:
        """Cube panels and flux elements (as services.survivability.tank_scenario, with the
        scenario's environment and survivability options)."""
        sc = self.scenario
        env = build_environment(_survivability_request(sc))
        opts = sc.survivability
        panels = box_structure([self.side_m] * 3, self.wall_material,
                               sc.spacecraft.wall.thickness_mm / 1e3)
        return SurvScenario(panels, env, d_p_max_m=opts.d_p_max_mm / 1e3,
                            alpha_max_deg=opts.alpha_max_deg, cf_ball_method=opts.cf_ball_method)

    def demise_kwargs(self) -> dict:
        sc = self.scenario.spacecraft
        return dict(initial=self.initial, options=self.options, mean_density_kg_m3=sc.density_kg_m3,
                    wall_thickness_m=sc.wall.thickness_mm / 1e3, wall_material=sc.wall.material)

    @cached_property
    def harmless_energy_j(self) -> float:
        """The demise model's harm threshold (demise_coefficients.json, 15 J)."""
        sc = self.scenario.spacecraft
        _, dctx = cached_parent_phase(sc.mass_kg, sc.density_kg_m3, sc.wall.thickness_mm / 1e3,
                                      sc.wall.material, self.initial, self.options)
        return float(dctx.coef[C.KE_HARMLESS])


def _survivability_request(sc: Scenario) -> SurvivabilityRequest:
    wall = sc.spacecraft.wall
    return SurvivabilityRequest(
        structure=StructureSpec(shape="cube", side_m=sc.spacecraft.side_m,
                                wall=WallSpec(type="single", material=wall.material,
                                              thickness_mm=wall.thickness_mm)),
        orbit=OrbitSpec(altitude_km=sc.orbit.altitude_km, inclination_deg=sc.orbit.inclination_deg),
        mission_years=sc.mission.lifetime_years, environment=sc.environment)


def build_context(scenario: Scenario, materials: Mapping[str, Material] | None = None
                  ) -> ProblemContext:
    """An uncached :class:`ProblemContext` (use :func:`problem_context`)."""
    materials = dict(material_table() if materials is None else materials)
    side = scenario.spacecraft.side_m
    area = side * side
    m = scenario.mission
    budget = mission_budget(scenario.spacecraft.mass_kg, area, scenario.orbit.altitude_km,
                            m.lifetime_years, m.parameters())
    re = scenario.reentry
    options = Options(breakup_altitude_m=re.breakup_altitude_km * 1e3)
    return ProblemContext(scenario=scenario, materials=materials,
                          key=scenario_key(scenario, materials), side_m=side,
                          inner_half_m=side / 2 - scenario.spacecraft.wall.thickness_mm / 1e3,
                          cross_section_m2=area, budget=budget,
                          initial=re.initial_state.to_model(), options=options)


_CONTEXTS: OrderedDict[str, ProblemContext] = OrderedDict()
_CONTEXTS_LOCK = threading.Lock()
CONTEXT_CACHE_SIZE = 16


def problem_context(scenario: Scenario, materials: Mapping[str, Material] | None = None
                    ) -> ProblemContext:
    """The context of (scenario, materials), cached per process (LRU of
    :data:`CONTEXT_CACHE_SIZE`) by the canonical JSON of the whole scenario but the optimiser
    block, and the named materials' properties."""
    materials = material_table() if materials is None else materials
    payload = scenario.model_dump(mode="json", exclude={"optimiser"})
    payload["materials"] = _material_payload(scenario, materials)
    payload["material_names"] = sorted(materials)
    key = hashlib.sha256(_canonical(payload).encode()).hexdigest()
    with _CONTEXTS_LOCK:
        ctx = _CONTEXTS.get(key)
        if ctx is not None:
            _CONTEXTS.move_to_end(key)
            return ctx
    ctx = build_context(scenario, materials)
    with _CONTEXTS_LOCK:
        _CONTEXTS[key] = ctx
        while len(_CONTEXTS) > CONTEXT_CACHE_SIZE:
            _CONTEXTS.popitem(last=False)
    return ctx


# ------------------------------------------------------------------------------------------
# sizing and placement

_PLANES = {"xy": (0, 1, 2), "yz": (1, 2, 0), "zx": (2, 0, 1)}  # (first axis, second, normal)


def tank_positions(n_tanks: int, outer_radius_m: float, plane: str = "xy",
                   k2: float = K2_POLYGON) -> np.ndarray:
    """(n, 3) tank centres on the regular n-gon of side l = 2 r_t K2 (MODELS.md 6.3), centred
    on the spacecraft centre, first vertex on the plane's first axis; n = 1: the centre;
    n = 2: a segment of length l."""
    first, second, _ = _PLANES[plane]
    side = 2.0 * outer_radius_m * k2
    out = np.zeros((n_tanks, 3))
    if n_tanks == 1:
        return out
    circum = side / 2.0 if n_tanks == 2 else side / (2.0 * math.sin(math.pi / n_tanks))
    ang = 2.0 * math.pi * np.arange(n_tanks) / n_tanks
    out[:, first] = circum * np.cos(ang)
    out[:, second] = circum * np.sin(ang)
    return out


def max_storage_pressure_mpa(shape: str, ultimate_strength_mpa: float, thickness_m: float,
                             inner_radius_m: float, safety_factor: float = SAFETY_FACTOR) -> float:
    """MODELS.md 6.4: cylinder (hoop stress) p = sigma_u t / (r_i SF); sphere
    p = 2 sigma_u t / (r_i SF). Pressure in the unit of the strength (MPa)."""
    factor = 2.0 if shape == "sphere" else 1.0
    return factor * ultimate_strength_mpa * thickness_m / (inner_radius_m * safety_factor)


def one_tank_mass_kg(shape: str, outer_radius_m: float, thickness_m: float,
                     density_kg_m3: float) -> float:
    """Empty tank mass from its geometry (MODELS.md 3.8, models.demise.geometry)."""
    if shape == "sphere":
        return hollow_sphere_mass(outer_radius_m, thickness_m, density_kg_m3)
    return hollow_cylinder_mass(outer_radius_m, thickness_m, density_kg_m3)


@dataclass(frozen=True)
class TankSizing:
    outer_radius_m: float
    inner_radius_m: float
    thickness_m: float
    length_m: float  # cylinder outer length 2 r_t; 0 for a sphere
    one_tank_mass_kg: float
    tank_mass_kg: float  # the assembly, n tanks
    mass_ratio: float  # tank_mass_kg / propellant_mass_kg
    max_pressure_mpa: float
    positions_m: tuple[tuple[float, float, float], ...]
    axis: tuple[float, float, float] | None  # cylinder axis (the plane's normal)
    layout_violation: float  # 0 when it fits, else the relative protrusion (> 0)

    @property
    def fits(self) -> bool:
        return self.layout_violation == 0.0


def _layout_violation(positions: np.ndarray, radius_m: float, inner_half_m: float) -> float:
    # spheres, and cylinders of length 2 r_t with their axis along a body axis, both reach
    # r_t from their centre along every body axis
    worst = float(np.max(np.abs(positions))) + radius_m
    return 0.0 if worst <= inner_half_m else (worst - inner_half_m) / inner_half_m


def tank_sizing(ctx: ProblemContext, design: Design) -> TankSizing:
    """Sizing, placement, fit and the geometric derived metrics of a design (no model run)."""
    sc = ctx.scenario
    material = _design_material(ctx, design)
    t = design.thickness_mm / 1e3
    r_o = tank_outer_radius(ctx.tank_volume_m3, design.tanks, t, design.shape)
    r_i = r_o - t
    one = one_tank_mass_kg(design.shape, r_o, t, material.density_kg_m3)
    total = design.tanks * one
    pos = tank_positions(design.tanks, r_o, sc.placement.plane, sc.placement.k2)
    axis = None
    if design.shape == "cylinder":
        a = [0.0, 0.0, 0.0]
        a[_PLANES[sc.placement.plane][2]] = 1.0
        axis = tuple(a)
    return TankSizing(outer_radius_m=r_o, inner_radius_m=r_i, thickness_m=t,
                      length_m=2.0 * r_o if design.shape == "cylinder" else 0.0,
                      one_tank_mass_kg=one, tank_mass_kg=total,
                      mass_ratio=total / ctx.propellant_mass_kg,
                      max_pressure_mpa=max_storage_pressure_mpa(
                          design.shape, material.ultimate_strength_mpa, t, r_i,
                          sc.sizing.safety_factor),
                      positions_m=tuple(tuple(float(x) for x in p) for p in pos), axis=axis,
                      layout_violation=_layout_violation(pos, r_o, ctx.inner_half_m))


def _design_material(ctx: ProblemContext, design: Design) -> Material:
    try:
        return ctx.materials[design.material]
    except KeyError:
        raise InputError(f"unknown material {design.material!r}",
                         loc=("design", "material")) from None


# ------------------------------------------------------------------------------------------
# scenario checks


def check_scenario(scenario: Scenario, materials: Mapping[str, Material] | None = None) -> None:
    """Semantic checks a schema cannot express; raises InputError naming every bad field."""
    materials = material_table() if materials is None else materials
    errors: list[tuple[tuple, str]] = []
    for i, name in enumerate(scenario.design_space.materials):
        if name not in materials:
            errors.append((("design_space", "materials", i), f"unknown material {name!r}"))
    wall = scenario.spacecraft.wall
    wall_ok = True
    if wall.material not in materials:
        errors.append((("spacecraft", "wall", "material"), f"unknown material {wall.material!r}"))
        wall_ok = False
    elif materials[wall.material].brinell_hardness is None:
        errors.append((("spacecraft", "wall", "material"),
                       f"material {wall.material!r} has no Brinell hardness, needed by the "
                       "single-wall ballistic limit equation"))
        wall_ok = False
    side = scenario.spacecraft.side_m
    if 2 * wall.thickness_mm / 1e3 >= side:
        errors.append((("spacecraft", "wall", "thickness_mm"),
                       f"the wall ({wall.thickness_mm} mm) leaves no room inside a cube of "
                       f"side {side:.3f} m"))
        wall_ok = False
    re = scenario.reentry
    if re.breakup_altitude_km >= re.initial_state.altitude_km:
        errors.append((("reentry", "breakup_altitude_km"),
                       "the break-up altitude must be below the initial altitude"))
    if wall_ok:
        try:
            check_survivability_request(_survivability_request(scenario), materials)
        except InputError as exc:
            for loc, msg in exc.errors:
                if loc[:1] == ("structure",):
                    loc = ("spacecraft",) + loc[1:]
                errors.append((loc, msg))
        errors.extend(_fit_errors(scenario))
    if errors:
        raise InputError(errors)


def _fit_errors(scenario: Scenario) -> list[tuple[tuple, str]]:
    """design_space.tanks: refused when no tank count and shape of the design space fits
    inside the structure even at the minimum thickness."""
    sc = scenario
    side = sc.spacecraft.side_m
    half = side / 2 - sc.spacecraft.wall.thickness_mm / 1e3
    m = sc.mission
    volume = mission_budget(sc.spacecraft.mass_kg, side * side, sc.orbit.altitude_km,
                            m.lifetime_years, m.parameters()).tank_volume_m3
    t = sc.design_space.thickness_mm.min / 1e3
    best = math.inf
    for n in range(sc.design_space.tanks.min, sc.design_space.tanks.max + 1):
        for shape in sc.design_space.shapes:
            r = tank_outer_radius(volume, n, t, shape)
            v = _layout_violation(tank_positions(n, r, sc.placement.plane, sc.placement.k2), r,
                                  half)
            if v == 0.0:
                return []
            best = min(best, v)
    return [(("design_space", "tanks"),
             f"no tank count in {sc.design_space.tanks.min}..{sc.design_space.tanks.max} fits "
             f"inside the structure (tank volume {volume:.4f} m^3, {half:.3f} m from the centre "
             f"to the inside of the wall) even at the minimum thickness; the best layout "
             f"protrudes by {100 * best:.1f} %")]


# ------------------------------------------------------------------------------------------
# evaluation


def _infeasible_half(sizing: TankSizing) -> dict:
    return {"feasible": False, "layout_violation": sizing.layout_violation}


def evaluate_demise(ctx: ProblemContext, design: Design) -> dict:
    """The demise half: LMF of the n tanks released at main break-up (models.demise.tanks).

    ``{"feasible", "liquid_mass_fraction", "demised", "demise_altitude_km", "end",
    "final_mass_kg" (one tank), "impact_energy_j" (one tank), "casualty_area_m2" (all)}``;
    ``{"feasible": False, "layout_violation"}`` without any simulation when it does not fit.
    A tank ending "harmless" (kinetic energy below the model's harm threshold while still
    aloft) is reported with its energy at that crossing, capped at the threshold (the event is
    located to the integrator's tolerance, so the model may say 15.002 J).
    """
    sizing = tank_sizing(ctx, design)
    if not sizing.fits:
        return _infeasible_half(sizing)
    r = tank_design_demise(ctx.scenario.spacecraft.mass_kg, ctx.materials[design.material],
                           design.shape, sizing.outer_radius_m, sizing.thickness_m, design.tanks,
                           **ctx.demise_kwargs())
    energy = 0.0 if r.demised else float(r.impact_energy_j)
    if r.end == "harmless":
        energy = min(energy, ctx.harmless_energy_j)
    return {"feasible": True, "liquid_mass_fraction": float(r.liquid_mass_fraction),
            "demised": bool(r.demised),
            "demise_altitude_km": None if r.demise_altitude_m is None
            else float(r.demise_altitude_m) / 1e3,
            "end": r.end, "final_mass_kg": float(r.final_mass_kg), "impact_energy_j": energy,
            "casualty_area_m2": float(r.casualty_area_m2)}


def evaluate_survivability(ctx: ProblemContext, design: Design) -> dict:
    """The survivability half: PNP of the n placed tanks (MODELS.md 4.4-4.5).

    ``{"feasible", "probability_of_no_penetration", "penetration_probability": [per tank],
    "by_population": {population: [per tank]}}``; ``{"feasible": False, "layout_violation"}``
    without any model run when it does not fit.
    """
    sizing = tank_sizing(ctx, design)
    if not sizing.fits:
        return _infeasible_half(sizing)
    material = ctx.materials[design.material]
    comps = [SurvComponent(str(k), f"tank {k}", design.shape, p, material, sizing.thickness_m,
                           radius_m=sizing.outer_radius_m, length_m=sizing.length_m,
                           axis=sizing.axis)
             for k, p in enumerate(sizing.positions_m)]
    scen = ctx.survivability_scenario
    res = component_penetration(scen, comps, ctx.scenario.mission.lifetime_years,
                                ctx.scenario.survivability.formulation)
    pops = scen.environment.populations
    by_pop = np.asarray(res["by_population"])
    return {"feasible": True, "probability_of_no_penetration": float(res["pnp"]),
            "penetration_probability": [float(p) for p in res["probability"]],
            "by_population": {name: [float(x) for x in by_pop[:, q]]
                              for q, name in enumerate(pops)}}


def constraint_terms(ctx: ProblemContext, sizing: TankSizing,
                     impact_energy_j: float | None) -> dict[str, float]:
    """The relative violation of the layout and of each configured constraint (0 = holds)."""
    c = ctx.scenario.constraints
    out = {"layout": sizing.layout_violation}
    if c.min_pressure_mpa is not None:
        out["min_pressure_mpa"] = max(0.0, 1.0 - sizing.max_pressure_mpa / c.min_pressure_mpa)
    if c.max_mass_ratio is not None:
        out["max_mass_ratio"] = max(0.0, sizing.mass_ratio / c.max_mass_ratio - 1.0)
    if c.max_impact_energy_j is not None and impact_energy_j is not None:
        out["max_impact_energy_j"] = max(0.0, impact_energy_j / c.max_impact_energy_j - 1.0)
    return out


def demise_scores(ctx: ProblemContext, design: Design,
                  demise_half: Mapping[str, Any]) -> tuple[float | None, float]:
    """What the optimiser needs of the demise half: (LMF, or None when the layout does not fit;
    the constraint violation). The violation needs the sizing and the impact energy only, and
    both are fixed by the scenario key, so it is computed once, with the half."""
    sizing = tank_sizing(ctx, design)
    if sizing.fits and not demise_half.get("feasible"):
        raise ValueError(f"design {design.key()} fits but its demise half says it does not "
                         "(a half from another scenario?)")
    energy = demise_half["impact_energy_j"] if sizing.fits else None
    lmf = demise_half["liquid_mass_fraction"] if sizing.fits else None
    return lmf, float(sum(constraint_terms(ctx, sizing, energy).values()))


def survivability_score(survivability_half: Mapping[str, Any]) -> float | None:
    """What the optimiser needs of the survivability half: PNP (None when it does not fit)."""
    return survivability_half.get("probability_of_no_penetration")


def scored_fitness(scenario: Scenario, lmf: float | None, violation: float,
                   pnp: float | None) -> list[float]:
    """[LMF, PNP (ranked on the objectives' grid), violation]: what NSGA-II compares. A layout
    that does not fit scores [0, 0] and its violation."""
    if lmf is None or pnp is None:
        return [0.0, 0.0, violation]
    o = scenario.objectives
    return [ranked(lmf, o.lmf_resolution), ranked(pnp, o.pnp_resolution), violation]


def combine(ctx: ProblemContext, design: Design, demise_half: Mapping[str, Any],
            survivability_half: Mapping[str, Any]) -> dict:
    """The evaluated design: the issue's ``demisurv evaluate`` fields, the variables,
    ``objectives`` [LMF, PNP] (maximised) and ``constraint_violation`` (module docstring)."""
    sizing = tank_sizing(ctx, design)
    fits = sizing.fits
    if fits and not survivability_half.get("feasible"):
        raise ValueError(f"design {design.key()} fits but its survivability half says it does "
                         "not (a half from another scenario?)")
    lmf, cv = demise_scores(ctx, design, demise_half)
    pnp = survivability_score(survivability_half) if fits else None
    *objectives, _ = scored_fitness(ctx.scenario, lmf, cv, pnp)
    return {
        "feasible": cv == 0.0,
        "liquid_mass_fraction": lmf,
        "probability_of_no_penetration": pnp,
        "tank_mass_kg": sizing.tank_mass_kg,
        "propellant_mass_kg": ctx.propellant_mass_kg,
        "mass_ratio": sizing.mass_ratio,
        "max_pressure_mpa": sizing.max_pressure_mpa,
        "impact_energy_j": demise_half["impact_energy_j"] if fits else None,
        "casualty_area_m2": demise_half["casualty_area_m2"] if fits else None,
        **design.to_dict(),
        "objectives": objectives,
        "constraint_violation": cv,
    }


def fitness(row: Mapping[str, Any]) -> list[float]:
    """The optimiser's view of an evaluated design: [LMF, PNP (as ranked), violation]."""
    return [*row["objectives"], row["constraint_violation"]]


def evaluate_design(scenario: Scenario, materials: Mapping[str, Material] | None,
                    design: Design) -> dict:
    """Both halves and :func:`combine` in this process (CLI ``demisurv evaluate``, local runs)."""
    ctx = problem_context(scenario, materials)
    _design_material(ctx, design)
    return combine(ctx, design, evaluate_demise(ctx, design), evaluate_survivability(ctx, design))
