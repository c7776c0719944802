"""The gateway's check of a spacecraft optimisation input (422 naming the field): its design
space against its document and the material table (:func:`.space.design_space`), what every
design's analyses need of the document (the casualty assessment: total mass, orbit
inclination, re-entry year; survivability: altitude, lifetime, a box structure with a wall),
and the constraints that no design of the document could bind (a ``wheel_rotor`` constraint
without a reaction wheel or at a factor the kind's own rule already holds; a ``clearance``
without two placed copies in one container), and the uncertainty block of robust design with
the robust objectives and constraints that need it (:mod:`.uncertainty`). Imports no model
kernel."""

from __future__ import annotations

from collections.abc import Mapping

from models.components import constant

from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.optimisation.spacecraft_design.space import DesignSpace, design_space
from services.platform.errors import InputError

#: (path, what needs it): fields every design's evaluation reads
_NEEDED = ((("spacecraft", "mass_kg"), "the casualty assessment and the mass objective"),
           (("orbit", "inclination_deg"), "the casualty assessment"),
           (("reentry", "reentry_year"), "the casualty assessment"),
           (("orbit", "altitude_km"), "the survivability analysis"),
           (("mission", "lifetime_years"), "the survivability analysis"),
           (("spacecraft", "structure", "wall"), "the survivability analysis"))


def _value(document, path):
    node = document
    for name in path:
        node = getattr(node, name, None)
    return node


def check_request(request: SpacecraftOptimisation, materials: Mapping,
                  max_samples: int | None = None, grid=None) -> None:
    """InputError naming every field the request gets wrong (module docstring); ``max_samples``
    and ``grid``: the deployment's most samples per design and population (the uncertainty
    block's checks; None: the block's own N, the default grid)."""
    from services.optimisation.spacecraft_design.uncertainty import uncertainty_errors

    doc = request.document
    errors = [(("document", *path), f"every design's {what} needs it")
              for path, what in _NEEDED if _value(doc, path) is None]
    if doc.spacecraft.structure.shape != "box":
        errors.append((("document", "spacecraft", "structure", "shape"),
                       "the survivability analysis needs a box structure"))
    errors += [(("resolution", name), f"{name} is not an objective of this input")
               for name in request.resolution if name not in request.objectives]
    if doc.reentry.latitude_distribution is not None:
        errors.append((("document", "reentry", "latitude_distribution"),
                       "not in an optimisation: E_c uses the orbit's impact latitudes"))
    ds = None
    try:
        ds = design_space(request, materials)
    except InputError as exc:
        errors += exc.errors
    errors += constraint_errors(request, ds)
    if not errors:  # the block is checked against a decoded design: the rest must hold first
        errors += uncertainty_errors(request, ds, materials, max_samples, grid)
    elif request.uncertainty is None:
        errors += uncertainty_errors(request, None, materials, None, None)
    if errors:
        raise InputError(errors)


def _most_copies(request: SpacecraftOptimisation, ds: DesignSpace | None) -> dict:
    """Per container (a component's ``parent``, None for the structure), the most copies of
    placed components any design can have (a quantity variable's upper bound, else the
    document's count); a component is placed when it has a position or a position variable."""
    varied = {} if ds is None else {(v.index, v.field): v for v in ds.variables}
    out: dict = {}
    for k, c in enumerate(request.document.spacecraft.components):
        if c.position_m is None and c.positions_m is None and (k, "position_m") not in varied:
            continue
        quantity = varied.get((k, "quantity"))
        n = int(quantity.upper[0]) if quantity else max(c.quantity, len(c.positions_m or ()))
        key = None if c.parent is None else str(c.parent)
        out[key] = out.get(key, 0) + n
    return out


def _constraint_key(c) -> str:
    """What a constraint's violation is kept under (:func:`.evaluate.check_design`): one per
    type, the mass limit one per component kind."""
    if c.type == "mass":
        return "mass" + (f":{c.component_kind}" if c.component_kind else "")
    return c.type


def repeat_errors(request: SpacecraftOptimisation) -> list:
    """(loc, message) of an objective or a constraint given twice: the second would be
    ignored (two limits of one kind: give the tighter one)."""
    errors = []
    for i, name in enumerate(request.objectives):
        if name in request.objectives[:i]:
            errors.append((("objectives", i), f"repeats objectives[{request.objectives.index(name)}]"
                           f" ({name})"))
    seen: dict[str, int] = {}
    for i, c in enumerate(request.constraints):
        key = _constraint_key(c)
        if key in seen:
            errors.append((("constraints", i, "type"), f"repeats constraints[{seen[key]}] "
                           f"({key}): one {key} constraint; give the tighter limit"))
        seen.setdefault(key, i)
    return errors


def constraint_errors(request: SpacecraftOptimisation, ds: DesignSpace | None) -> list:
    """(loc, message) of the constraints given twice or that no design of the document could
    bind."""
    errors = repeat_errors(request)
    components = request.document.spacecraft.components
    for i, c in enumerate(request.constraints):
        if c.type == "wheel_rotor":
            fosy = constant("reaction_wheel", "yield_safety_factor")
            if not any(getattr(x, "kind", None) == "reaction_wheel" for x in components):
                errors.append((("constraints", i, "type"), "wheel_rotor: the document has no "
                               "reaction_wheel component to constrain"))
            elif c.safety_factor <= fosy:
                errors.append((("constraints", i, "safety_factor"), f"must exceed {fosy:g}, "
                               "the reaction wheel kind's own yield factor "
                               "(models/data/component_kinds.json): every rotor the kind "
                               "accepts holds this factor already"))
        elif c.type == "clearance" and max(_most_copies(request, ds).values(), default=0) < 2:
            errors.append((("constraints", i, "type"), "clearance: no design of the document "
                           "has two placed components' copies in one container, so there is "
                           "no gap to constrain"))
    return errors
