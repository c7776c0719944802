"""What a study reports per cell: summary measures of its front (the paper's comparison,
Trisolini et al. 2018, section 6), as JSON rows and CSV, and a ZIP of every cell's front.
Imports no model kernel: the gateway serves these.

Per cell (:func:`cell_summary`), over the front's designs:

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

A cell that did not complete has its status and no measures.
"""

from __future__ import annotations

import csv
import io
import json
import zipfile
from collections.abc import Mapping, Sequence
from typing import Any

from services.optimisation.results import front_csv, hypervolume_of

#: impact energy below which a fragment is harmless (J): NASA-STD-8719.14, ESA ESSB-HB-U-002
HARMLESS_ENERGY_J = 15.0

MEASURES = ("front_size", "min_lmf", "max_lmf", "lmf_gap", "min_pnp", "max_pnp",
            "min_casualty_expectation", "max_casualty_expectation", "min_mass_ratio",
            "max_mass_ratio", "below_15_j", "hypervolume")
COUNTS = ("materials", "shapes", "tanks")


def _range(front: Sequence[Mapping], field: str) -> tuple[float | None, float | None]:
    values = [r[field] for r in front if r.get(field) is not None]
    return (min(values), max(values)) if values else (None, None)


def cell_summary(index: int, cell: Mapping[str, Any], job_id: str | None, status: str,
                 front: Sequence[Mapping] | None, design_space: Mapping[str, Any]) -> dict:
    """One cell's row (module docstring); ``front`` None when the cell did not complete."""
    row: dict[str, Any] = {"index": index, "cell": dict(cell), "job_id": job_id,
                           "status": status}
    if front is None:
        return row | dict.fromkeys(MEASURES) | {name: {} for name in COUNTS}
    min_lmf, max_lmf = _range(front, "liquid_mass_fraction")
    min_pnp, max_pnp = _range(front, "probability_of_no_penetration")
    min_ec, max_ec = _range(front, "casualty_expectation")
    min_ratio, max_ratio = _range(front, "mass_ratio")
    tanks = range(design_space["tanks"]["min"], design_space["tanks"]["max"] + 1)
    return row | {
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


def summary_csv(rows: Sequence[Mapping], axes: Sequence[str]) -> str:
    """One line per cell: the axes' values, index, job, status, the measures and the counts
    (``materials.<name>``, ``shapes.<name>``, ``tanks.<n>``)."""
    counts = {name: list(dict.fromkeys(k for r in rows for k in r[name])) for name in COUNTS}
    header = [*axes, "index", "job_id", "status", *MEASURES,
              *(f"{name}.{key}" for name in COUNTS for key in counts[name])]
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(header)
    for r in rows:
        writer.writerow([*(_cell(r["cell"].get(a)) for a in axes), r["index"], r["job_id"],
                         r["status"], *(_cell(r[m]) for m in MEASURES),
                         *(_cell(r[name].get(key)) for name in COUNTS for key in counts[name])])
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
                archive.writestr(f"{folder}/front.csv", front_csv(list(front)))
    return buffer.getvalue()
