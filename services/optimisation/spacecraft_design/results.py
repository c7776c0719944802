"""A spacecraft optimisation's front as an engineer reads it: the CSV of every front design's
variables, scores and violations, and each design's spacecraft document (what it is built
from, and what re-entry, survivability and casualty requests re-analyse). Imports no model
kernel: the gateway serves them."""

from __future__ import annotations

import copy
import csv
import io

from services.spacecraft.document import SpacecraftDocument


def _flat(name: str, value) -> dict:
    if isinstance(value, dict):  # a box's corners: name.min.x ...
        return {k: x for key, v in value.items() for k, x in _flat(f"{name}.{key}", v).items()}
    if isinstance(value, list):  # a position: [x, y, z], or [u, v] along an attachment
        return {f"{name}.{axis}": x for axis, x in zip("uv" if len(value) == 2 else "xyz",
                                                          value)}
    return {name: value}


def _unit_suffix(unit: str) -> str:
    return "" if unit == "dimensionless" else f"_{unit}"


def margin_columns(margin: dict) -> dict:
    """One constraint's margin (:mod:`.margins`) as columns named after its violation's key:
    ``<key>.value_<unit>``, ``<key>.limit_<unit>`` and ``<key>.margin`` (relative; positive
    inside the limit)."""
    name, unit = margin["constraint"], _unit_suffix(margin["unit"])
    return (_flat(f"{name}.value{unit}", margin["value"])
            | _flat(f"{name}.limit{unit}", margin["limit"])
            | {f"{name}.margin": margin["margin"]})


def robust_columns(robust: dict) -> dict:
    """A robust design's statistics over its samples as columns (:mod:`.robust`): the demise
    probability and E_c's 95th percentile with their 95 % intervals, E_c's mean, the
    probability that E_c exceeds 1e-4, and the sample count."""
    low, high = robust["demise_probability_interval"]
    p95_low, p95_high = robust["casualty_expectation_p95_interval"]
    return {"demise_probability": robust["demise_probability"], "demise_probability_low": low,
            "demise_probability_high": high,
            "casualty_expectation_p95": robust["casualty_expectation_p95"],
            "casualty_expectation_p95_low": p95_low, "casualty_expectation_p95_high": p95_high,
            "casualty_expectation_mean": robust["casualty_expectation"]["mean"],
            "probability_above_limit": robust["probability_above_limit"],
            "robust_samples": robust["samples"]}


def front_row_columns(row: dict) -> dict:
    """One front design as flat columns: its variables (by path), the objectives' scores, the
    violation, E_c, PNP, LMF, the demisability index, the harmful copies, the components'
    mass, with robust design the statistics over the samples (:func:`robust_columns`), and
    each constraint's value, limit and margin."""
    out = {"design": row["design_key"]}
    for path, value in row["variables"].items():
        out |= _flat(path, value)
    for k, score in enumerate(row["objectives"]):
        out[f"objective_{k + 1}"] = score
    demise, surv = row.get("demise") or {}, row.get("survivability") or {}
    out |= {"constraint_violation": row["constraint_violation"],
            "casualty_expectation": demise.get("casualty_expectation"),
            "probability_of_no_penetration": surv.get("probability_of_no_penetration"),
            "liquid_mass_fraction": demise.get("liquid_mass_fraction"),
            "demisability_index": demise.get("demisability_index"),
            "harmful_copies": demise.get("harmful_copies"),
            "components_mass_kg": row["check"].get("mass_kg"),
            # the step-halving check of the design's re-entry (MODELS.md 3.9)
            "demise_converged": (row.get("demise_convergence") or {}).get("passed")}
    if row.get("robust"):
        out |= robust_columns(row["robust"])
    for margin in row.get("margins") or ():  # a front stored before margins has none
        out |= margin_columns(margin)
    return out


def front_csv(front: list[dict]) -> str:
    rows = [front_row_columns(r) for r in front]
    columns = list(dict.fromkeys(c for r in rows for c in r)) or ["design"]
    out = io.StringIO()
    writer = csv.DictWriter(out, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()


def front_document(row: dict, k: int, where: str) -> dict:
    """Design ``k`` of a front as its spacecraft document (validated as a request would be),
    named after the run it comes from."""
    data = copy.deepcopy(row["document"])
    name = data["spacecraft"].get("name") or "spacecraft"
    data["spacecraft"]["name"] = f"{name}: design {k} of the front of {where}"
    return SpacecraftDocument.model_validate(data).model_dump(mode="json", by_alias=True,
                                                              exclude_none=True)
