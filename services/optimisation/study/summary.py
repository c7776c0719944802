"""What a study reports per cell: summary measures of its front (the paper's comparison,
Trisolini et al. 2018, section 6), as JSON rows and CSV, and a ZIP of every cell's front.
Imports no model kernel: the gateway serves these.

Per cell of a tank scenario (:func:`cell_summary`), over the front's designs:

* ``front_size``; ``min_lmf``, ``max_lmf``, ``min_pnp``, ``max_pnp`` (each objective's range;
  also ``min/max_casualty_expectation``, the tanks' E_c);
* ``lmf_gap``: the demisability gap, ``max_lmf - min_lmf``: how much demisability the front
  trades for survivability;
* ``materials``, ``shapes``, ``tanks``: how many front designs have each material, shape and
  tank count of the cell's design space (zeros included);
* ``min_mass_ratio``, ``max_mass_ratio`` (tank assembly over propellant mass);
* ``below_15_j``: designs whose surviving tanks reach the ground with less than 15 J (the
  casualty threshold; a demised tank has 0 J);
* ``hypervolume`` of the front in the unit square (results.hypervolume_of).

Per cell of a spacecraft optimisation input, whatever two or three of its objectives the cell
has (``objectives``, by name): the range on the front of every figure a design is scored by,
objective or not (each front design has them all), so cells with different objectives still
compare:

* ``front_size``, ``objectives``;
* ``min/max_casualty_expectation`` (the whole spacecraft's E_c), ``min/max_pnp`` (PNP of the
  critical components), ``min/max_lmf`` and ``lmf_gap`` (as the tank problem's),
  ``min/max_demisability_index``, ``min/max_harmful_fragments`` (copies landing with 15 J or
  more), ``min/max_components_mass_kg`` (the components' described mass);
* ``composition``: per categorical or quantity variable (its path), how many front designs
  take each of its values (zeros included);
* ``hypervolume`` of the front's objective scores in the unit square or cube
  (quality.unit_hypervolume, the cell's job's own measure; comparable between cells of the
  same objectives only).

A cell that did not complete has its status and no measures.
"""

from __future__ import annotations

import csv
import io
import json
import zipfile
from collections.abc import Mapping, Sequence
from typing import Any

from services.optimisation.quality import unit_hypervolume
from services.optimisation.requests import is_spacecraft
from services.optimisation.results import front_csv, hypervolume_of
from services.optimisation.spacecraft_design.results import front_csv as spacecraft_front_csv

#: impact energy below which a fragment is harmless (J): NASA-STD-8719.14, ESA ESSB-HB-U-002
HARMLESS_ENERGY_J = 15.0

MEASURES = ("front_size", "min_lmf", "max_lmf", "lmf_gap", "min_pnp", "max_pnp",
            "min_casualty_expectation", "max_casualty_expectation", "min_mass_ratio",
            "max_mass_ratio", "below_15_j", "hypervolume")
COUNTS = ("materials", "shapes", "tanks")

#: a spacecraft front design's figures: (measure name, its block in the row, its key there)
FIGURES = (("casualty_expectation", "demise", "casualty_expectation"),
           ("pnp", "survivability", "probability_of_no_penetration"),
           ("lmf", "demise", "liquid_mass_fraction"),
           ("demisability_index", "demise", "demisability_index"),
           ("harmful_fragments", "demise", "harmful_copies"),
           ("components_mass_kg", "check", "mass_kg"))
SPACECRAFT_MEASURES = ("front_size", "objectives",
                       *(f"{end}_{name}" for name, _, _ in FIGURES for end in ("min", "max")),
                       "lmf_gap", "hypervolume")


def _range(values: Sequence) -> tuple[Any, Any]:
    values = [v for v in values if v is not None]
    return (min(values), max(values)) if values else (None, None)


def cell_summary(index: int, cell: Mapping[str, Any], job_id: str | None, status: str,
                 front: Sequence[Mapping] | None, request: Mapping[str, Any]) -> dict:
    """One cell's row (module docstring); ``front`` None when the cell did not complete;
    ``request`` the cell's optimisation input (JSON: a tank scenario or a spacecraft
    optimisation input)."""
    row: dict[str, Any] = {"index": index, "cell": dict(cell), "job_id": job_id,
                           "status": status}
    if is_spacecraft(request):
        return row | spacecraft_measures(front, request)
    return row | tank_measures(front, request["design_space"])


def tank_measures(front: Sequence[Mapping] | None, design_space: Mapping[str, Any]) -> dict:
    """A tank scenario's cell: its front's measures (module docstring)."""
    if front is None:
        return dict.fromkeys(MEASURES) | {name: {} for name in COUNTS}

    def span(field: str) -> tuple[Any, Any]:
        return _range([r.get(field) for r in front])

    min_lmf, max_lmf = span("liquid_mass_fraction")
    min_pnp, max_pnp = span("probability_of_no_penetration")
    min_ec, max_ec = span("casualty_expectation")
    min_ratio, max_ratio = span("mass_ratio")
    tanks = range(design_space["tanks"]["min"], design_space["tanks"]["max"] + 1)
    return {
        "front_size": len(front),
        "min_lmf": min_lmf, "max_lmf": max_lmf,
        "lmf_gap": None if min_lmf is None else max_lmf - min_lmf,
        "min_pnp": min_pnp, "max_pnp": max_pnp,
        "min_casualty_expectation": min_ec, "max_casualty_expectation": max_ec,
        "min_mass_ratio": min_ratio, "max_mass_ratio": max_ratio,
        "below_15_j": sum(1 for r in front if r.get("impact_energy_j") is not None
                          and r["impact_energy_j"] < HARMLESS_ENERGY_J),
        "hypervolume": hypervolume_of([[*r["objectives"], r["constraint_violation"]]
                                       for r in front]),
        "materials": {m: sum(r["material"] == m for r in front)
                      for m in design_space["materials"]},
        "shapes": {s: sum(r["shape"] == s for r in front) for s in design_space["shapes"]},
        "tanks": {str(n): sum(r["tanks"] == n for r in front) for n in tanks},
    }


def spacecraft_measures(front: Sequence[Mapping] | None, request: Mapping[str, Any]) -> dict:
    """A spacecraft optimisation input's cell: its front's measures (module docstring)."""
    if front is None:
        return dict.fromkeys(SPACECRAFT_MEASURES) | {"composition": {}}
    out: dict[str, Any] = {"front_size": len(front), "objectives": list(request["objectives"])}
    for name, block, key in FIGURES:
        out[f"min_{name}"], out[f"max_{name}"] = _range([(r.get(block) or {}).get(key)
                                                         for r in front])
    out["lmf_gap"] = None if out["min_lmf"] is None else out["max_lmf"] - out["min_lmf"]
    out["hypervolume"] = unit_hypervolume([r["objectives"] for r in front])
    out["composition"] = {path: {_key(v): sum(_key(r["variables"][path]) == _key(v)
                                              for r in front) for v in values}
                          for path, values in counted_variables(request).items()}
    return out


def counted_variables(request: Mapping[str, Any]) -> dict[str, list]:
    """The values of each categorical variable (its choices) and quantity variable (min to
    max) of a spacecraft optimisation input, by path: what a front's composition counts."""
    out = {}
    for v in request["variables"]:
        if v.get("choices") is not None:
            out[v["path"]] = list(v["choices"])
        elif v["path"].endswith(".quantity"):
            out[v["path"]] = list(range(int(v["min"]), int(v["max"]) + 1))
    return out


def _key(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def is_spacecraft_row(row: Mapping[str, Any]) -> bool:
    """A spacecraft optimisation input's row (its counts are by variable path)."""
    return "composition" in row


def count_groups(row: Mapping[str, Any]) -> dict[str, Mapping[str, int]]:
    """A row's counts by group: a tank scenario's ``materials``, ``shapes`` and ``tanks``, a
    spacecraft input's ``composition`` by variable path."""
    if is_spacecraft_row(row):
        return dict(row["composition"])
    return {name: row[name] for name in COUNTS}


def summary_csv(rows: Sequence[Mapping], axes: Sequence[str]) -> str:
    """One line per cell: the axes' values, index, job, status, the measures (but one an axis
    names: a study may vary a spacecraft input's ``objectives``) and the counts
    (``<group>.<value>``: ``materials.<name>``, ``shapes.<name>``, ``tanks.<n>``, or a
    spacecraft input's ``<variable path>.<value>``)."""
    measures = [m for m in (SPACECRAFT_MEASURES if any(map(is_spacecraft_row, rows))
                            else MEASURES) if m not in axes]  # objectives: an axis already
    groups = [count_groups(r) for r in rows]
    counts = {name: list(dict.fromkeys(k for g in groups for k in g.get(name, ())))
              for name in dict.fromkeys(n for g in groups for n in g)}
    header = [*axes, "index", "job_id", "status", *measures,
              *(f"{name}.{key}" for name, keys in counts.items() for key in keys)]
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(header)
    for r, g in zip(rows, groups):
        writer.writerow([*(_cell(r["cell"].get(a)) for a in axes), r["index"], r["job_id"],
                         r["status"], *(_cell(r.get(m)) for m in measures),
                         *(_cell(g.get(name, {}).get(key)) for name, keys in counts.items()
                           for key in keys)])
    return out.getvalue()


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    return json.dumps(value) if isinstance(value, (dict, list)) else value


def fronts_zip(rows: Sequence[Mapping], fronts: Sequence[Sequence[Mapping] | None],
               axes: Sequence[str]) -> bytes:
    """``summary.json``, ``summary.csv`` and each completed cell's ``cell-NNN/front.json``,
    ``front.csv`` and ``cell.json`` (its values and job)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("summary.json", json.dumps(list(rows), indent=1, allow_nan=False))
        archive.writestr("summary.csv", summary_csv(rows, axes))
        for row, front in zip(rows, fronts):
            folder = f"cell-{row['index']:03d}"
            archive.writestr(f"{folder}/cell.json", json.dumps(
                {"index": row["index"], "cell": row["cell"], "job_id": row["job_id"],
                 "status": row["status"]}, indent=1))
            if front is not None:
                archive.writestr(f"{folder}/front.json",
                                 json.dumps(list(front), indent=1, allow_nan=False))
                archive.writestr(f"{folder}/front.csv", (spacecraft_front_csv if is_spacecraft_row(row)
                                                         else front_csv)(list(front)))
    return buffer.getvalue()
