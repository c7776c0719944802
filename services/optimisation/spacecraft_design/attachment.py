"""What a component is attached to, as a design variable: the gateway's rules for an
``attachment`` variable and for a position along an attachment (``position_m`` with
``"frame": "attachment"``), and the decoding that puts a component's copies against the face
or panel it is attached to. Pure (the kinds' sizing rules give a copy's extent).

An attached part is its face's or panel's child in the re-entry tree, released when that
panel detaches (the reference paper's section on the re-entry, text line 300: "If an internal
component is attached to the panel, also the component is considered to detach from the main
structure"); its "possible attachment to the panels" is one of the paper's next variables
(line 1156). An unattached component (``null``) is an internal component released at
break-up.

Choices: a structure face ``+x`` ... ``-z`` (a box structure's, with a wall), the id of a
panel (a ``panel`` component, or a top-level unattached flat plate ``shape``: what the
placement check and the re-entry tree take as a panel) with one copy, placed, its normal
along a body axis and its own attachment fixed to a face or nothing, or ``null``.

Touching (decoding): a copy attached to a face has its coordinate along the face's outward
normal set so that its side lies on the face's inner surface (a panel component, the
structure's skin: on its outer surface), the rule :mod:`services.spacecraft.placement` checks;
a copy attached to a panel lies against the panel's surface on the side its own centre is on
(the structure's centre's side when it is in the panel's plane). The in-plane coordinates are
kept: a copy beyond the face's or panel's edge is then a placement fault the search is led
back from, as every other placement fault. Components attached to a face are placed before
those attached to a panel, so a panel that moves carries the components placed against it
(only components with an attachment variable or a position along their attachment are placed
so; the others stay where the document puts them).

Copies: every copy is moved onto the surface. A quantity variable's layout must lie in the
attachment's plane (``spacing_m`` nothing along the normal, ``polygon`` in the plane normal
to it) for every choice, or its offset along the normal would be overridden: refused.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from pydantic import TypeAdapter, ValidationError

from services.platform.errors import InputError
from services.spacecraft.base import FACES, part_wall
from services.spacecraft.document import Component, SpacecraftDocument
from services.spacecraft.parts import KindContext
from services.spacecraft.placement_shapes import (ShapeRefused, body_axis, box_container,
                                                  solid, wall_m)

#: a polygon's plane by its normal axis
POLYGON_NORMAL = {"yz": 0, "zx": 1, "xy": 2}
_COMPONENT = TypeAdapter(Component)


def plane_axes(normal: int) -> tuple[int, int]:
    """The body axes of a plane normal to axis ``normal``, in x, y, z order: a position's
    ``[u, v]`` along an attachment."""
    a, b = (k for k in range(3) if k != normal)
    return a, b


def face_axis(face: str) -> int:
    return "xyz".index(face[1])


def _is_face(target) -> bool:
    return isinstance(target, str) and target in FACES


def on_face(comp: dict) -> bool:
    """Whether a (decoded) component is attached to a structure face."""
    return _is_face(comp.get("attachment"))


def _by_id(components: list[dict]) -> dict:
    return {str(c["id"]): c for c in components}


def panel_normal(panel: dict) -> int | None:
    """A panel's normal axis: its face's if it is attached to one, else its ``axis``'s when
    that lies along a body axis (services.spacecraft.placement_shapes.plate_normal_axis)."""
    if _is_face(panel.get("attachment")):
        return face_axis(panel["attachment"])
    return body_axis(panel.get("axis", (0.0, 0.0, 1.0)))


def normal_axis(target, components: list[dict]) -> int:
    """The normal axis of what a component is attached to (a face or a panel's id)."""
    if _is_face(target):
        return face_axis(target)
    return panel_normal(_by_id(components)[str(target)])


# ------------------------------------------------------------------------------------------
# the gateway's rules


def cannot_attach(comp: dict, placed: bool) -> str | None:
    """Why a component's attachment cannot be a variable (None: it can)."""
    if "position_m" not in comp:
        return (f"a {comp.get('kind')} component is not placed in the structure: its "
                "attachment moves and releases nothing")
    if comp.get("parent") is not None:
        return (f"it is nested in {comp['parent']!r}: it is released with its parent, not "
                "attached to a panel")
    if not placed:
        return ("it is not placed (no position_m, positions_m nor position variable): an "
                "attached component is placed touching what it is attached to")
    return None


def target_error(doc: dict, comp: dict, target, varied: Mapping) -> str | None:
    """Why ``comp`` cannot be attached to ``target`` (a choice: face, panel id or None;
    ``varied``: the (component id, field) pairs that have a variable), or None."""
    if target is None:
        return None
    structure = doc["spacecraft"]["structure"]
    if _is_face(target):
        if structure["shape"] != "box":
            return f"face {target}: a {structure['shape']} structure has no faces"
        wall = (structure.get("faces") or {}).get(target) or structure.get("wall")
        if wall is None:
            return f"face {target} has no wall, so nothing releases what is attached to it"
        return None
    panel = _by_id(doc["spacecraft"]["components"]).get(str(target))
    if panel is None:
        return (f"{target!r} is neither a face ({', '.join(FACES)}) nor a component of the "
                "document")
    pid = str(panel["id"])
    if pid == str(comp["id"]):
        return f"{target!r} is the component itself"
    flat = panel.get("kind") == "shape" and panel.get("shape") == "flat_plate"
    if not (panel.get("kind") == "panel" or (flat and panel.get("parent") is None
                                             and panel.get("attachment") is None)):
        return (f"{target!r} is a {panel.get('kind')}"
                + (f" {panel['shape']}" if panel.get("kind") == "shape" else "")
                + ", not a panel (a panel component, or a top-level unattached flat plate)")
    if (pid, "shape") in varied or (pid, "attachment") in varied:
        what = "shape" if (pid, "shape") in varied else "attachment"
        return (f"panel {target!r} has {'a' if what == 'shape' else 'an'} {what} variable of "
                f"its own ({varied[(pid, what)]}): a component attaches to a panel whose shape "
                "and attachment are fixed")
    if panel.get("attachment") is not None and not _is_face(panel["attachment"]):
        return (f"panel {target!r} is itself attached to panel {panel['attachment']!r}: "
                "attach to a face or to a panel on a face")
    copies = panel.get("positions_m") or ([panel["position_m"]] if panel.get("position_m")
                                          else [])
    if panel.get("quantity", 1) != 1 or (pid, "quantity") in varied or len(copies) > 1:
        return f"panel {target!r} has several copies: which one to touch is not defined"
    if not copies and (pid, "position_m") not in varied:
        return f"panel {target!r} is not placed: nothing to touch"
    if panel_normal(panel) is None:
        return f"panel {target!r}'s normal (its axis) does not lie along a body axis"
    return None


def variable_errors(comp: dict, placed: bool, choices) -> list[str]:
    """An attachment variable's own rules: the component can be attached, its choices are
    given, none repeated (whether each is a face or panel it can be attached to is
    :func:`combination_errors`': a panel's rules read the other variables)."""
    why = cannot_attach(comp, placed)
    if why:
        return [why]
    if choices is None:
        return ["needs choices"]
    return ["repeated choices"] if len(set(choices)) != len(choices) else []


def combination_errors(base: dict, variables, at: Mapping) -> list[tuple]:
    """``(variable, message)`` for the rules between an attachment and the other checked
    variables (:class:`.space.Variable`; ``at``: each one's index in the request by path):
    each choice a face or panel the component can be attached to (a panel keeping its own
    shape and attachment); no body-frame position of a component whose attachment varies (its
    gene along the normal would be overridden); a position along an attachment only where
    every design has one; a touched component's copies laid in its attachment's plane."""
    components = base["spacecraft"]["components"]
    varied = {(str(components[v.index]["id"]), v.field): f"variables[{at[v.path]}]"
              for v in variables}
    by = {(v.index, v.field): v for v in variables}
    out = []
    for v in variables:
        comp = components[v.index]
        moving = by.get((v.index, "attachment"))
        targets = moving.targets if moving is not None else (comp.get("attachment"),)
        if v.field == "attachment":
            msgs = [f"choice {c!r}: {e}" for c in v.choices
                    if (e := target_error(base, comp, c, varied)) is not None]
        elif v.field == "position_m" and v.frame == "body" and moving is not None:
            msgs = [f"its attachment varies ({varied[(str(comp['id']), 'attachment')]}) and "
                    "decoding sets the coordinate along the attachment's normal, so the "
                    "body-frame gene along it would be ignored: give \"frame\": "
                    "\"attachment\" ([u, v] in the attachment's plane)"]
        elif v.field == "position_m" and v.frame == "attachment":
            if None in targets:
                msgs = ["frame attachment: the component is unattached in some designs (no "
                        "attachment, or null among its attachment variable's choices), where "
                        "[u, v] has no plane"]
            else:  # a fixed attachment is checked here, a varied one at its variable
                msgs = [f"its attachment {t!r}: {e}" for t in targets if moving is None
                        and (e := target_error(base, comp, t, varied)) is not None]
        elif v.field == "quantity" and (moving is not None or getattr(
                by.get((v.index, "position_m")), "frame", "body") == "attachment"):
            try:
                e = layout_error(base, targets, v.spacing_m, v.polygon)
            except (KeyError, TypeError):
                e = None  # a target the attachment's own rules refuse
            msgs = [e] if e else []
        else:
            msgs = []
        out += [(v, m) for m in msgs]
    return out


def layout_error(doc: dict, targets, spacing, polygon) -> str | None:
    """Why a quantity variable's layout leaves the plane of one of its component's
    attachments (``targets``; decoding sets each copy's coordinate along the normal), or
    None."""
    components = doc["spacecraft"]["components"]
    for target in targets:
        if target is None:
            continue
        k = normal_axis(target, components)
        if spacing is not None and spacing[k] != 0.0:
            return (f"spacing_m {list(spacing)} has a component along {'xyz'[k]}, the normal "
                    f"of attachment {target!r}, which decoding sets so every copy touches "
                    "it: lay the copies in the attachment's plane")
        if polygon is not None and POLYGON_NORMAL[polygon[0]] != k:
            return (f"polygon plane {polygon[0]} is not the plane of attachment {target!r} "
                    f"(normal {'xyz'[k]}), whose normal coordinate decoding sets")
    return None


# ------------------------------------------------------------------------------------------
# decoding


def _copies(comp: dict) -> list[list[float]]:
    if comp.get("positions_m"):
        return [list(p) for p in comp["positions_m"]]
    return [list(comp["position_m"])] if comp.get("position_m") else []


def _outer_part(comp: dict, k: int, materials, document):
    """The part carrying the component's id, as its kind sizes it (None when the kind refuses
    the decoded component: the design is refused by its check anyway)."""
    try:
        model = _COMPONENT.validate_python(comp)
        parts = model.parts(KindContext(materials, document, ("spacecraft", "components", k)))
    except (ValidationError, InputError, KeyError, ValueError):
        return None
    return next((p for p in parts if p.id == model.id), None)


def _face_surface_m(structure, face: str, external_panel: bool) -> float:
    """Distance (m) from the body origin to the surface an attached part's side lies on: the
    face's inner surface, or its outer one for a panel (the structure's skin)."""
    if external_panel:
        return 0.5 * structure.size_m[face_axis(face)]
    walls = {f: wall_m(part_wall(structure.faces.get(f, structure.wall), structure.material))
             for f in FACES}
    return box_container(np.zeros(3), structure.size_m, walls).limits[face]


def touch(doc: dict, order: list[int], materials, rounded) -> None:
    """Each component of ``order`` (indices; those attached to a face first) moved along its
    attachment's normal so that every copy touches it (module docstring); ``rounded`` rounds a
    coordinate as the other decoded ones are."""
    try:
        document = SpacecraftDocument.model_validate(doc)
    except ValidationError:
        return  # the design's check refuses it
    components = doc["spacecraft"]["components"]
    by_id = _by_id(components)
    structure = document.spacecraft.structure
    for k in order:
        comp = components[k]
        target, copies = comp.get("attachment"), _copies(comp)
        part = _outer_part(comp, k, materials, document)
        if target is None or not copies or part is None:
            continue
        try:
            if _is_face(target):
                n = face_axis(target)
                sign = 1.0 if target[0] == "+" else -1.0
                surface = _face_surface_m(structure, target, part.external_panel)
                for p in copies:
                    p[n] = sign * (surface - solid(part, p).extent_along(np.eye(3)[n]))
            else:
                panel = by_id[str(target)]
                plate = _outer_part(panel, components.index(panel), materials, document)
                if plate is None:
                    continue
                at = _copies(panel)[0]
                sheet = solid(plate, at)
                n = int(np.argmin(sheet.size_m))  # the placement check's panel normal
                for p in copies:
                    side = np.sign(p[n] - at[n]) or -np.sign(at[n]) or 1.0
                    p[n] = at[n] + side * (0.5 * sheet.size_m[n]
                                           + solid(part, p).extent_along(np.eye(3)[n]))
        except ShapeRefused:
            continue  # the placement check reports the shape
        comp["positions_m"] = [[rounded(x) for x in p] for p in copies]
        comp["position_m"] = None
