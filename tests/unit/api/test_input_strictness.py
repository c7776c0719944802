"""Request bodies are taken as written: no coercion, finite numbers, storable strings; anything
else is refused with a 422 naming the field, never a 500."""

import json

import pytest

from services.platform.errors import format_loc

BUDGET = {"spacecraft_mass_kg": 4085, "cross_section_m2": 18, "altitude_km": 817,
          "inclination_deg": 98.7, "lifetime_years": 5}
SURVIVABILITY = {"structure": {"shape": "cube", "side_m": 2.0, "wall": {"thickness_mm": 3}},
                 "components": [{"id": "tank", "shape": "cylinder", "radius_m": 0.3,
                                 "length_m": 0.5, "position_m": [0, 0, 0], "axis": [0, 0, 1],
                                 "material": "Ti-6Al-4V", "thickness_mm": 1.5}],
                 "orbit": {"altitude_km": 800, "inclination_deg": 98}, "mission_years": 5}


def fields_of(response):
    assert response.status_code == 422, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    return {e["field"]: e["message"] for e in response.json()["errors"]}


def post_text(client, path, text):
    return client.post(path, content=text.encode("utf-8", "surrogatepass"),
                       headers={"content-type": "application/json"})


@pytest.mark.parametrize("value", ["4085", True])
def test_a_string_or_boolean_for_a_number_is_refused_not_coerced(client, value):
    response = client.post("/v1/mission-budgets", json=BUDGET | {"spacecraft_mass_kg": value})
    assert "valid number" in fields_of(response)["spacecraft_mass_kg"]


@pytest.mark.parametrize("value", ["1", True, 1.5])
def test_a_string_boolean_or_fraction_for_an_integer_is_refused(client, value):
    response = client.post("/v1/optimisations", json={"optimiser": {"seed": value}})
    assert "valid integer" in fields_of(response)["optimiser.seed"]


def test_an_integral_float_is_an_integer_as_in_json_schema(client):
    response = client.post("/v1/optimisations", json={"optimiser": {"seed": 7.0}})
    assert response.status_code == 202
    assert response.json()["input"]["scenario"]["optimiser"]["seed"] == 7


def test_a_number_for_a_boolean_is_refused(client):
    body = SURVIVABILITY | {"environment": {"debris": 1}}
    assert "valid boolean" in fields_of(client.post("/v1/survivability-analyses", json=body))[
        "environment.debris"]


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_nan_and_infinity_tokens_in_survivability_floats_are_refused(client, token):
    for path in [("structure", "side_m"), ("structure", "wall", "thickness_mm"),
                 ("components", 0, "thickness_mm"), ("components", 0, "position_m", 0),
                 ("components", 0, "axis", 2)]:
        body = json.loads(json.dumps(SURVIVABILITY))
        node = body
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = "__TOKEN__"
        text = json.dumps(body).replace('"__TOKEN__"', token)
        fields = fields_of(post_text(client, "/v1/survivability-analyses", text))
        assert "finite number" in fields[format_loc(path)], path


@pytest.mark.parametrize("text", ['"a\\u0000b"', '"\\ud800"', '"\\udfff x"'])
def test_nul_and_unpaired_surrogates_in_a_string_are_refused(client, text):
    body = json.dumps(SURVIVABILITY).replace('"tank"', text)
    assert "NUL (U+0000) or unpaired surrogates" in fields_of(
        post_text(client, "/v1/survivability-analyses", body))["components[0].id"]


def test_a_paired_surrogate_is_an_ordinary_character(client):
    body = json.dumps(SURVIVABILITY).replace('"tank"', '"tank \\ud83d\\ude80"')
    assert post_text(client, "/v1/survivability-analyses", body).status_code == 202


def test_a_name_longer_than_200_characters_is_refused(client):
    body = json.loads(json.dumps(SURVIVABILITY))
    body["components"][0]["name"] = "x" * 201
    assert "at most 200 characters" in fields_of(
        client.post("/v1/survivability-analyses", json=body))["components[0].name"]


def test_a_material_name_with_a_nul_is_refused(client):
    material = {"name": "bad\u0000name", "density_kg_m3": 2700, "specific_heat_j_kg_k": 900,
                "melting_temperature_k": 900, "heat_of_fusion_j_kg": 4e5, "emissivity": 0.2}
    assert client.post("/v1/materials", json=material).status_code == 422


def test_a_sweep_body_that_is_not_a_known_object_is_a_422(client):
    for text in ["null", "[]", "42", '"sweep"', "true", '{"kind": 42}', '{"kind": "other"}',
                 '{"kind": []}']:
        response = post_text(client, "/v1/sweeps", text)
        assert response.status_code == 422, (text, response.text)
        assert response.json()["errors"]


def test_an_unknown_sweep_kind_names_the_kinds(client):
    response = post_text(client, "/v1/sweeps", '{"kind": 42}')
    assert "'mission_sizing' (the default) or 'design_space'" in response.json()["detail"]


def test_a_body_that_is_not_an_object_is_a_422_everywhere(client):
    for path in ["/v1/mission-budgets", "/v1/optimisations", "/v1/survivability-analyses",
                 "/v1/reentry-analyses", "/v1/reentry-campaigns", "/v1/casualty-assessments",
                 "/v1/materials", "/v1/studies"]:
        for text in ["null", "[]", "42"]:
            assert post_text(client, path, text).status_code == 422, (path, text)


def test_an_environment_without_debris_and_meteoroids_is_refused(client):
    body = SURVIVABILITY | {"environment": {"debris": False, "meteoroids": False}}
    assert "debris, meteoroids or both" in fields_of(
        client.post("/v1/survivability-analyses", json=body))["environment.debris"]
