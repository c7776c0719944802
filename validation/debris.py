"""Check 4: demise of recovered debris, the Delta II second stage of January 1997.

Its stainless steel propellant tank, titanium pressurant sphere and thrust chamber reached the
ground in Texas. The configuration (``data/delta2_1997.json``: every dimension with its
source or marked as an assumption) is run through the re-entry service
(services.analyses.reentry.run.run_reentry); the check is that the model predicts each object's
survival, with the retained mass and impact energy reported.
"""

from __future__ import annotations

import math

from models.materials import material_table
from services.analyses.reentry.run import run_reentry
from services.analyses.reentry.schema import ReentryConfig
from validation.common import read_json
from validation.report import QUALITATIVE, row, section, table


def _thickness_mm(obj: dict, density: float) -> float:
    """Uniform wall that gives the object's mass: t = m / (rho A) (thin wall)."""
    r = obj["radius_m"]
    if obj["shape"] == "sphere":
        area = 4.0 * math.pi * r ** 2
    else:  # closed cylinder: side and both ends
        area = 2.0 * math.pi * r * obj["length_m"] + 2.0 * math.pi * r ** 2
    return 1e3 * obj["mass_kg"] / (density * area)


def config(case: dict, breakup_km: float | None = None, sphere_radius_m: float | None = None) -> dict:
    mats = material_table()
    st = case["stage"]
    objects = [{"id": 0, "name": "Delta II second stage", "parent": None, "shape": "cylinder",
                "mass_kg": st["mass_kg"], "radius_m": st["radius_m"], "length_m": st["length_m"],
                "material": "Al-6061-T6"}]
    for k, o in enumerate(case["objects"], start=1):
        o = dict(o)
        if sphere_radius_m is not None and o["shape"] == "sphere":
            o["radius_m"] = sphere_radius_m
        item = {"id": k, "name": o["name"], "parent": 0, "shape": o["shape"],
                "mass_kg": o["mass_kg"], "radius_m": o["radius_m"], "material": o["material"],
                "thickness_mm": _thickness_mm(o, mats[o["material"]].density_kg_m3)}
        if "length_m" in o:
            item["length_m"] = o["length_m"]
        objects.append(item)
    ini = {k: v for k, v in case["initial_state"].items() if k != "source"}
    return {"initial_state": ini,
            "options": {"breakup_altitude_km": breakup_km or case["breakup_altitude_km"]},
            "objects": objects, "lmf_object_ids": [o["id"] for o in objects[1:]]}


def _run(doc: dict) -> dict:
    return run_reentry(ReentryConfig.model_validate(doc), material_table())


def section_debris() -> dict:
    case = read_json("delta2_1997.json")
    result = _run(config(case))
    rows, detail = [], []
    for spec, obj in zip(case["objects"], result["objects"]):
        survived = not obj["demised"]
        rows.append(row(f"{spec['name']} survives re-entry", survived, True, reference_kind="recovered",
                        source="NASA ODPO recovered objects; ODQN 6(2) 2001", residual=QUALITATIVE,
                        passed=survived == spec["recovered"]))
        detail.append([spec["name"], spec["material"], obj["initial_mass_kg"],
                       obj["final_mass_kg"], obj["final_mass_kg"] / obj["initial_mass_kg"],
                       obj["peak_temperature_k"], obj["impact_velocity_m_s"], obj["impact_energy_j"],
                       "demised" if obj["demised"] else obj["end"]])
    for spec, obj in zip(case["objects"][:2], result["objects"][:2]):
        rows.append(row(f"{spec['name']}: final mass vs recovered mass", obj["final_mass_kg"],
                        spec["mass_kg"], unit="kg", source="NASA ODPO recovered objects",
                        note="the published mass is of the recovered object and is also the "
                             "model's initial mass (no pre-entry mass published): the residual "
                             "is the mass the model melts away"))
    sens = []
    for breakup in (70.0, 78.0, 84.0):
        for radius in (0.2, 0.3, 0.4):
            r = _run(config(case, breakup, radius))
            sens.append([breakup, radius] + [("survives" if not o["demised"] else "demised")
                                             for o in r["objects"]])
    text = [
        "The stage is the parent (a cylinder: its dimensions are assumptions, only its mass "
        "class is published); the three objects are released at the break-up altitude and flown "
        "to the ground. Wall thicknesses follow from the published masses and the (partly "
        "assumed) dimensions as a uniform thin wall. The tank's 410 stainless steel is not in "
        "the material database; A316 stands in (lower melting point, so the test is "
        "conservative towards demise).",
        "Initial state and break-up altitude are assumptions (data file); the sensitivity "
        "table varies the break-up altitude and the unknown pressurant sphere radius.",
    ]
    return section("debris", "Demise of recovered debris: Delta II second stage, January 1997",
                   text, rows,
                   [table("Predicted outcome per object",
                          ["object", "material", "initial kg", "final kg", "retained fraction",
                           "peak T K", "impact m/s", "impact energy J", "end"], detail),
                    table("Sensitivity: outcome by break-up altitude and pressurant sphere radius",
                          ["break-up km", "sphere radius m"] + [o["name"] for o in case["objects"]],
                          sens)],
                   sources=[f"{k}: {v}" for k, v in case["sources"].items()]
                   + [f"{o['name']}: {o['sources']}" for o in case["objects"]],
                   not_found=["The tank's, sphere's and thrust chamber's dimensions and wall "
                              "thicknesses from a primary source (Ailor et al. / Aerospace "
                              "Corp. CORDS, ORSAT validation papers): not found in the "
                              "searchable stores.",
                              "Published ORSAT/other-tool predictions of the final mass or "
                              "impact energy for these objects: not found."])
