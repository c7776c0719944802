"""Honeycomb panels at the re-entry request's edge: JSON and CSV fields, and the rules that
refuse a sandwich that cannot exist, each naming its field."""

import copy

import pytest

from models.materials import material_table
from services.analyses.reentry.run import run_reentry
from services.analyses.reentry.schema import ReentryConfig, check_reentry_config, parse_reentry_csv
from services.platform.errors import InputError

MATERIALS = material_table()
CONFIG = {"objects": [
    {"id": 0, "name": "Spacecraft", "parent": None, "shape": "box", "mass_kg": 2000,
     "length_m": 2.7, "width_m": 2.7, "height_m": 2.7, "material": "Al-6061-T6"},
    {"id": 2, "name": "Panel", "parent": 0, "shape": "flat_plate", "length_m": 2.0,
     "width_m": 1.5, "thickness_mm": 20.0, "material": "Al-6061-T6",
     "panel_type": "honeycomb", "face_sheet_mm": 0.5},
    {"id": 1, "name": "Tank", "parent": 0, "shape": "sphere", "radius_m": 0.3,
     "thickness_mm": 2.0, "material": "Ti-6Al-4V", "quantity": 2}]}


def with_panel(**fields) -> dict:
    doc = copy.deepcopy(CONFIG)
    doc["objects"][1].update(fields)
    for key in [k for k, v in doc["objects"][1].items() if v is None]:
        del doc["objects"][1][key]
    return doc


def refused(doc) -> list[tuple]:
    with pytest.raises(InputError) as info:
        check_reentry_config(ReentryConfig.model_validate(doc), MATERIALS)
    return [loc for loc, _ in info.value.errors]


def panel_result(doc) -> dict:
    out = run_reentry(ReentryConfig.model_validate(doc), MATERIALS)
    return next(o for o in out["objects"] if o["id"] == 2)


def test_honeycomb_flies_lighter_than_single_of_the_same_thickness():
    honeycomb = panel_result(CONFIG)
    single = panel_result(with_panel(panel_type="single", face_sheet_mm=None))
    # 3 m^2 x (2 x 2713 x 0.5e-3 + 49.66 x 19e-3) kg/m^2 vs 3 m^2 x 2713 x 20e-3
    assert honeycomb["initial_mass_kg"] == pytest.approx(10.96962, rel=1e-6)
    assert single["initial_mass_kg"] == pytest.approx(162.78, rel=1e-9)
    assert honeycomb["release_altitude_km"] > single["release_altitude_km"]


def test_the_core_density_is_settable():
    light = panel_result(CONFIG)
    dense = panel_result(with_panel(core_density_kg_m3=130.0))
    assert dense["initial_mass_kg"] - light["initial_mass_kg"] == pytest.approx(
        3.0 * 19e-3 * (130.0 - 49.66), rel=1e-6)


def test_a_honeycomb_panel_needs_its_face_sheet_thickness():
    assert refused(with_panel(face_sheet_mm=None)) == [("objects", 1, "face_sheet_mm")]


@pytest.mark.parametrize("face_mm", [10.0, 12.0])
def test_two_face_sheets_must_be_thinner_than_the_panel(face_mm):
    assert refused(with_panel(face_sheet_mm=face_mm)) == [("objects", 1, "face_sheet_mm")]


def test_sandwich_fields_are_refused_on_a_single_wall():
    doc = with_panel(panel_type="single", core_density_kg_m3=50.0)
    assert refused(doc) == [("objects", 1, "face_sheet_mm"), ("objects", 1, "core_density_kg_m3")]


def test_only_a_flat_plate_has_a_panel_type():
    doc = copy.deepcopy(CONFIG)
    doc["objects"][2]["panel_type"] = "honeycomb"
    assert refused(doc) == [("objects", 2, "panel_type")]


def test_a_core_as_dense_as_the_solid_is_refused():
    assert refused(with_panel(core_density_kg_m3=2713.0)) == [("objects", 1, "core_density_kg_m3")]


def test_a_given_mass_below_the_two_face_sheets_is_refused():
    # two 0.5 mm Al face sheets of 3 m^2: 8.139 kg
    assert refused(with_panel(mass_kg=8.0)) == [("objects", 1, "mass_kg")]
    check_reentry_config(ReentryConfig.model_validate(with_panel(mass_kg=8.2)), MATERIALS)


def test_the_csv_form_carries_face_sheet_and_core_columns():
    text = ("ID,Name,Parent,Shape,Mass (kg),Length (m),Radius (m),Width (m),Height (m),"
            "Quantity,Material,Thickness (mm),Panel type,Face sheet (mm),Core density (kg/m3)\n"
            "0,Spacecraft,-,box,2000,2.7,-,2.7,2.7,1,Al-6061-T6,-,-,-,-\n"
            "2,Panel,0,flat plate,-,2.0,-,1.5,-,1,Al-6061-T6,20,Honeycomb,0.5,49.66\n"
            "1,Tank,0,sphere,-,-,0.3,-,-,2,Ti-6Al-4V,2,-,-,-\n")
    doc = parse_reentry_csv(text)
    panel = next(o for o in doc["objects"] if o["id"] == 2)
    assert panel["panel_type"] == "honeycomb" and panel["face_sheet_mm"] == 0.5
    assert panel_result(doc)["initial_mass_kg"] == pytest.approx(10.96962, rel=1e-6)
