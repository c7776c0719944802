"""A parametric study: one optimisation per cell of a grid of optimisation inputs, compared
(issue 14). Its schema, its cells and the checks a schema cannot express. Imports no model
kernel: the gateway validates with it.

A study (:class:`StudyRequest`)::

    {"base": <scenario>,
     "axes": {"spacecraft.mass_kg": [500, 1000, 2000, 4000],
              "mission.lifetime_years": [3, 5, 7, 10],
              "design_space.tanks.max": [3, 4, 6]}}

``base`` is what ``POST /v1/optimisations`` takes (:data:`~services.optimisation.requests
.OptimisationRequest`): a tank scenario, or a spacecraft optimisation input
(``"kind": "spacecraft"``), told apart the same way. ``axes`` maps a field of the base, by its
path, to the values it takes; the cells are their cartesian product, in axis order (the last
axis varies fastest). Instead of ``axes``, ``cells`` lists the cells explicitly, each a map of
paths to values (``[{"mission.lifetime_years": 3}, {"mission.lifetime_years": 5,
"spacecraft.mass_kg": 500}]``). Every other field of a cell's input is the base's.

Paths (:func:`field_address`): the field names of the input's JSON joined by dots, as a request
spells them (``mission.lifetime_years``, ``document.reentry.reentry_year``,
``optimiser.seed``); a list's item is selected in brackets, by its ``id`` when the list's items
have one (``document.spacecraft.components[tanks].material``, as the design-space paths name a
component), else by its index from 0 (``constraints[0].max``, ``variables[2].max``,
``objectives[1]``). A path may end on a block or a list: the value replaces it whole. Within
the base's own JSON (every default written), each part but the last must exist and hold fields
or items; the last must be a field of its block (any key of a free map such as ``resolution``:
the schema judges it). ``kind`` is not a path: every cell is an input of the base's kind.

Rules (each an :class:`~services.platform.errors.InputError` naming the field): a path must name
a field of the base (``axes.<path>``, or ``cells[i].<path>``); an axis needs at least one
value; exactly one of ``axes`` and ``cells``; at most ``max_cells`` cells (a deployment
setting); each cell's input must pass its schema and the checks of a standalone optimisation
(:func:`check_cells` with the gateway's check), errors named ``cells[i].<field>`` with the
cell's values in the message.
"""

from __future__ import annotations

import copy
import itertools
import json
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel, Field, TypeAdapter, ValidationError

from models.materials import Material
from services.optimisation.requests import OptimisationRequest
from services.optimisation.scenario import Scenario, StrictModel
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.platform.errors import InputError, pydantic_errors

AxisValues = Annotated[list[Any], Field(min_length=1)]
_INPUT = TypeAdapter(OptimisationRequest)
#: an optimisation input a study varies: a tank scenario or a spacecraft optimisation input
Input = Scenario | SpacecraftOptimisation


class StudyRequest(StrictModel):
    """A base optimisation input and the axes (or cells) that vary it; see the module
    docstring."""

    base: OptimisationRequest = Field(
        Scenario(),
        description="the optimisation input every cell varies: a tank scenario, or a "
                    "spacecraft optimisation input (\"kind\": \"spacecraft\"), as POST "
                    "/v1/optimisations takes it (default: the reference tank scenario)")
    axes: dict[str, AxisValues] = Field(
        default_factory=dict, description="field path -> its values; the cells are the "
        "cartesian product (last axis fastest). A path joins the input's JSON field names "
        "with dots and selects a list's item in brackets, by id where the items have one "
        "(document.spacecraft.components[tanks].material), else by index from 0 "
        "(constraints[0].max)")
    cells: Annotated[list[dict[str, Any]], Field(min_length=1)] | None = Field(
        None, description="instead of axes: the cells, each a map of field paths (as axes) "
                          "to values")
    name: Annotated[str, Field(max_length=200)] | None = Field(None, description="a name for the study")


@dataclass(frozen=True)
class Cell:
    """One cell: its values by path (as given) and its optimisation input."""

    index: int
    values: dict[str, Any]
    request: Input


#: one part of a path: a field name, then an optional item selector in brackets
_PART = re.compile(r"^([^.\[\]]+)(?:\[([^\[\]]+)\])?$")


def _json_name(model: BaseModel, name: str) -> str | None:
    """The attribute of ``model``'s field spelt ``name`` in its JSON (its alias, else its
    name), or None."""
    for attribute, info in type(model).model_fields.items():
        if (info.alias or attribute) == name:
            return attribute
    return None


def _known(model: BaseModel) -> str:
    return ", ".join(info.alias or a for a, info in type(model).model_fields.items())


def field_address(base: BaseModel, path: str) -> list[str | int]:
    """The keys and indices of ``path`` in ``base``'s JSON (by alias); ValueError saying why
    the path names no field of ``base`` (module docstring)."""
    if path == "kind" and "kind" in type(base).model_fields:
        raise ValueError("the kind is the base's: a study's cells are all inputs of one kind")
    node: Any = base
    address: list[str | int] = []
    parts = path.split(".")
    for depth, part in enumerate(parts):
        where = ".".join(parts[:depth]) or "the input"
        found = _PART.match(part)
        if not found:
            raise ValueError(f"unknown scenario field: {part!r} is not a field name with an "
                             "optional [id] or [index]")
        name, selector = found.groups()
        if isinstance(node, BaseModel):
            attribute = _json_name(node, name)
            if attribute is None:
                raise ValueError(f"unknown scenario field: {where} has no field {name!r} "
                                 f"(known: {_known(node)})")
            node = getattr(node, attribute)
        elif isinstance(node, Mapping):  # a free map: a key it lacks may be added last
            if name not in node and (depth < len(parts) - 1 or selector is not None):
                raise ValueError(f"unknown scenario field: {where} has no key {name!r}")
            node = node.get(name)
        elif isinstance(node, (list, tuple)):
            raise ValueError(f"unknown scenario field: {where} is a list: select its item in "
                             f"brackets ({where}[{_selector_kind(node)}])")
        else:
            raise ValueError(f"unknown scenario field: {where} is a value, not a block with "
                             "fields")
        address.append(name)
        if selector is not None:
            node, index = _item(node, selector, ".".join(parts[:depth] + [name]))
            address.append(index)
        if depth < len(parts) - 1 and node is None:
            raise ValueError(f"unknown scenario field: {'.'.join(parts[:depth + 1])} is null "
                             "in the base: give the whole block as the value")
    return address


def _has_ids(items: list | tuple) -> bool:
    return bool(items) and all(isinstance(x, BaseModel) and "id" in type(x).model_fields
                               for x in items)


def _selector_kind(items: list | tuple) -> str:
    return "<id>" if _has_ids(items) else "<index>"


def _item(items: Any, selector: str, where: str) -> tuple[Any, int]:
    """The item ``selector`` names in the list ``items`` (by id where the items have one,
    else by index) and its index."""
    if not isinstance(items, (list, tuple)):
        raise ValueError(f"unknown scenario field: {where} is not a list: nothing to select "
                         f"[{selector}] in")
    if not items:
        raise ValueError(f"unknown scenario field: {where} is empty in the base: give the "
                         "whole list as the value")
    if _has_ids(items):
        ids = [str(x.id) for x in items]
        if selector not in ids:
            raise ValueError(f"unknown scenario field: {where} has no item with id "
                             f"{selector!r} (ids: {', '.join(ids)})")
        return items[ids.index(selector)], ids.index(selector)
    if not selector.isdigit() or int(selector) >= len(items):
        raise ValueError(f"unknown scenario field: {where} has {len(items)} items, selected "
                         f"by index 0 to {len(items) - 1}, not [{selector}]")
    return items[int(selector)], int(selector)


def path_error(base: BaseModel, path: str) -> str | None:
    """Why ``path`` names no field of ``base`` (None when it does)."""
    try:
        field_address(base, path)
    except ValueError as exc:
        return str(exc)
    return None


def cell_count(request: StudyRequest) -> int:
    if request.cells is not None:
        return len(request.cells)
    return math.prod(len(values) for values in request.axes.values())


def cell_values(request: StudyRequest, max_cells: int) -> list[dict[str, Any]]:
    """Each cell's values by path, in order; InputError for paths that name no field of the
    base or overlap (one inside another: which would win?), both or neither of axes and
    cells, and more than ``max_cells`` cells."""
    if request.cells is not None and request.axes:
        raise InputError("give either axes (a cartesian product) or cells (an explicit list), "
                         "not both", loc=("cells",))
    if request.cells is None and not request.axes:
        raise InputError("a study needs at least one axis (or an explicit list of cells)",
                         loc=("axes",))
    if request.cells is not None:
        errors = [(("cells", i, *loc), error) for i, cell in enumerate(request.cells)
                  for loc, error in _path_errors(request.base, list(cell))]
    else:
        errors = [(("axes", *loc), error)
                  for loc, error in _path_errors(request.base, list(request.axes))]
    if errors:
        raise InputError(errors)
    count = cell_count(request)
    if count > max_cells:
        field = "cells" if request.cells is not None else "axes"
        raise InputError(f"the study has {count} cells; at most {max_cells} are accepted "
                         "(setting DEMISURV_MAX_STUDY_CELLS)", loc=(field,))
    if request.cells is not None:
        return [dict(cell) for cell in request.cells]
    paths = list(request.axes)
    return [dict(zip(paths, combination))
            for combination in itertools.product(*request.axes.values())]


def _path_errors(base: BaseModel, paths: list[str]) -> list[tuple[tuple, str]]:
    """((path,), why) of each path that names no field of ``base`` or lies inside another."""
    errors, addresses = [], {}
    for path in paths:
        try:
            addresses[path] = field_address(base, path)
        except ValueError as exc:
            errors.append(((path,), str(exc)))
    for path, address in addresses.items():
        outer = [p for p, a in addresses.items()
                 if p != path and len(a) < len(address) and address[:len(a)] == a]
        if outer:
            errors.append(((path,), f"lies inside {outer[0]}, which the same cell sets: give "
                                    "one of them"))
    return errors


def set_path(document: dict, address: list[str | int], value: Any) -> None:
    """Set a field of an input's JSON by its address (:func:`field_address`, checked against
    the base whose full dump ``document`` is)."""
    *blocks, last = address
    for block in blocks:
        document = document[block]
    document[last] = copy.deepcopy(value)


def describe(values: Mapping[str, Any]) -> str:
    return json.dumps(values, separators=(", ", ": "))


def expand(request: StudyRequest, max_cells: int) -> list[Cell]:
    """The study's cells with their validated inputs, each of the base's kind; InputError
    naming every bad field (``cells[i].<field>`` for a cell whose input the schema refuses)."""
    base = request.base.model_dump(mode="json", by_alias=True)
    cells, errors = [], []
    for index, values in enumerate(cell_values(request, max_cells)):
        document = copy.deepcopy(base)
        for path, value in values.items():
            set_path(document, field_address(request.base, path), value)
        try:
            # through the union (kind is no path: the base's kind), as the endpoint's body is
            cells.append(Cell(index, values, _INPUT.validate_python(document)))
        except ValidationError as exc:
            errors += [(("cells", index, *loc), f"{message} (cell {describe(values)})")
                       for loc, message in pydantic_errors(exc)]
    if errors:
        raise InputError(errors)
    return cells


def check_cells(cells: list[Cell], materials: Mapping[str, Material],
                check: Callable[[Input, Mapping[str, Material]], None]) -> None:
    """``check(input, materials)`` of every cell (the gateway's check of a standalone
    optimisation, :func:`services.job_checks.check_optimisation` with the deployment's
    settings); InputError naming ``cells[i].<field>``."""
    errors = []
    for cell in cells:
        try:
            check(cell.request, materials)
        except InputError as exc:
            errors += [(("cells", cell.index, *loc), f"{message} (cell {describe(cell.values)})")
                       for loc, message in exc.errors]
    if errors:
        raise InputError(errors)


def study_axes(cells: list[Mapping[str, Any]]) -> list[str]:
    """The paths that vary across the study, in the order they were given (read from the
    cells: a PostgreSQL jsonb document, such as the stored request, does not keep its keys'
    order)."""
    paths: list[str] = []
    for cell in cells:
        paths += [p for p in cell if p not in paths]
    return paths
