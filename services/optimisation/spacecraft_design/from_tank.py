"""A tank scenario (:mod:`services.optimisation.scenario`) as a spacecraft optimisation input
(issue 24 item 4): the tank problem as one design space over its spacecraft's document.

:func:`spacecraft_input` ``(scenario, materials, population_year)`` gives the input's JSON:

* ``document``: a tank design's own document (:func:`..design_document.design_document`: the
  total mass, the cube of side ``(m_s / rho_s)^(1/3)`` with its single wall, orbit, mission,
  re-entry, the survivability environment and options), its tanks one component of kind
  ``tank`` (id ``tanks``, critical, at the centre) holding the mission budget's volume
  (:func:`..scenario.scenario_budget`) over all its copies, which the kind shares among them
  as the tank problem does (MODELS.md 6.3); the design space's first material and shape and
  its thinnest wall; a cylinder's axis the placement plane's normal; the scenario's safety
  factor and the MEOP below; ``reentry_year`` the scenario's, else ``population_year``;
* ``variables`` in the tank problem's gene order (material, quantity, thickness_mm, shape), so
  that the same genes decode to the same design; the quantity's copies on the placement's
  polygon (plane and K2);
* ``objectives``: ``liquid_mass_fraction`` and ``probability_of_no_penetration``, ranked on
  the scenario's grids (``resolution``: ``objectives.lmf_resolution``, 1e-3 by default, and
  ``pnp_resolution``); the scenario's ``optimiser`` block.

The tank kind refuses a wall thinner than its MEOP needs at the ultimate strength. The tank
problem asks for no pressure (``constraints.min_pressure_mpa`` null), so the MEOP is then the
least maximum storage pressure of the design space (:func:`models.tanks.max_storage_pressure_mpa`
over every material, shape and tank count at the thinnest wall) rounded down to 3 significant
figures: the kind refuses none of the tank problem's designs. With ``min_pressure_mpa``, the
MEOP is that pressure: a design below it is refused (violation 1, where the tank problem's is
relative). ``max_mass_ratio`` is a ``mass`` constraint on the tanks of ``ratio x`` the
propellant mass, the same relative violation.

What the input cannot say is refused (InputError naming the field): a demise objective other
than LMF (the document's E_c counts every fragment, the wall panels too, the tank problem's the
tanks only), ``max_impact_energy_j``, ``max_casualty_expectation`` and the robust blocks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from models.tanks import max_storage_pressure_mpa, tank_axis, tank_geometry
from services.optimisation.design import Design
from services.optimisation.design_document import design_document
from services.optimisation.design_geometry import TANKS_ID
from services.optimisation.scenario import Scenario, scenario_budget
from services.platform.errors import InputError

#: significant figures the derived MEOP keeps (rounded down: every design still holds it)
MEOP_FIGURES = 3


def _refusals(sc: Scenario) -> list[tuple[tuple, str]]:
    c = sc.constraints
    errors = []
    if sc.objectives.demise != "liquid_mass_fraction":
        errors.append((("objectives", "demise"), "the spacecraft input's demise objective is "
                       "LMF or the E_c of every fragment (the wall panels too), not the tanks'"))
    for name in ("max_impact_energy_j", "max_casualty_expectation", "min_demise_probability",
                 "max_casualty_expectation_p95"):
        if getattr(c, name) is not None:
            errors.append((("constraints", name), "no spacecraft-input constraint says it"))
    if sc.uncertainty is not None:
        errors.append((("uncertainty",), "the tank problem's statistics over its samples are "
                       "its tanks' (their E_c alone); a spacecraft input's count every "
                       "fragment, the wall panels too: give the spacecraft input its own "
                       "uncertainty block"))
    return errors


def least_pressure_mpa(sc: Scenario, materials: Mapping) -> float:
    """The least maximum storage pressure (MPa) over the design space at its thinnest wall:
    every material, shape and tank count (MODELS.md 6.4)."""
    ds = sc.design_space
    t = ds.thickness_mm.min / 1e3
    volume = scenario_budget(sc).tank_volume_m3
    return min(max_storage_pressure_mpa(s, materials[m].ultimate_strength_mpa, t,
                                        tank_geometry(s, n, t, volume).inner_radius_m,
                                        sc.sizing.safety_factor)
               for m in ds.materials for s in ds.shapes
               for n in range(ds.tanks.min, ds.tanks.max + 1))


def _round_down(x: float, figures: int) -> float:
    scale = 10.0 ** (figures - 1 - math.floor(math.log10(x)))
    return math.floor(x * scale) / scale


def spacecraft_input(scenario: Scenario, materials: Mapping, population_year: float) -> dict:
    """The scenario as a spacecraft optimisation input (module docstring), JSON. ``materials``:
    the table holding the design space's materials; ``population_year``: the re-entry year when
    the scenario leaves it to the population data set."""
    sc = scenario
    errors = _refusals(sc)
    if errors:
        raise InputError(errors)
    ds = sc.design_space
    first = Design(ds.materials[0], ds.tanks.min, ds.thickness_mm.min, ds.shapes[0])
    doc = design_document(sc, first, name=f"tank problem of {sc.spacecraft.mass_kg:g} kg, "
                                          f"{sc.mission.lifetime_years:g} years",
                          population_year=population_year)
    budget = scenario_budget(sc)
    pressure = sc.constraints.min_pressure_mpa
    meop = pressure if pressure is not None else _round_down(least_pressure_mpa(sc, materials),
                                                             MEOP_FIGURES)
    doc["spacecraft"]["components"] = [{
        "kind": "tank", "id": TANKS_ID, "name": "Tank", "material": first.material,
        "shape": first.shape, "quantity": first.tanks, "volume_m3": budget.tank_volume_m3,
        "wall": {"type": "single", "thickness_mm": first.thickness_mm},  # of the tank's material
        "meop_mpa": meop, "safety_factor": sc.sizing.safety_factor,
        "axis": list(tank_axis("cylinder", sc.placement.plane)), "position_m": [0.0, 0.0, 0.0],
        "critical": True}]
    constraints = [] if sc.constraints.max_mass_ratio is None else [
        {"type": "mass", "component_kind": "tank",
         "max_kg": sc.constraints.max_mass_ratio * budget.propellant_mass_kg}]
    tanks = f"components[{TANKS_ID}]"
    return {
        "kind": "spacecraft",
        "document": doc,
        "variables": [
            {"path": f"{tanks}.material", "choices": list(ds.materials)},
            {"path": f"{tanks}.quantity", "min": ds.tanks.min, "max": ds.tanks.max,
             "polygon": {"plane": sc.placement.plane, "k2": sc.placement.k2}},
            {"path": f"{tanks}.thickness_mm", "min": ds.thickness_mm.min,
             "max": ds.thickness_mm.max},
            {"path": f"{tanks}.shape", "choices": list(ds.shapes)}],
        "objectives": ["liquid_mass_fraction", "probability_of_no_penetration"],
        "resolution": {name: r for name, r in (
            ("liquid_mass_fraction", sc.objectives.lmf_resolution),
            ("probability_of_no_penetration", sc.objectives.pnp_resolution)) if r > 0},
        "constraints": constraints,
        "optimiser": sc.optimiser.model_dump(mode="json"),
    }
