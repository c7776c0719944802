"""The field reference of the documentation site, generated from the gateway's OpenAPI document.

``python scripts/field_reference.py --out docs/reference/fields.md`` (``make docs`` runs it)
walks every request body of the API (the spacecraft document, the tank design scenario, the
mission budget and sweeps, studies, materials, and the deprecated old request forms) and writes
one table per request: each field's path, description, unit, range, default, an example and
its type. The descriptions are the OpenAPI document's own (the request models' ``description=``),
so the page and the document say the same. The unit comes from the field name's suffix
(``_km``, ``_mm``, ``_kg_m3``...) or, failing that, from the description; the example is the
field's value in one of the repository's example files (``examples/``), else its default.

:func:`request_fields` is also what ``tests/unit/test_field_reference.py`` reads to require a
description and a unit of every request field.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

ROOT = Path(__file__).resolve().parent.parent

#: The request bodies, in the page's order: (schema, title, endpoints, example files).
REQUESTS = (
    ("SpacecraftDocument", "The spacecraft document",
     "POST /v1/spacecraft-checks, /v1/reentry-analyses, /v1/survivability-analyses, "
     "/v1/casualty-assessments, /v1/reentry-campaigns; `demisurv check|reentry|survivability|"
     "casualty|campaign FILE`",
     ("examples/spacecraft/smallsat.json", "examples/spacecraft/eo-satellite.json",
      "examples/spacecraft/reference.json",
      "examples/environment/environment.json@survivability.environment")),
    ("Scenario", "The tank design scenario",
     "POST /v1/optimisations; `demisurv optimise|evaluate`",
     ("examples/optimisation/reference.json", "examples/optimisation/robust.json",
      "examples/environment/environment.json@environment")),
    ("SpacecraftOptimisation", "A whole-spacecraft optimisation",
     "POST /v1/optimisations; `demisurv optimise`",
     ("examples/optimisation/spacecraft-28.json",)),
    ("StudyRequest", "A parametric study", "POST /v1/studies; `demisurv study`",
     ("examples/studies/small-study.json", "examples/studies/reference-study.json")),
    ("MissionBudgetRequest", "A mission budget", "POST /v1/mission-budgets; `demisurv budget`",
     ()),
    ("MissionSweepRequest", "A mission-sizing sweep", "POST /v1/sweeps", ()),
    ("DesignSpaceSweepRequest", "A design-space sweep", "POST /v1/sweeps", ()),
    ("MaterialIn", "A material", "POST /v1/materials, PUT /v1/materials/{name}",
     ("models/data/materials.json#materials[0]",)),
    ("ReentryConfig", "Deprecated: the re-entry object tree", "POST /v1/reentry-analyses",
     ("examples/reentry/reference.json",)),
    ("CasualtyConfig", "Deprecated: the casualty object tree", "POST /v1/casualty-assessments",
     ("examples/casualty/reference.json",)),
    ("CampaignConfig", "Deprecated: the campaign object tree", "POST /v1/reentry-campaigns",
     ("examples/campaign/aluminium_tank.json", "examples/campaign/reference.json")),
    ("SurvivabilityRequest", "Deprecated: the structure and components request",
     "POST /v1/survivability-analyses", ("examples/survivability/six_tanks.json",
                                         "examples/environment/environment.json@environment")),
)

#: Request schemas documented in their own section: a field of that type links there.
SECTIONS = {name: title for name, title, _, _ in REQUESTS}

#: Units by the field name's suffix (the longest suffix wins).
SUFFIX_UNITS = {
    "_m": "m", "_mm": "mm", "_km": "km", "_kg": "kg", "_s": "s", "_deg": "deg", "_k": "K",
    "_j": "J", "_mpa": "MPa", "_years": "years", "_m2": "m^2", "_m3": "m^3",
    "_km_s": "km/s", "_m_s": "m/s", "_m_s2": "m/s^2", "_kg_m3": "kg/m^3", "_g_cm3": "g/cm^3",
    "_j_kg": "J/kg", "_j_kg_k": "J/(kg K)", "_m2_yr": "1/(m^2 year)", "_sfu": "sfu",
    "_wh": "Wh", "_nms": "N m s", "_rpm": "rpm", "_mm_s": "mm/s", "_deg_per_year": "deg/year",
    "_per_km2": "1/km^2", "_w": "W", "_am2": "A m^2", "_kg_m2": "kg/m^2", "_ah": "Ah",
    "_v": "V",
}

#: Units a description may name (a dimensional field whose name has no unit suffix), and the
#: words that mark a number as dimensionless.
DESCRIPTION_UNITS = (
    "kg/m^3", "g/cm^3", "J/(kg K)", "J/kg", "km/s", "m/s", "m^2", "m^3", "MPa", "km", "mm",
    "kg", "deg", "sfu", "years", "year", "m", "s", "K", "J", "HB",
)
DIMENSIONLESS = ("dimensionless", "count", "calendar year")
#: a campaign distribution's parameters take the unit of the field their path names
FIELD_UNIT = "the field's unit"
_UNIT_RE = re.compile(r"(?:^|[\s,(])(" + "|".join(re.escape(u) for u in DESCRIPTION_UNITS)
                      + r")(?=$|[\s,;).])")


@dataclass(frozen=True)
class FieldRow:
    """One field of a request body, as the reference shows it."""

    request: str
    path: str
    type: str
    numeric: bool
    unit: str | None
    range: str
    default: str
    description: str | None
    example: str
    deprecated: bool = False


def openapi_document() -> dict:
    """The gateway's OpenAPI document, built from the app (the same as openapi/openapi.json,
    which a test keeps in step)."""
    from api.main import create_app
    from services.platform.settings import Settings

    return create_app(Settings()).openapi()


def unit_of(name: str, description: str | None, numeric: bool) -> str | None:
    """A field's unit: by its name's suffix, else named in its description; "-" for a number
    the description calls dimensionless or a count; None when neither says."""
    for size in range(4, 0, -1):
        suffix = "_" + "_".join(name.split("_")[-size:])
        if len(name.split("_")) > size and suffix in SUFFIX_UNITS:
            return SUFFIX_UNITS[suffix]
    if not numeric:
        return None
    text = description or ""
    if any(word in text for word in DIMENSIONLESS):
        return "-"
    if FIELD_UNIT in text or "unit of the field" in text:
        return "the path's"
    match = _UNIT_RE.search(text)
    return match.group(1) if match else None


def _resolve(schemas: dict, node: dict) -> tuple[str | None, dict]:
    ref = node.get("$ref")
    if ref:
        name = ref.rsplit("/", 1)[-1]
        return name, schemas[name]
    return None, node


def _branches(schemas: dict, node: dict) -> list[dict]:
    """The non-null alternatives of a node (anyOf/oneOf/allOf of one)."""
    for key in ("anyOf", "oneOf"):
        if key in node:
            return [b for b in node[key] if b.get("type") != "null"]
    if "allOf" in node and len(node["allOf"]) == 1:
        return node["allOf"]
    return [node]


def _type_name(schemas: dict, node: dict) -> str:
    parts = []
    for branch in _branches(schemas, node):
        name, target = _resolve(schemas, branch)
        if name:
            parts.append(f"[{SECTIONS[name]}](#{anchor(name)})" if name in SECTIONS else name)
        elif ("oneOf" in target or "anyOf" in target) and "type" not in target:
            parts.append(_type_name(schemas, target))
        elif "const" in target:
            parts.append(json.dumps(target["const"]))
        elif "enum" in target:
            parts.append(" \\| ".join(json.dumps(v) for v in target["enum"]))
        elif target.get("type") == "array":
            items = target.get("prefixItems")
            if items:
                parts.append(f"[{', '.join(_type_name(schemas, i) for i in items)}]")
            else:
                inner = _type_name(schemas, target.get("items", {}))
                # items that may be null: "list of (string or null)", not "... or null or null"
                parts.append(f"list of ({inner})" if inner.endswith(" or null")
                             else f"list of {inner}")
        elif target.get("type") == "object" and "additionalProperties" in target:
            extra = target["additionalProperties"]
            parts.append("map of " + (_type_name(schemas, extra) if isinstance(extra, dict)
                                      else "any"))
        else:
            parts.append(target.get("type", "any"))
    nullable = any(b.get("type") == "null" for b in node.get("anyOf", []))
    return " \\| ".join(dict.fromkeys(parts)) + (" or null" if nullable else "")


def _numeric(schemas: dict, node: dict) -> bool:
    """A number, or a list of numbers (an id that may be an integer or a string is not)."""
    branches = _branches(schemas, node)
    if any(_resolve(schemas, b)[1].get("type") == "string" for b in branches):
        return False
    for branch in branches:
        _, target = _resolve(schemas, branch)
        kind = target.get("type")
        if kind in ("number", "integer"):
            return True
        if kind == "array":
            items = target.get("prefixItems") or [target.get("items", {})]
            if any(_numeric(schemas, i) for i in items):
                return True
    return False


def _bounds(target: dict) -> str:
    lo = ("> " if "exclusiveMinimum" in target else ">= ",
          target.get("exclusiveMinimum", target.get("minimum")))
    hi = ("< " if "exclusiveMaximum" in target else "<= ",
          target.get("exclusiveMaximum", target.get("maximum")))
    text = [f"{op}{value:g}" for op, value in (lo, hi) if value is not None]
    return ", ".join(text)


def _range(schemas: dict, node: dict) -> str:
    out = []
    for branch in _branches(schemas, node):
        _, target = _resolve(schemas, branch)
        text = _bounds(target)
        if target.get("type") == "array":
            items = target.get("prefixItems") or [target.get("items", {})]
            inner = {_range(schemas, i) for i in items} - {""}
            sizes = [f"{k} {target[k]}" for k in ("minItems", "maxItems") if k in target]
            text = "; ".join(filter(None, [", ".join(sorted(inner)) and
                                           "each " + ", ".join(sorted(inner)),
                                           ", ".join(s.replace("minItems", "at least")
                                                     .replace("maxItems", "at most")
                                                     for s in sizes) + (" items" if sizes
                                                                         else "")]))
        if "maxLength" in target and target.get("maxLength") != 200:
            text = f"at most {target['maxLength']} characters"
        if text:
            out.append(text)
    return "; ".join(dict.fromkeys(out))


def _variants(schemas: dict, node: dict) -> Iterator[tuple[str | None, dict]]:
    """The object schemas a node may be, each with its label when it is one of several: the
    component kind (``kind=tank``) or the wall type (``honeycomb``)."""
    branches = _branches(schemas, node)
    for branch in branches:
        name, target = _resolve(schemas, branch)
        if name in SECTIONS:
            continue
        if ("oneOf" in target or "anyOf" in target) and "properties" not in target:
            yield from _variants(schemas, target)
        elif "properties" in target:
            props = target["properties"]
            label = None
            if len(branches) > 1:
                kind = props.get("kind", {}).get("const")
                wall = props.get("type", {})
                label = f"kind={kind}" if kind else wall.get("const") or (wall.get("enum") or [None])[0]
            yield label, target


def _children(schemas: dict, node: dict) -> Iterator[tuple[str, dict]]:
    """The object schemas under a field, each with the path step that reaches it: ``[]`` or
    ``[kind=tank]`` (list items), ``{name}`` (map values), ``<honeycomb>`` (a variant)."""
    for branch in _branches(schemas, node):
        name, target = _resolve(schemas, branch)
        if name in SECTIONS:
            continue
        if target.get("type") == "array" and "items" in target:
            for label, sub in _variants(schemas, target["items"]):
                yield f"[{label or ''}]", sub
        elif target.get("type") == "object" and isinstance(target.get("additionalProperties"),
                                                           dict):
            for label, sub in _variants(schemas, target["additionalProperties"]):
                yield "{name}" + (f"<{label}>" if label else ""), sub
    for label, sub in _variants(schemas, node):
        yield (f"<{label}>" if label else ""), sub


def _example_values(document: Any, path: list[str]) -> Iterator[Any]:
    """Values at a reference path (``a.b[].c``, ``x[kind=tank].y``, ``m{name}.z``) in one
    example document."""
    if not path:
        yield document
        return
    step, rest = path[0], path[1:]
    match = re.fullmatch(r"([^\[{<]*)((?:\[[^\]]*\]|\{name\}|<[^>]*>)*)", step)
    key, selectors = match.group(1), re.findall(r"\[[^\]]*\]|\{name\}|<[^>]*>", match.group(2))
    values = [document]
    if key:
        values = [v[key] for v in values if isinstance(v, dict) and key in v]
    for sel in selectors:
        nxt = []
        for v in values:
            if sel.startswith("[") and isinstance(v, list):
                # [kind=tank]: a component kind; [mass]: a variant told by its "type"
                field, eq, want = sel[1:-1].partition("=")
                field, want = (field, want) if eq else ("type", field)
                nxt += [i for i in v if not want or (isinstance(i, dict) and i.get(field) == want)]
            elif sel == "{name}" and isinstance(v, dict):
                nxt += list(v.values())
            elif sel.startswith("<") and isinstance(v, dict):
                if v.get("type", "single") == sel[1:-1]:
                    nxt.append(v)
        values = nxt
    for v in values:
        yield from _example_values(v, rest)


def _load_example(spec: str) -> Any:
    """An example file, ``file#pointer`` a part of it, ``file@a.b`` it placed at a.b of a
    request (the user environment file as a scenario's ``environment``)."""
    spec, _, at = spec.partition("@")
    file, _, pointer = spec.partition("#")
    data = json.loads((ROOT / file).read_text())
    for step in filter(None, re.split(r"\.|(?=\[)", pointer)):
        data = data[int(step[1:-1])] if step.startswith("[") else data[step]
    for key in reversed(at.split(".") if at else []):
        data = {key: data}
    return data


def _short(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _fields(schemas: dict, request: str, tokens: list[str], target: dict, examples: list,
            deprecated: bool, seen: tuple) -> Iterator[FieldRow]:
    required = set(target.get("required", ()))
    for name, node in target.get("properties", {}).items():
        path = ".".join(tokens + [name])
        description = node.get("description")
        numeric = _numeric(schemas, node)
        default = node.get("default", "(required)" if name in required else None)
        example = _first_example(examples, tokens + [name])
        if example is None:
            # the same field of any component kind or wall variant (a sphere's radius_m for a
            # shape's), not of another "type" of item (a clearance's min_m is no box corner)
            loose = [re.sub(r"\[[^\]=]*=[^\]]*\]", "[]", re.sub(r"<[^>]*>", "", t))
                     for t in tokens]
            example = _first_example(examples, loose + [name])
        if example is None and "examples" in node:
            example = node["examples"][0]
        if example is None and default not in (None, "(required)"):
            example = default
        yield FieldRow(
            request=request, path=path, type=_type_name(schemas, node), numeric=numeric,
            unit=unit_of(name, description, numeric), range=_range(schemas, node),
            # an optional field whose schema gives no default defaults to null (the document
            # leaves null defaults out)
            default="null" if default is None else (default if default == "(required)"
                                                    else _short(default)),
            description=description, example="" if example is None else _short(example),
            deprecated=deprecated)
        for step, sub in _children(schemas, node):
            key = id(sub)
            if key in seen:
                continue
            yield from _fields(schemas, request, tokens + [name + step], sub, examples,
                               deprecated, seen + (key,))


def _first_example(examples, path: list[str]):
    """The first value of ``path`` in the example documents that reads as one cell: a scalar
    or a short flat list."""
    for document in examples:
        found = [v for v in _example_values(document, path)
                 if not isinstance(v, (dict, list))
                 or (isinstance(v, list) and len(v) <= 6
                     and not any(isinstance(i, (dict, list)) for i in v))]
        if found:
            return found[0]
    return None


def request_fields(document: dict | None = None) -> list[FieldRow]:
    """Every field of every request body, depth first, as the page lists them."""
    document = document or openapi_document()
    schemas = document["components"]["schemas"]
    rows: list[FieldRow] = []
    for name, _title, _endpoints, example_files in REQUESTS:
        examples = [_load_example(f) for f in example_files]
        if name == "StudyRequest":
            examples = examples + [{"base": e} for e in
                                   [_load_example("examples/optimisation/reference.json")]]
        target = schemas[name]
        rows += _fields(schemas, name, [], target, examples, name in DEPRECATED, (id(target),))
    return rows


#: the old request forms, kept working and marked deprecated in the OpenAPI document
DEPRECATED = ("ReentryConfig", "CasualtyConfig", "CampaignConfig", "SurvivabilityRequest")


def anchor(name: str) -> str:
    return name.lower()


def _cell(text: str, code: bool = False) -> str:
    """Text for a table cell: pipes escaped (once) and, outside a code span, < > & as
    entities, so that a description's ``<id>`` is text, not a tag."""
    if not code:
        text = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return text.replace("|", "\\|").replace("\n", " ") if "\\|" not in text else text


def render(rows: list[FieldRow], document: dict) -> str:
    schemas = document["components"]["schemas"]
    # the page's tables are wide: Material's front matter hides the side bars
    out = ["---", "hide:", "  - navigation", "  - toc", "---", "", "# Field reference", "",
           "Every field of every request, generated from the gateway's OpenAPI document "
           "(`scripts/field_reference.py`, run by `make docs`): the descriptions are the "
           "OpenAPI document's, the unit comes from the field name's suffix (`_km`, `_mm`, "
           "`_kg_m3`, ...) or its description, and the example is the field's value in one of "
           "the repository's example files (else its default). A path reads as in the "
           "campaign paths: `a.b` a nested field, `[]` any item of a list, `[kind=tank]` a "
           "component of that kind, `{name}` any entry of a map, `<honeycomb>` a wall of that "
           "type. \"-\" as a unit: a dimensionless number or a count.", "",
           "Ranges are the schema's: a value outside is refused with a 422 naming the field. "
           "Some rules a schema cannot express (a component that must fit inside the "
           "structure, a tank wall thinner than its pressure needs) are checked after it and "
           "named the same way; see [Spacecraft documents](../howto/spacecraft.md).", "",
           "Requests: " + ", ".join(f"[{title}](#{anchor(name)})" for name, title, _, _ in REQUESTS)
           + ".", ""]
    for name, title, endpoints, example_files in REQUESTS:
        out += [f"## {title} {{#{anchor(name)}}}", ""]
        if name in DEPRECATED:
            out += ["!!! warning \"Deprecated\"",
                    "    This old request form still works and gives the same results as the "
                    "spacecraft document, which replaces it.", ""]
        out += [f"Used by: {endpoints}. Schema `{name}`"
                + (f"; examples from {', '.join('`' + re.split('[#@]', f)[0] + '`' for f in example_files)}"
                   if example_files else "") + ".", ""]
        doc = schemas[name].get("description")
        if doc:
            out += [" ".join(doc.split()), ""]
        out += ["| field | description | unit | range | default | example | type |",
                "|---|---|---|---|---|---|---|"]
        for row in rows:
            if row.request != name:
                continue
            out.append("| " + " | ".join([
                f"`{row.path}`", _cell(" ".join((row.description or "").split())),
                row.unit or "", _cell(row.range),
                f"`{_cell(row.default, code=True)}`" if row.default not in ("", "(required)")
                else row.default,
                f"`{_cell(row.example, code=True)}`" if row.example else "", _cell(row.type)]) + " |")
        out.append("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="scripts/field_reference.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", help="write here (default: stdout)")
    args = parser.parse_args(argv)
    document = openapi_document()
    text = render(request_fields(document), document)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
