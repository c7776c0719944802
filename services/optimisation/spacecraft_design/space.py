"""A design space over a spacecraft document: its variables checked against the document and
the material table (:func:`design_space`, InputError naming ``variables[i]`` and the path),
their genes and bounds, and :func:`decode`, genes to a canonical spacecraft document (pure).

Genes: one per categorical variable (its choice's index) and per integer variable, real-coded
on bounds widened by 0.5 and decoded by rounding half up then clamping, as the tank problem's
(:mod:`services.optimisation.design`); one per continuous scalar, three per position box, two
per position along an attachment (``"frame": "attachment"``).

Decoding starts from the document as JSON with every default written (what a job stores) and
sets the variables' fields; a component's copies are placed last: with a quantity variable,
``n`` copies ``spacing_m`` apart on a line centred on its position (the position variable, else
the centroid of its given positions), or with ``polygon`` on the regular n-gon of side ``k2`` x
a copy's outer diameter centred there (:func:`models.tanks.tank_positions`, the tank problem's
layout; the diameter of the decoded copy: :func:`copy_radius_m`); with a position variable
alone, its given copies moved with their centroid. A position along an attachment sets the
centre's coordinates in the attachment's plane (:func:`.attachment.plane_axes`); a component
with an attachment variable or such a position is then moved along the normal so that every
copy touches its face or panel (:func:`.attachment.touch`; the rules the gateway applies are
:mod:`.attachment`'s). Continuous values are rounded to 1e-9 (mm or
m) so that equal documents mean equal evaluations. A :class:`Design` is the variables' values;
its key, the SHA-256 of their canonical JSON, is the design cache's key (the document is a
function of it and of the base document, which the job's cache key holds); :func:`document_key`
is the SHA-256 of a document's canonical JSON.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field as dataclass_field

from models.components.tank import inner_radius_for_volume_m
from models.tanks import tank_positions
from services.optimisation.spacecraft_design import attachment
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation, VariableIn
from services.platform.errors import InputError
from services.spacecraft.expand import document_json

#: decoded continuous values are rounded to this many decimals (1e-9 mm or m)
DECIMALS = 9
#: the schema's bounds (services.spacecraft.base: WallThickness, Coordinate, quantity)
THICKNESS_MM = (1e-3, 500.0)
COORDINATE_M = (-100.0, 100.0)
QUANTITY = (1, 10_000)

#: sized dimensions a kind may have, with the schema's bounds (services.spacecraft.base Length
#: and Mass, the tank's volume_m3): (lowest, highest, lowest excluded)
SIZES = {"radius_m": (0.0, 100.0, True), "length_m": (0.0, 100.0, True),
         "width_m": (0.0, 100.0, True), "volume_m3": (0.0, 1e3, True),
         "mass_kg": (1e-3, 1e6, False)}
_PATH = re.compile(r"^components\[([^\]]+)\]\.(material|shape|quantity|thickness_mm|"
                   r"wall\.thickness_mm|position_m|attachment|" + "|".join(SIZES) + r")$")
FIELDS = ("material", "shape", "quantity", "thickness_mm", "position_m", "attachment", *SIZES)
#: the categorical fields (one gene: the choice's index)
CATEGORICAL = ("material", "shape", "attachment")


@dataclass(frozen=True)
class Variable:
    """A checked variable: the component's index in the document, the field, its genes."""

    path: str
    index: int  # of the component in spacecraft.components
    field: str  # one of FIELDS
    choices: tuple | None = None
    lower: tuple = ()
    upper: tuple = ()
    spacing_m: tuple | None = None
    polygon: tuple | None = None  # (plane, k2)
    #: position_m: "body" ([x, y, z]) or "attachment" ([u, v] in the attachment's plane)
    frame: str = "body"
    #: attachment: what each choice sets (a panel's id as the document has it, int or str)
    targets: tuple | None = None

    @property
    def size(self) -> int:
        if self.field == "position_m":
            return 2 if self.frame == "attachment" else 3
        return 1

    @property
    def is_integer(self) -> bool:
        return self.field in (*CATEGORICAL, "quantity")


@dataclass(frozen=True)
class DesignSpace:
    """The checked variables over the document's JSON (every default written)."""

    base: dict
    variables: tuple[Variable, ...]
    #: the material table, for the kinds' sizing when decoding places a copy touching its
    #: attachment (:func:`.attachment.touch`)
    materials: Mapping = dataclass_field(default_factory=dict, compare=False, repr=False)

    def bounds(self) -> tuple[list[float], list[float], list[bool]]:
        """(lower, upper, is_integer) of the genes, in variable order (categorical: the
        choices' indices)."""
        lower, upper, integer = [], [], []
        for v in self.variables:
            if v.choices is not None:
                lo, hi = (0.0,), (float(len(v.choices) - 1),)
            else:
                lo, hi = v.lower, v.upper
            lower += [float(x) for x in lo]
            upper += [float(x) for x in hi]
            integer += [v.is_integer] * v.size
        return lower, upper, integer

    @property
    def counts(self) -> dict:
        """Discrete and continuous gene counts (the paper's 12 + 16 of 28)."""
        _, _, integer = self.bounds()
        return {"discrete": sum(integer), "continuous": len(integer) - sum(integer)}


def _errors(i: int, path: str, messages: list[str]) -> list[tuple[tuple, str]]:
    return [(("variables", i, "path"), f"{path}: {m}") for m in messages]


def _literal_choices(component, name: str) -> tuple | None:
    """The values a component kind's field allows (its Literal), or None."""
    info = type(component).model_fields.get(name)
    if info is None:
        return None
    for arg in (info.annotation, *typing.get_args(info.annotation)):
        if typing.get_origin(arg) is typing.Literal:
            return typing.get_args(arg)
    return None


def _check_range(v: VariableIn, lo, hi, size: int, integer: bool,
                 exclusive: bool = False) -> tuple[tuple, tuple, list]:
    errs = []
    bounds = []
    for name, value in (("min", v.min), ("max", v.max)):
        if value is None:
            errs.append(f"needs {name}")
            bounds.append(None)
            continue
        vec = tuple(value) if isinstance(value, tuple | list) else (value,)
        if len(vec) != size:
            errs.append(f"{name} needs {size} value{'s' if size > 1 else ''}")
            bounds.append(None)
            continue
        if integer and any(x != math.floor(x) for x in vec):
            errs.append(f"{name} must be an integer")
        if any(not (lo < x <= hi if exclusive else lo <= x <= hi) for x in vec):
            shown = list(vec) if size > 1 else vec[0]
            errs.append(f"{name} {shown} is outside the schema's bounds "
                        f"{'(' if exclusive else '['}{lo:g}, {hi:g}]")
        bounds.append(tuple(float(x) for x in vec))
    if not errs and any(a > b for a, b in zip(*bounds)):
        errs.append("min exceeds max")
    return bounds[0] or (), bounds[1] or (), errs


def design_space(request: SpacecraftOptimisation, materials: Mapping) -> DesignSpace:
    """The request's variables checked against its document and the material table (module
    docstring); InputError naming every bad ``variables[i]`` (its path in the message)."""
    doc = request.document
    base = document_json(doc)
    components = doc.spacecraft.components
    index_of = {str(c.id): k for k, c in enumerate(components)}
    errors: list[tuple[tuple, str]] = []
    out: list[Variable] = []
    seen: dict[tuple, int] = {}
    for i, v in enumerate(request.variables):
        found = _PATH.match(v.path)
        if not found:
            errors += _errors(i, v.path, ["not a variable path: components[<id>].material, "
                                          ".shape, .quantity, .thickness_mm, .position_m, "
                                          ".attachment or a size (" + ", ".join(SIZES) + ")"])
            continue
        cid, name = found.group(1), found.group(2).replace("wall.", "")
        if cid not in index_of:
            errors += _errors(i, v.path, [f"the document has no component {cid!r}"])
            continue
        k = index_of[cid]
        component = components[k]
        if (k, name) in seen:
            errors += _errors(i, v.path, [f"repeats variables[{seen[(k, name)]}]"])
            continue
        seen[(k, name)] = i
        field = "wall" if name == "thickness_mm" else name
        if field not in type(component).model_fields:
            errors += _errors(i, v.path, [f"a {component.kind} component has no {name}"])
            continue
        msgs: list[str] = []
        unused = [f for f in ("choices", "min", "max", "spacing_m", "polygon", "frame")
                  if getattr(v, f) is not None]
        if name == "position_m" and "frame" in unused:
            unused.remove("frame")
        if name == "attachment":
            placed = any(base["spacecraft"]["components"][k].get(f) for f in
                         ("position_m", "positions_m")) or any(
                w.path == f"components[{cid}].position_m" for w in request.variables)
            msgs += attachment.variable_errors(base["spacecraft"]["components"][k], placed,
                                               v.choices)
            msgs += [f"{f} does not apply to attachment" for f in unused if f != "choices"]
            choices = tuple(v.choices or ())
            # a panel's id as the document has it (an int id is written as in a path)
            var = Variable(v.path, k, name, choices=choices,
                           targets=tuple(c if c is None or c in attachment.FACES
                                         else components[index_of[c]].id if c in index_of
                                         else c for c in choices))
        elif name in ("material", "shape"):
            allowed = (tuple(materials) if name == "material"
                       else _literal_choices(component, "shape") or ())
            if v.choices is None:
                msgs.append("needs choices")
            else:
                bad = [c for c in v.choices if c not in allowed]
                if bad:
                    what = "not in the material table" if name == "material" else \
                        f"not a {component.kind} shape ({', '.join(allowed)})"
                    msgs += [f"choice {c!r} is {what}" for c in bad]
                if len(set(v.choices)) != len(v.choices):
                    msgs.append("repeated choices")
            msgs += [f"{f} does not apply to {name}" for f in unused if f != "choices"]
            var = Variable(v.path, k, name, choices=tuple(v.choices or ()))
        else:
            frame = v.frame or "body"
            size = (2 if frame == "attachment" else 3) if name == "position_m" else 1
            lo, hi, exclusive = ({"quantity": (*QUANTITY, False),
                                  "thickness_mm": (*THICKNESS_MM, False),
                                  "position_m": (*COORDINATE_M, False)} | SIZES)[name]
            lower, upper, range_errors = _check_range(v, lo, hi, size, name == "quantity",
                                                      exclusive)
            msgs += range_errors
            msgs += [f"{f} does not apply to {name}" for f in unused
                     if f in ("choices", "frame")
                     or (f in ("spacing_m", "polygon") and name != "quantity")]
            if name == "quantity" and v.spacing_m is None and v.polygon is None:
                msgs.append("needs spacing_m or polygon (where its copies go)")
            if v.spacing_m is not None and v.polygon is not None:
                msgs.append("give spacing_m or polygon, not both")
            if name == "thickness_mm":
                wall = getattr(component, "wall", None)
                if wall is not None and getattr(wall, "type", "single") != "single":
                    msgs.append(f"the component's wall is {wall.type}: only a single wall "
                                "has one thickness")
            var = Variable(v.path, k, name, lower=lower, upper=upper,
                           spacing_m=None if v.spacing_m is None else tuple(v.spacing_m),
                           polygon=None if v.polygon is None else (v.polygon.plane, v.polygon.k2),
                           frame=frame)
        if msgs:
            errors += _errors(i, v.path, msgs)
        else:
            out.append(var)
    errors += _polygon_errors(request, out)
    at = {v.path: i for i, v in enumerate(request.variables)}
    errors += [(("variables", at[v.path], "path"), f"{v.path}: {m}")
               for v, m in attachment.combination_errors(base, out, at)]
    if errors:
        raise InputError(errors)
    return DesignSpace(base, tuple(out), materials)


def _polygon_errors(request: SpacecraftOptimisation, variables: list[Variable]) -> list:
    """A polygon is sized by a copy's outer diameter: every decoded document must give it
    (:func:`copy_radius_m`), whatever the other variables set."""
    components = request.document.spacecraft.components
    varied = {(v.index, v.field) for v in variables}
    errors = []
    for i, v in enumerate(request.variables):
        found = _PATH.match(v.path)
        if v.polygon is None or not found or found.group(2) != "quantity":
            continue
        k = next((w.index for w in variables if w.path == v.path), None)
        if k is None:
            continue
        comp = components[k]
        radius = getattr(comp, "radius_m", None) is not None or (k, "radius_m") in varied
        sized = (getattr(comp, "kind", None) == "tank"
                 and (comp.volume_m3 is not None or (k, "volume_m3") in varied)
                 and (comp.wall is not None or (k, "thickness_mm") in varied)
                 and comp.length_m is None and (k, "length_m") not in varied)
        if not (radius or sized):
            errors += _errors(i, v.path, [
                "polygon needs a copy's outer diameter from the document: radius_m, or a "
                "tank sized from volume_m3 with a wall and no length_m"])
    return errors


def copy_radius_m(comp: dict) -> float:
    """A copy's outer radius (m) in a decoded component: ``radius_m``, else a tank's as its kind
    sizes it (services.spacecraft.kinds.tank: the inner radius of ``volume_m3 / quantity``,
    plus the wall)."""
    if comp.get("radius_m") is not None:
        return float(comp["radius_m"])
    inner = inner_radius_for_volume_m(comp["shape"], comp["volume_m3"] / comp.get("quantity", 1))
    return inner + comp["wall"]["thickness_mm"] * 1e-3


def _rounded(x: float) -> float:
    return round(float(x), DECIMALS) + 0.0


def _choice(gene: float, n: int) -> int:
    """An integer gene rounded half up, clamped to [0, n - 1]."""
    return min(max(math.floor(gene + 0.5), 0), n - 1)


def values_of(space: DesignSpace, genes: Sequence[float]) -> tuple:
    """Each variable's value of a gene vector (a choice, an int, a rounded float or a rounded
    [x, y, z]), clamped to its bounds: what a design is (:class:`Design`)."""
    if len(genes) != len(space.bounds()[0]):
        raise ValueError(f"{len(genes)} genes for a design space of {len(space.bounds()[0])}")
    if not all(math.isfinite(float(g)) for g in genes):
        raise ValueError(f"genes must be finite: {list(genes)}")
    out, at = [], 0
    for v in space.variables:
        g = [float(x) for x in genes[at:at + v.size]]
        at += v.size
        if v.choices is not None:
            out.append(v.choices[_choice(g[0], len(v.choices))])
        elif v.field == "quantity":
            out.append(min(max(math.floor(g[0] + 0.5), int(v.lower[0])), int(v.upper[0])))
        elif v.field == "thickness_mm" or v.field in SIZES:
            out.append(_rounded(min(max(g[0], v.lower[0]), v.upper[0])))
        else:
            out.append(tuple(_rounded(min(max(x, a), b)) for x, a, b in zip(g, v.lower, v.upper)))
    return tuple(out)


@dataclass(frozen=True)
class Design:
    """A spacecraft design: its variables' values, in the design space's order. Its key is the
    SHA-256 of their canonical JSON: with the base document (part of the job's cache key) they
    fix the document (:func:`document_of`), so equal keys mean equal documents (a hash, not
    the JSON itself: 28 variables' values exceed the design cache's 200-character key)."""

    values: tuple

    def key(self) -> str:
        text = canonical_json([list(x) if isinstance(x, tuple) else x for x in self.values])
        return hashlib.sha256(text.encode()).hexdigest()


def document_of(space: DesignSpace, values: Sequence) -> dict:
    """The spacecraft document (JSON) of the variables' values (module docstring)."""
    doc = copy.deepcopy(space.base)
    components = doc["spacecraft"]["components"]
    placed: dict[int, dict] = {}
    touched: set[int] = set()  # placed touching their attachment
    for v, value in zip(space.variables, values, strict=True):
        comp = components[v.index]
        if v.field in ("material", "shape"):
            comp[v.field] = value
        elif v.field == "attachment":
            comp["attachment"] = v.targets[v.choices.index(value)]
            touched.add(v.index)
        elif v.field == "quantity":
            comp["quantity"] = int(value)
            placed.setdefault(v.index, {}).update(spacing=v.spacing_m, polygon=v.polygon)
        elif v.field == "thickness_mm":
            comp["wall"] = {**(comp.get("wall") or {"type": "single", "material": None}),
                            "thickness_mm": float(value)}
        elif v.field in SIZES:
            comp[v.field] = float(value)
        elif v.frame == "attachment":
            placed.setdefault(v.index, {})["plane"] = tuple(value)
            touched.add(v.index)
        else:  # position_m, body frame
            placed.setdefault(v.index, {})["centre"] = list(value)
    for v in space.variables:  # a sphere tank has no length, whatever sets it
        comp = components[v.index]
        if comp.get("kind") == "tank" and comp.get("shape") == "sphere":
            comp["length_m"] = None
    for index, how in placed.items():
        centre = how.get("centre")
        if "plane" in how:  # [u, v] in the attachment's plane; its normal set by touching
            comp = components[index]
            given = _given(comp)
            centre = [sum(p[a] for p in given) / len(given) for a in range(3)] if given \
                else [0.0] * 3
            axes = attachment.plane_axes(attachment.normal_axis(comp["attachment"],
                                                                components))
            for a, x in zip(axes, how["plane"]):
                centre[a] = x
        _place(components[index], centre, how.get("spacing"), how.get("polygon"))
    if touched:  # faces first: a panel that moves carries what is attached to it
        order = sorted(touched, key=lambda k: not attachment.on_face(components[k]))
        attachment.touch(doc, order, space.materials, _rounded)
    return doc


def decode(space: DesignSpace, genes: Sequence[float]) -> dict:
    """The spacecraft document (JSON) of a gene vector."""
    return document_of(space, values_of(space, genes))


def _place(comp: dict, centre: list | None, spacing: tuple | None,
           polygon: tuple | None = None) -> None:
    """Set the copies' positions of a component (module docstring)."""
    given = _given(comp)
    centroid = [sum(p[a] for p in given) / len(given) for a in range(3)] if given else [0.0] * 3
    c = centre if centre is not None else centroid
    n = comp.get("quantity", 1)
    if polygon is not None:
        plane, k2 = polygon
        offsets = tank_positions(n, copy_radius_m(comp), plane, k2)
        positions = [[c[a] + float(p[a]) for a in range(3)] for p in offsets]
    elif spacing is not None:
        positions = [[c[a] + (k - (n - 1) / 2) * spacing[a] for a in range(3)] for k in range(n)]
    else:
        positions = [[p[a] - centroid[a] + c[a] for a in range(3)] for p in given] or [list(c)]
    comp["positions_m"] = [[_rounded(x) for x in p] for p in positions]
    comp["position_m"] = None


def _given(comp: dict) -> list:
    return comp.get("positions_m") or ([comp["position_m"]] if comp.get("position_m") else [])


def canonical_json(doc: dict) -> str:
    return json.dumps(doc, sort_keys=True, separators=(",", ":"), allow_nan=False)


def document_key(doc: dict) -> str:
    """The design cache's key of a decoded document: SHA-256 of its canonical JSON."""
    return hashlib.sha256(canonical_json(doc).encode()).hexdigest()


def variable_values(space: DesignSpace, design: Design) -> dict:
    """A design's values by variable path (for a front's rows)."""
    return {v.path: list(x) if isinstance(x, tuple) else x
            for v, x in zip(space.variables, design.values)}
