"""The demise model's JSON edge: configuration, CSV, checks, result document, plot."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pydantic
import pytest
from pydantic import ValidationError

from models.materials import material_table
from services.platform.errors import InputError
from services.analyses.reentry.run import run_reentry
from services.analyses.reentry.schema import ReentryConfig, check_reentry_config, parse_reentry_csv
from services.analyses.reentry.plot import trajectory_png

EXAMPLES = Path(__file__).resolve().parents[4] / "examples" / "reentry"
MATERIALS = material_table()
REFERENCE = json.loads((EXAMPLES / "reference.json").read_text())
OUTPUT_FIELDS = {"id", "name", "demised", "demise_altitude_km", "initial_mass_kg",
                 "final_mass_kg", "impact_velocity_m_s", "impact_energy_j", "casualty_area_m2",
                 "landing_latitude_deg", "landing_longitude_deg", "peak_temperature_k",
                 "time_of_flight_s", "quantity"}


def _errors(doc) -> list[tuple]:
    with pytest.raises(InputError) as info:
        check_reentry_config(ReentryConfig.model_validate(doc), MATERIALS)
    return [loc for loc, _ in info.value.errors]


def test_reference_input_gives_one_entry_per_released_object_with_the_interface_fields():
    out = run_reentry(ReentryConfig.model_validate(REFERENCE), MATERIALS)
    assert [o["id"] for o in out["objects"]] == [1]
    tank = out["objects"][0]
    assert OUTPUT_FIELDS <= set(tank) and tank["quantity"] == 2
    assert tank["initial_mass_kg"] == pytest.approx(4437 * 4 / 3 * 3.141592653589793
                                                    * (0.3 ** 3 - 0.298 ** 3), rel=1e-9)
    assert out["total_casualty_area_m2"] == pytest.approx(2 * tank["casualty_area_m2"])
    assert out["liquid_mass_fraction"] == pytest.approx(
        1 - tank["final_mass_kg"] / tank["initial_mass_kg"])
    assert [e["event"] for e in out["events"]][:1] == ["main_breakup"]
    json.dumps(out)  # plain JSON


def test_unknown_fields_are_refused_by_the_schema():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"][1]["colour"] = "red"
    with pytest.raises(pydantic.ValidationError):
        ReentryConfig.model_validate(doc)


def test_lmf_excludes_parent_and_panels_unless_ids_are_listed():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"][0]["thickness_mm"] = 3.0  # external wall panels
    out = run_reentry(ReentryConfig.model_validate(doc), MATERIALS)
    panels = [o for o in out["objects"] if str(o["id"]).startswith("0:wall")]
    assert panels and all(not o["counted_in_lmf"] for o in panels)
    tank = next(o for o in out["objects"] if o["id"] == 1)
    assert out["liquid_mass_fraction"] == pytest.approx(
        1 - tank["final_mass_kg"] / tank["initial_mass_kg"])
    doc["lmf_object_ids"] = [panels[0]["id"]]
    out2 = run_reentry(ReentryConfig.model_validate(doc), MATERIALS)
    p = panels[0]
    assert out2["liquid_mass_fraction"] == pytest.approx(
        1 - p["final_mass_kg"] / p["initial_mass_kg"])


def test_csv_example_parses_into_the_same_configuration_language():
    doc = parse_reentry_csv((EXAMPLES / "spacecraft.csv").read_text())
    config = ReentryConfig.model_validate(doc)
    assert [o.id for o in config.objects] == [0, 1, 2, 3]
    assert config.objects[3].quantity == 20 and config.objects[3].parent == 2
    assert config.objects[0].parent is None and config.objects[1].thickness_mm == 1.0
    out = run_reentry(config, MATERIALS)
    assert {o["id"] for o in out["objects"]} == {1, 2, 3}


def test_csv_errors_name_the_row_and_the_column():
    text = (EXAMPLES / "spacecraft.csv").read_text().replace("2,BattBox,0,box,5,",
                                                              "2,BattBox,0,box,five,")
    with pytest.raises(InputError) as info:
        parse_reentry_csv(text)
    assert info.value.errors[0][0] == ("row", 5, "Mass (kg)")


def test_csv_settings_side_input_sets_initial_state_and_options():
    doc = parse_reentry_csv((EXAMPLES / "spacecraft.csv").read_text(),
                            {"initial_state": {"altitude_km": 110},
                             "options": {"breakup_altitude_km": 75}})
    config = ReentryConfig.model_validate(doc)
    assert config.initial_state.altitude_km == 110 and config.options.breakup_altitude_km == 75


def test_unknown_parent_is_an_error_on_that_object():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"][1]["parent"] = 7
    assert ("objects", 1, "parent") in _errors(doc)


def test_child_heavier_than_parent_is_an_error_on_its_mass():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"][1]["mass_kg"] = 2500.0
    assert ("objects", 1, "mass_kg") in _errors(doc)


def test_non_positive_dimension_is_an_error_on_that_field():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"][1]["radius_m"] = -0.3
    with pytest.raises(ValidationError) as info:  # the schema's range, 0.1 mm to 100 m
        ReentryConfig.model_validate(doc)
    assert ("objects", 1, "radius_m") in [e["loc"] for e in info.value.errors()]


def test_component_that_does_not_fit_inside_its_parent_is_an_error():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"][1]["radius_m"] = 1.5  # 3 m sphere in a 2.7 m cube
    assert ("objects", 1, "radius_m") in _errors(doc)


def test_unknown_material_is_an_error_on_that_object():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"][1]["material"] = "unobtainium"
    assert ("objects", 1, "material") in _errors(doc)


def test_cycle_in_the_tree_is_an_error():
    doc = copy.deepcopy(REFERENCE)
    doc["objects"].append({"id": 2, "name": "a", "parent": 3, "shape": "sphere",
                           "radius_m": 0.1, "material": "A316"})
    doc["objects"].append({"id": 3, "name": "b", "parent": 2, "shape": "sphere",
                           "radius_m": 0.1, "material": "A316"})
    locs = _errors(doc)
    assert ("objects", 2, "parent") in locs and ("objects", 3, "parent") in locs


def test_trajectory_plot_is_a_png_of_the_released_objects():
    doc = copy.deepcopy(REFERENCE)
    doc["return_trajectories"] = True
    out = run_reentry(ReentryConfig.model_validate(doc), MATERIALS)
    roles = [t["role"] for t in out["trajectories"]]
    assert roles == ["parent", "fragment"]
    assert len(out["trajectories"][1]["time_s"]) > 10
    png = trajectory_png(out)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    with pytest.raises(ValueError):
        trajectory_png({"objects": []})


def _box_case(material: str, box: str) -> dict:
    """Issue 10's box: an empty 0.5 x 0.4 x 0.3 m box of 1 mm wall inside the 2000 kg cube,
    with Klett's B at 0 as when the issue was measured (B also heats boxes, through their
    equivalent cylinder)."""
    return {"options": {"box_equivalent_diameter": box, "coefficients": {"KLETT_B": 0.0}},
            "lmf_object_ids": [1], "objects": [
        {"id": 0, "parent": None, "shape": "box", "mass_kg": 2000, "length_m": 2.7,
         "width_m": 2.7, "height_m": 2.7, "material": "Al-6061-T6", "thickness_mm": 3},
        {"id": 1, "parent": 0, "shape": "box", "length_m": 0.5, "width_m": 0.4,
         "height_m": 0.3, "thickness_mm": 1, "material": material}]}


def test_boxes_use_the_equal_area_cylinder_by_default_and_the_paper_form_on_request():
    # MODELS.md 3.7: with the paper's D_eq = 2 sqrt(WH) boxes over-heat (a cube gets twice the
    # convex-body bound), the parent's walls detach at 87 km and an A316 box nearly demises
    lmf = {}
    for box in ("equal_area", "paper"):
        out = run_reentry(ReentryConfig.model_validate(_box_case("A316", box)), MATERIALS)
        lmf[box] = out["liquid_mass_fraction"]
        assert out["provenance"]["box_equivalent_diameter"] == box
        events = {e["event"] for e in out["events"]}
        assert ("panel_detachment" in events) == (box == "paper")
    assert lmf["equal_area"] == pytest.approx(0.30, abs=0.03)
    assert lmf["paper"] > 0.95


def test_coefficients_are_checked_by_name_and_range_and_echoed_with_their_source():
    doc = copy.deepcopy(REFERENCE)
    doc["options"]["coefficients"] = {"KLETT_B": 5.0, "NOT_A_COEFFICIENT": 1.0, "DKR_RADIUS": 1.0}
    assert set(_errors(doc)) == {("options", "coefficients", "KLETT_B"),
                                 ("options", "coefficients", "NOT_A_COEFFICIENT"),
                                 ("options", "coefficients", "DKR_RADIUS")}
    doc["options"]["coefficients"] = {"BOX_DEQ_FACTOR": 1.5}
    doc["options"]["box_equivalent_diameter"] = "paper"
    assert _errors(doc) == [("options", "box_equivalent_diameter")]
    doc["options"] = {"breakup_altitude_km": 78, "coefficients": {"ACCOMMODATION": 0.5}}
    out = run_reentry(ReentryConfig.model_validate(doc), MATERIALS)
    rows = {r["name"]: r for r in out["provenance"]["coefficients"]["coefficients"]}
    assert rows["ACCOMMODATION"] == {**rows["ACCOMMODATION"], "value": 0.5, "default": 0.9,
                                     "overridden": True}
    assert "Klett" in rows["KLETT_B"]["source"] or "klett" in rows["KLETT_B"]["source"].lower()
    assert not any(r["overridden"] for n, r in rows.items() if n != "ACCOMMODATION")
    # and the override reaches the model: less free-molecular heating, a cooler tank
    base = run_reentry(ReentryConfig.model_validate(REFERENCE), MATERIALS)
    assert out["objects"][0]["peak_temperature_k"] < base["objects"][0]["peak_temperature_k"]
