"""The spacecraft optimisation input (issue 24): a spacecraft document, the design space over it
(variables by path), the objectives and the constraints, all as data. Imports no model kernel:
the gateway validates it (:mod:`.space` checks it against the document and the materials).

Variables (``path`` into the document, :mod:`.space`):

* ``components[<id>].material``, ``.shape``: categorical, ``choices`` (one gene each);
* ``components[<id>].quantity``: integer in ``[min, max]``, the copies ``spacing_m`` apart
  along a line through the component's position, or on the regular polygon of ``polygon``
  centred on it (the tank problem's layout, MODELS.md 6.3);
* ``components[<id>].thickness_mm`` (the component's wall): continuous in ``[min, max]``;
* ``components[<id>].position_m``: continuous in the box ``[min, max]`` (three genes, body
  frame), or with ``"frame": "attachment"`` in the rectangle ``[min, max]`` of the plane of the
  component's attachment (two genes ``[u, v]``: the body axes other than the attachment's
  normal, in x, y, z order), the coordinate along the normal set so the component touches it;
* ``components[<id>].attachment``: categorical, ``choices`` of structure faces (``+x`` ...
  ``-z``), panel component ids and ``null`` (unattached: an internal component released at
  break-up); decoding sets the coordinate along the face's or panel's normal so that each copy
  touches it (:mod:`.attachment`);
* ``components[<id>].radius_m``, ``.length_m``, ``.width_m``, ``.volume_m3``, ``.mass_kg``:
  a sized dimension of the component's kind, continuous in ``[min, max]``.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import Field

from services.optimisation.scenario import OptimiserSpec, StrictModel, UncertaintySpec
from services.spacecraft.base import Coordinate, Vector3
from services.spacecraft.document import SpacecraftDocument

#: at most this many variables (the paper's next step has 28)
MAX_VARIABLES = 200

Bound = Union[Annotated[float, Field(allow_inf_nan=False)], tuple[Coordinate, Coordinate],
              Vector3]


class PolygonIn(StrictModel):
    """Copies on the regular n-gon of side ``k2`` x a copy's outer diameter in a body plane,
    centred on the component's position, first vertex on the plane's first axis (``xy``: +x,
    ``yz``: +y, ``zx``: +z); two copies a segment of that length, one at the centre: the tank
    problem's layout (MODELS.md 6.3, :func:`models.tanks.tank_positions`)."""

    plane: Literal["xy", "yz", "zx"] = Field("xy", description="the polygon's body plane")
    k2: Annotated[float, Field(ge=1, le=10, allow_inf_nan=False)] = Field(
        1.2, description="polygon side over a copy's outer diameter, K2 of MODELS.md 6.3 "
                         "(dimensionless; >= 1: neighbours never overlap)")


class VariableIn(StrictModel):
    """One design variable: a path into the document and the values it may take."""

    path: str = Field(description="components[<id>].material | .shape | .quantity | "
                                  ".thickness_mm | .position_m | .attachment | .radius_m | "
                                  ".length_m | .width_m | .volume_m3 | .mass_kg")
    choices: list[str | None] | None = Field(
        None, min_length=1, max_length=100,
        description="material, shape or attachment: the values to choose from (categorical); "
                    "an attachment's are structure faces (+x ... -z), panel component ids (an "
                    "int id written as a string, as in a path) and null (unattached)")
    min: Bound | None = Field(None, description="quantity (count), thickness_mm (mm), "
                                                "position_m ([x, y, z] m; frame attachment: "
                                                "[u, v] m) or a size (m, m^3, kg): the lower "
                                                "bound")
    max: Bound | None = Field(None, description="quantity (count), thickness_mm (mm), "
                                                "position_m ([x, y, z] m; frame attachment: "
                                                "[u, v] m) or a size (m, m^3, kg): the upper "
                                                "bound")
    frame: Literal["body", "attachment"] | None = Field(
        None, description="position_m: 'body' (the default) a box [x, y, z] in the body frame, "
                          "three genes; 'attachment' a rectangle [u, v] in the plane of the "
                          "component's attachment (u, v the body axes other than its normal, "
                          "in x, y, z order: a face or panel normal to x is [y, z]), two genes, "
                          "the coordinate along the normal set so the component touches it")
    spacing_m: Vector3 | None = Field(None, description="quantity: the offset between "
                                                        "neighbouring copies, m (body frame)")
    polygon: PolygonIn | None = Field(None, description="quantity, instead of spacing_m: the "
                                                        "copies on a regular polygon sized by "
                                                        "a copy's outer diameter")


Objective = Literal["casualty_expectation", "probability_of_no_penetration", "total_mass_kg",
                    "liquid_mass_fraction", "harmful_fragments", "demisability_index",
                    # robust design (needs ``uncertainty``): statistics over the N samples
                    "demise_probability", "casualty_expectation_p95"]


class MassLimit(StrictModel):
    """Described mass of the components (or of one component kind) at most ``max_kg``."""

    type: Literal["mass"] = Field(description="constraint type 'mass'")
    max_kg: Annotated[float, Field(gt=0, le=1e6)] = Field(description="the limit, kg")
    component_kind: str | None = Field(None, description="only this kind's components "
                                                         "(tank, reaction_wheel, ...)")


class CentreOfMassBox(StrictModel):
    """The spacecraft's centre of mass inside a box (body frame)."""

    type: Literal["centre_of_mass"] = Field(description="constraint type 'centre_of_mass'")
    min_m: Vector3 = Field(description="the box's lower corner, m")
    max_m: Vector3 = Field(description="the box's upper corner, m")


class TankPressure(StrictModel):
    """Each tank's wall at least the thin-wall minimum for its MEOP at the material's yield
    strength: cylinder ``t >= SF p r_i / sigma_y`` (hoop stress), sphere half of it."""

    type: Literal["tank_pressure"] = Field(description="constraint type 'tank_pressure'")
    safety_factor: Annotated[float, Field(ge=1, le=10)] | None = Field(
        None, description="factor on MEOP (dimensionless; default: the tank's own, else "
                          "models/data/component_kinds.json tank.safety_factor, 1.5)")


class CasualtyLimit(StrictModel):
    """The spacecraft's casualty expectation (all its fragments) at most ``max``."""

    type: Literal["casualty_expectation"] = Field(
        description="constraint type 'casualty_expectation'")
    max: Annotated[float, Field(gt=0, le=1)] = Field(description="the E_c limit (dimensionless)")


class CasualtyP95Limit(StrictModel):
    """Robust design (needs ``uncertainty``): the 95th percentile of the spacecraft's casualty
    expectation over the N sampled re-entries at most ``max``."""

    type: Literal["casualty_expectation_p95"] = Field(
        description="constraint type 'casualty_expectation_p95'")
    max: Annotated[float, Field(gt=0, le=1)] = Field(
        description="the limit of E_c's 95th percentile over the samples (dimensionless)")


class HarmfulFragments(StrictModel):
    """At most ``max`` copies landing with a harmful impact energy."""

    type: Literal["harmful_fragments"] = Field(description="constraint type 'harmful_fragments'")
    max: Annotated[int, Field(ge=0, le=10_000)] = Field(description="count")


class WheelRotor(StrictModel):
    """Each reaction wheel's rotor radius r at least the smallest that stores its angular
    momentum H with the rotor's greatest stress within ``sigma_y / safety_factor``, whatever
    the speed: ``r_min = H sqrt(c rho SF / sigma_y) / (k m)`` (the kind's solid disc: k = 1/2,
    c = (3 + nu)/8; m its mass), violation ``max(0, 1 - r / r_min)`` per wheel. For the kind's
    sized disc ``r / r_min`` is ``r_max / r``: it holds when the disc's centre stress at
    ``max_speed_rpm`` is within the factor."""

    type: Literal["wheel_rotor"] = Field(description="constraint type 'wheel_rotor'")
    safety_factor: Annotated[float, Field(ge=1, le=10)] = Field(
        description="factor on the rotor material's yield strength (dimensionless); above the "
                    "kind's own yield factor (models/data/component_kinds.json "
                    "reaction_wheel.yield_safety_factor, 1.1), at or below which every rotor "
                    "the kind accepts holds it")


class Clearance(StrictModel):
    """The smallest gap between two placed components' copies at least ``min_m``
    (services.spacecraft.clearance: the document's components, in the containers the overlap
    check compares; not a kind's inner parts, nor a part and the panel it is attached to);
    violation ``max(0, 1 - gap / min_m)`` of the smallest gap."""

    type: Literal["clearance"] = Field(description="constraint type 'clearance'")
    min_m: Annotated[float, Field(gt=0, le=10)] = Field(description="the smallest gap allowed, m")


Constraint = Annotated[Union[MassLimit, CentreOfMassBox, TankPressure, CasualtyLimit,
                             HarmfulFragments, WheelRotor, Clearance, CasualtyP95Limit],
                       Field(discriminator="type")]


class SpacecraftOptimisation(StrictModel):
    """Optimise a whole spacecraft: variables by path into its document, two or three
    objectives (NSGA-II for two, NSGA-III for three), constraints as relative violations."""

    kind: Literal["spacecraft"] = Field(description="input variant 'spacecraft' (the tank "
                                                    "scenario has no kind)")
    document: SpacecraftDocument = Field(description="the spacecraft document the variables "
                                                     "change (orbit, mission, re-entry year "
                                                     "and survivability blocks included)")
    variables: list[VariableIn] = Field(min_length=1, max_length=MAX_VARIABLES,
                                        description="the design variables")
    objectives: list[Objective] = Field(min_length=2, max_length=3,
                                        description="two or three objectives")
    constraints: list[Constraint] = Field(default_factory=list, max_length=50,
                                          description="constraints")
    optimiser: OptimiserSpec = Field(default_factory=OptimiserSpec,
                                     description="NSGA-II/III settings and seed")
    resolution: dict[Objective, Annotated[float, Field(ge=0, le=0.1, allow_inf_nan=False)]] = Field(
        default_factory=dict,
        description="grid on which an objective's score is compared when designs are ranked "
                    "and the front is formed, by objective (dimensionless; absent or 0: "
                    "exact), e.g. {\"liquid_mass_fraction\": 0.001}, the tank problem's "
                    "objectives.lmf_resolution; the halves' figures stay exact")
    uncertainty: UncertaintySpec | None = Field(
        None, description="robust design: each design's re-entry also flown through N sampled "
                          "re-entries (the same N for every design), their paths fields of "
                          "the design's re-entry configuration (initial_state.<field>, "
                          "options.breakup_altitude_km, options.coefficients.<NAME>, "
                          "materials.<name>.<property>, orbit.inclination_deg, reentry_year)")
