"""The material database (MODELS.md section 2)."""

import json

import pytest

from models.materials import Material, builtin_materials, load_material_file, material_table


def test_builtin_tank_materials_carry_the_reference_values():
    table = material_table()
    al, steel, ti = table["Al-6061-T6"], table["A316"], table["Ti-6Al-4V"]
    assert (al.density_kg_m3, al.melting_temperature_k, al.heat_of_fusion_j_kg) == (2713, 867, 386116)
    assert (steel.specific_heat_j_kg_k, steel.emissivity, steel.ultimate_strength_mpa) == (460.6, 0.35, 600)
    assert (ti.yield_strength_mpa, ti.speed_of_sound_m_s, ti.melting_temperature_k) == (880, 4987, 1943)


def test_every_builtin_material_names_its_source():
    assert all(m.source.strip() for m in builtin_materials())


def test_user_file_extends_the_table(tmp_path):
    inconel = {"name": "Inconel-718", "density_kg_m3": 8190, "melting_temperature_k": 1609,
               "specific_heat_j_kg_k": 435, "heat_of_fusion_j_kg": 2.7e5, "emissivity": 0.3,
               "yield_strength_mpa": 1100, "ultimate_strength_mpa": 1375,
               "speed_of_sound_m_s": 5700, "source": "test fixture"}
    path = tmp_path / "extra.json"
    path.write_text(json.dumps({"materials": [inconel]}))
    table = material_table(load_material_file(path))
    assert table["Inconel-718"].density_kg_m3 == 8190
    assert "Al-6061-T6" in table


def test_a_name_defined_twice_is_refused():
    with pytest.raises(ValueError, match="defined twice"):
        material_table([builtin_materials()[0]])


def test_unknown_field_in_a_user_file_is_refused(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"materials": [{"name": "x", "colour": "red"}]}))
    with pytest.raises(ValueError, match=r"materials\[0\].*colour"):
        load_material_file(path)


@pytest.mark.parametrize("field, value", [("density_kg_m3", 0), ("emissivity", 1.5),
                                          ("heat_of_fusion_j_kg", -1.0)])
def test_non_physical_values_are_refused(field, value):
    values = builtin_materials()[0].to_dict() | {"name": "bad", field: value}
    with pytest.raises(ValueError, match=field if field != "emissivity" else "emissivity"):
        Material(**values)
