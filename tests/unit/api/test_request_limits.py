"""Limits the gateway holds before it parses a request: body size and type, component count."""

import json

import pytest

BUDGET = {"spacecraft_mass_kg": 4085, "cross_section_m2": 18, "altitude_km": 817,
          "inclination_deg": 98.7, "lifetime_years": 5}


@pytest.fixture
def small_body_client(settings):
    from fastapi.testclient import TestClient

    from api.main import create_app

    with TestClient(create_app(settings.model_copy(update={"max_body_bytes": 1000}))) as client:
        yield client


def test_a_body_over_the_limit_by_its_content_length_is_a_413_problem(small_body_client):
    response = small_body_client.post("/v1/mission-budgets", content=b" " * 1001,
                                      headers={"content-type": "application/json"})
    assert response.status_code == 413
    assert response.headers["content-type"].startswith("application/problem+json")
    assert "1001 bytes, more than 1000 (setting DEMISURV_MAX_BODY_BYTES)" in \
        response.json()["detail"]


def test_a_streamed_body_over_the_limit_is_a_413_problem(small_body_client):
    def chunks():  # no Content-Length: sent chunked
        for _ in range(100):
            yield b" " * 100

    response = small_body_client.post("/v1/mission-budgets", content=chunks(),
                                      headers={"content-type": "application/json"})
    assert response.status_code == 413
    assert "larger than 1000 bytes" in response.json()["detail"]


def test_a_body_within_the_limit_is_served(small_body_client):
    assert small_body_client.post("/v1/mission-budgets", json=BUDGET).status_code == 200


@pytest.mark.parametrize("content_type", ["text/plain", "application/x-www-form-urlencoded",
                                          "multipart/form-data; boundary=x", None])
def test_a_body_that_is_not_json_is_a_415(client, content_type):
    headers = {"content-type": content_type} if content_type else {}
    response = client.post("/v1/mission-budgets", content=json.dumps(BUDGET), headers=headers)
    assert response.status_code == 415
    assert response.headers["content-type"].startswith("application/problem+json")
    assert response.headers["accept-post"] == "application/json"


@pytest.mark.parametrize("content_type", ["application/json; charset=utf-8",
                                          "application/merge-patch+json"])
def test_json_media_types_with_parameters_or_suffixes_are_accepted(client, content_type):
    response = client.post("/v1/mission-budgets", content=json.dumps(BUDGET),
                           headers={"content-type": content_type})
    assert response.status_code == 200


def test_a_path_with_a_nul_is_a_404(client):
    for path in ["/v1/sweeps/%00", "/v1/optimisations/a%00b/front", "/v1/materials/%00"]:
        response = client.get(path)
        assert response.status_code == 404, path
        assert response.headers["content-type"].startswith("application/problem+json")


def spheres(count: int) -> list[dict]:
    """``count`` small spheres on a lattice, none touching."""
    return [{"shape": "sphere", "radius_m": 0.004, "material": "Al-6061-T6", "thickness_mm": 1,
             "position_m": [-0.45 + 0.02 * (i % 45), -0.45 + 0.02 * (i // 45 % 45),
                            -0.4 + 0.02 * (i // 2025)]} for i in range(count)]


def survivability(components: list[dict]) -> dict:
    return {"structure": {"shape": "cube", "side_m": 1.0}, "components": components,
            "orbit": {"altitude_km": 800, "inclination_deg": 98}, "mission_years": 5}


def test_more_components_than_the_schema_allows_is_a_422(client):
    response = client.post("/v1/survivability-analyses", json=survivability(spheres(2000)))
    assert response.status_code == 422
    assert "at most 1000 items" in response.json()["errors"][0]["message"]
