"""The gateway refuses a bad uncertainty block of a tank scenario (robust design) with a 422
naming the field and the rule, before anything is queued."""

import pytest

UNCERTAINTY = {"samples": 16, "seed": 1, "uncertainties": [
    {"path": "options.breakup_altitude_km", "distribution": "uniform", "low": 70, "high": 86}]}


def fields_of(response):
    assert response.status_code == 422, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    return {e["field"]: e["message"] for e in response.json()["errors"]}


def robust(**uncertainty):
    return {"uncertainty": UNCERTAINTY | uncertainty,
            "objectives": {"demise": "demise_probability"}}


@pytest.mark.parametrize("entry, field, rule", [
    ({"path": "options.breakup_altitude", "distribution": "uniform", "low": 70, "high": 86},
     "uncertainty.uncertainties[0].path", "not a field of the scenario's re-entry part"),
    ({"path": "objects[1].thickness_mm", "distribution": "uniform", "low": 1, "high": 2},
     "uncertainty.uncertainties[0].path", "the tanks are the design's variables"),
    ({"path": "options.coefficients.KLET_B", "distribution": "uniform", "low": 0.2, "high": 0.6},
     "uncertainty.uncertainties[0].path", "unknown demise coefficient 'KLET_B'"),
    ({"path": "materials.Unobtainium-1.emissivity", "distribution": "uniform", "low": 0.2,
      "high": 0.6}, "uncertainty.uncertainties[0].path", "unknown material"),
    ({"path": "initial_state.flight_path_angle_deg", "distribution": "normal", "mean": -0.1,
      "sigma": -0.05}, "uncertainty.uncertainties[0].sigma", "must be positive"),
    ({"path": "options.breakup_altitude_km", "distribution": "uniform", "low": 86, "high": 70},
     "uncertainty.uncertainties[0].low", "must be below high"),
    ({"path": "options.breakup_altitude_km", "distribution": "uniform", "low": 70, "high": 130},
     "uncertainty.uncertainties[0].high", "must be below the initial altitude"),
    ({"path": "options.coefficients.KLETT_B", "distribution": "normal", "mean": 0.5,
      "sigma": 0.1}, "uncertainty.uncertainties[0].distribution", "physical range"),
    ({"path": "options.breakup_altitude_km", "distribution": "uniform", "low": 70},
     "uncertainty.uncertainties[0].high", "required for a uniform distribution"),
])
def test_a_bad_uncertain_input_is_refused_naming_it(client, entry, field, rule):
    response = client.post("/v1/optimisations", json=robust(uncertainties=[entry]))
    assert rule in fields_of(response)[field]


def test_a_material_outside_the_scenario_is_refused(client):
    entry = {"path": "materials.Ti-6Al-4V.emissivity", "distribution": "uniform", "low": 0.2,
             "high": 0.6}
    body = robust(uncertainties=[entry]) | {"design_space": {"materials": ["A316"]}}
    assert "neither the wall's nor one of the design space" in fields_of(
        client.post("/v1/optimisations", json=body))["uncertainty.uncertainties[0].path"]


def test_samples_above_the_setting_are_refused_naming_the_setting(client):
    response = client.post("/v1/optimisations", json=robust(samples=5000))
    assert fields_of(response)["uncertainty.samples"] == \
        "at most 1024 samples (DEMISURV_MAX_ROBUST_SAMPLES)"


def test_an_unknown_statistic_is_refused(client):
    response = client.post("/v1/optimisations", json=robust() | {
        "objectives": {"demise": "casualty_expectation_p99"}})
    assert "demise_probability" in fields_of(response)["objectives.demise"]


@pytest.mark.parametrize("body, field", [
    ({"objectives": {"demise": "demise_probability"}}, "objectives.demise"),
    ({"objectives": {"demise": "casualty_expectation_p95"}}, "objectives.demise"),
    ({"constraints": {"min_demise_probability": 0.95}}, "constraints.min_demise_probability"),
    ({"constraints": {"max_casualty_expectation_p95": 1e-4}},
     "constraints.max_casualty_expectation_p95"),
])
def test_a_statistic_without_an_uncertainty_block_is_refused(client, body, field):
    assert "give an uncertainty block" in fields_of(
        client.post("/v1/optimisations", json=body))[field]


def test_a_bad_correlation_is_refused_naming_it(client):
    response = client.post("/v1/optimisations", json=robust(correlations=[
        {"paths": ["options.breakup_altitude_km", "initial_state.heading_deg"],
         "matrix": [[1, 0.5], [0.5, 1]]}]))
    assert "not an uncertain input" in fields_of(response)["uncertainty.correlations[0].paths"]


def test_a_study_cell_and_a_design_space_sweep_are_checked_the_same_way(client):
    body = robust(samples=5000)
    study = client.post("/v1/studies", json={"base": body,
                                             "axes": {"mission.lifetime_years": [5, 10]}})
    assert "DEMISURV_MAX_ROBUST_SAMPLES" in fields_of(study)["cells[0].uncertainty.samples"]
    sweep = client.post("/v1/sweeps", json={"kind": "design_space", "scenario": body})
    # named as every semantic check of a sweep's scenario is (without "scenario.")
    assert "DEMISURV_MAX_ROBUST_SAMPLES" in fields_of(sweep)["uncertainty.samples"]


# -- a spacecraft optimisation input's uncertainty block (spacecraft_design/uncertainty.py) --

def spacecraft_robust(**uncertainty):
    import json
    from pathlib import Path

    path = Path(__file__).parents[3] / "examples" / "optimisation" / "spacecraft-robust.json"
    body = json.loads(path.read_text())
    body["uncertainty"] |= uncertainty
    return body


@pytest.mark.parametrize("entry, field, rule", [
    ({"path": "objects[1].thickness_mm", "distribution": "uniform", "low": 1, "high": 2},
     "uncertainty.uncertainties[0].path", "the components are the design's variables"),
    ({"path": "options.breakup_altitude_km", "distribution": "uniform", "low": 70, "high": 130},
     "uncertainty.uncertainties[0].high", "must be below the initial altitude"),
])
def test_a_spacecraft_inputs_bad_uncertain_input_is_refused_naming_it(client, entry, field,
                                                                      rule):
    response = client.post("/v1/optimisations", json=spacecraft_robust(uncertainties=[entry]))
    assert rule in fields_of(response)[field]


def test_a_spacecraft_inputs_samples_above_the_setting_are_refused(client):
    response = client.post("/v1/optimisations", json=spacecraft_robust(samples=5000))
    assert fields_of(response)["uncertainty.samples"] == \
        "at most 1024 samples (DEMISURV_MAX_ROBUST_SAMPLES)"


def test_a_spacecraft_inputs_robust_constraint_without_a_block_is_refused(client):
    body = spacecraft_robust()
    del body["uncertainty"]
    fields = fields_of(client.post("/v1/optimisations", json=body))
    assert "give an uncertainty block" in fields["objectives[0]"]
    assert "give an uncertainty block" in fields["constraints[1].type"]
