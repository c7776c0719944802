"""A spacecraft optimisation input (issue 24) through the real gateway, Redis, Celery worker and
PostgreSQL: refused with 422 naming the variable, run on the demise and survivability queues,
the same front as ``--local`` for the same seed, each front design served as its document."""

import csv
import io
import json
from pathlib import Path

import pytest

from models.materials import material_table
from services.optimisation.spacecraft_design import evaluate
from services.optimisation.spacecraft_design.local import run_local
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from tests.integration.conftest import wait_until

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = json.loads((ROOT / "examples/optimisation/spacecraft-28.json").read_text())


def small(population=8, generations=3, seed=11) -> dict:
    data = json.loads(json.dumps(EXAMPLE))
    data["optimiser"] = {"population": population, "generations": generations, "seed": seed}
    return data


def run_on_service(stack, body: dict, what: str) -> tuple[str, dict]:
    """POST the optimisation, wait until it is final: (its location, the completed job)."""
    with stack.client() as c:
        response = c.post("/v1/optimisations", json=body)
        assert response.status_code == 202, response.text
        location = response.headers["location"]
        wait_until(lambda: c.get(location).json()["status"] in ("completed", "failed",
                                                                "cancelled"),
                   300, f"{what} finished")
        job = c.get(location).json()
    assert job["status"] == "completed", job["error"]
    return location, job


def same_front_as_local(body: dict, result: dict) -> tuple[dict, list[tuple[dict, dict]]]:
    """The local run of ``body`` on two processes, after checking that the service's front has
    its designs and objectives; the (service, local) front rows, pair by pair."""
    local = run_local(SpacecraftOptimisation.model_validate(body), material_table(), 2)
    assert result["front"]
    assert [r["design_key"] for r in result["front"]] == [r["design_key"] for r in local["front"]]
    for a, b in zip(result["front"], local["front"]):
        assert a["objectives"] == pytest.approx(b["objectives"], rel=1e-12)
    return local, list(zip(result["front"], local["front"]))


@pytest.fixture(scope="module")
def finished(stack):
    return run_on_service(stack, small(), "spacecraft optimisation")


def test_a_bad_variable_is_refused_with_422_naming_it(stack):
    body = small()
    body["variables"][5]["choices"] = ["Al-6061-T6", "Unobtainium"]
    with stack.client() as c:
        response = c.post("/v1/optimisations", json=body)
    assert response.status_code == 422
    errors = response.json()["errors"]
    assert [e["field"] for e in errors] == ["variables[5].path"], errors
    assert "components[tank2].material" in errors[0]["message"]
    assert "'Unobtainium' is not in the material table" in errors[0]["message"]


def test_an_attachment_that_is_no_panel_or_would_ignore_a_gene_is_refused_with_422(stack):
    body = json.loads((ROOT / "examples/optimisation/spacecraft-mixed.json").read_text())
    paths = [v["path"] for v in body["variables"]]
    obc = paths.index("components[obc].attachment")
    body["variables"][obc]["choices"] = ["+x", "tank"]
    body["variables"].append({"path": "components[telescope].position_m",
                              "min": [-0.1, -0.1, -0.6], "max": [0.1, 0.1, -0.5]})
    with stack.client() as c:
        response = c.post("/v1/optimisations", json=body)
    assert response.status_code == 422
    errors = response.json()["errors"]
    assert [e["field"] for e in errors] == [f"variables[{obc}].path",
                                            f"variables[{len(paths)}].path"], errors
    assert "choice 'tank': 'tank' is a tank, not a panel" in errors[0]["message"]
    assert "the body-frame gene along it would be ignored" in errors[1]["message"]


def test_a_constraint_no_design_could_bind_is_refused_with_422_naming_it(stack):
    body = small()
    body["constraints"] = [{"type": "clearance", "min_m": 0.05},
                           {"type": "wheel_rotor", "safety_factor": 2}]
    with stack.client() as c:
        response = c.post("/v1/optimisations", json=body)
    assert response.status_code == 422
    errors = response.json()["errors"]
    assert [e["field"] for e in errors] == ["constraints[1].type"], errors
    assert "no reaction_wheel component" in errors[0]["message"]


def wheel_body(population=8, generations=3, seed=3) -> dict:
    """One tank and a 20 000 rpm momentum wheel in the reference cube, the wheel's housing
    radius and position the variables; the new objectives and constraints."""
    data = small(population, generations, seed)
    doc = data["document"]
    tank = doc["spacecraft"]["components"][0] | {"position_m": [0.6, 0.6, 0.0]}
    wheel = {"kind": "reaction_wheel", "id": "rw", "material": "Al-6061-T6",
             "rotor_material": "A316", "angular_momentum_nms": 12, "max_speed_rpm": 20000,
             "radius_m": 0.15, "length_m": 0.1, "position_m": [-0.4, -0.4, 0],
             "critical": True}
    doc["spacecraft"]["components"] = [tank, wheel]
    del doc["reentry"]["lmf_component_ids"]
    data["variables"] = [{"path": "components[rw].radius_m", "min": 0.08, "max": 0.16},
                         {"path": "components[rw].position_m", "min": [-0.8, -0.8, -0.8],
                          "max": [0, 0, 0.8]}]
    data["objectives"] = ["demisability_index", "harmful_fragments",
                          "probability_of_no_penetration"]
    data["constraints"] = [{"type": "wheel_rotor", "safety_factor": 1.5},
                           {"type": "clearance", "min_m": 0.2}]
    return data


def test_the_new_objectives_and_constraints_run_on_the_service_as_locally(stack):
    # the demise half's harmful copies and demisability index go through the design cache's
    # columns (migration 0015) and come back as the local run's scores
    body = wheel_body()
    _, job = run_on_service(stack, body, "wheel optimisation")
    result = job["result"]
    local, pairs = same_front_as_local(body, result)
    for a, _ in pairs:
        assert a["objectives"][1] == pytest.approx(1 / (1 + a["demise"]["harmful_copies"]))
        # the largest disc at A316's yield over 1.5 (0.1372 m); the gap asked for
        assert a["check"]["wheel_rotors"]["rw"]["radius_m"] <= 0.1372
        assert a["check"]["smallest_gap"]["gap_m"] >= 0.2
        assert {m["constraint"]: m["margin"] >= 0 for m in a["margins"]} == {
            "wheel_rotor:rw": True, "clearance": True}
    assert result["hypervolume"] == pytest.approx(local["hypervolume"], rel=1e-12)
    assert set(result["provenance"]["objective_scores"]) == set(body["objectives"])


def test_the_service_finds_the_local_front_for_the_same_seed(finished):
    _, job = finished
    result = job["result"]
    local = run_local(SpacecraftOptimisation.model_validate(small()), material_table(), 2)
    assert result["front"]
    assert [r["design_key"] for r in result["front"]] == [r["design_key"] for r in local["front"]]
    for a, b in zip(result["front"], local["front"]):
        assert a["objectives"] == pytest.approx(b["objectives"], rel=1e-12)
        # each constraint's margin, the same through the stack as here
        assert [m["constraint"] for m in a["margins"]] == [m["constraint"] for m in b["margins"]]
        assert [m["margin"] for m in a["margins"]] == pytest.approx(
            [m["margin"] for m in b["margins"]], rel=1e-12)
        assert all(m["margin"] >= 0 for m in a["margins"])  # the front is feasible
    assert result["hypervolume"] == pytest.approx(local["hypervolume"], rel=1e-12)
    assert job["progress"]["evaluations"] + job["progress"]["cache_hits"] == 8 * 3
    assert result["objectives"] == ["casualty_expectation", "probability_of_no_penetration"]


def test_front_designs_are_served_as_documents_that_re_analyse_the_same(stack, finished):
    location, job = finished
    request = SpacecraftOptimisation.model_validate(small())
    with stack.client() as c:
        as_csv = c.get(f"{location}/front", headers={"Accept": "text/csv"})
        png = c.get(f"{location}/front.png")
        plots = {fmt: c.get(f"{location}/front-variables.{fmt}") for fmt in ("png", "svg")}
        documents = [c.get(f"{location}/designs/{k}").json()
                     for k in range(len(job["result"]["front"]))]
    rows = list(csv.DictReader(io.StringIO(as_csv.text)))
    assert [r["design"] for r in rows] == [r["design_key"] for r in job["result"]["front"]]
    assert png.status_code == 200 and png.content[:4] == b"\x89PNG"
    assert plots["png"].status_code == 200 and plots["png"].content[:4] == b"\x89PNG"
    assert plots["svg"].status_code == 200 and b"<svg" in plots["svg"].content[:600]
    assert job["links"]["front-variables.png"] == f"{location}/front-variables.png"
    for row, columns in zip(job["result"]["front"], rows):
        for m in row["margins"]:
            assert float(columns[f"{m['constraint']}.margin"]) == pytest.approx(m["margin"])
    for row, doc in zip(job["result"]["front"], documents):
        again = evaluate.evaluate_design(request, doc, material_table())
        assert again["objectives"] == pytest.approx(row["objectives"], rel=1e-12)
        assert again["constraint_violation"] == 0.0


def test_three_objectives_run_nsga3_on_the_service_as_locally(stack):
    data = json.loads((ROOT / "examples/optimisation/spacecraft-mixed.json").read_text())
    data["optimiser"] = {"population": 12, "generations": 2, "seed": 5}
    _, job = run_on_service(stack, data, "three-objective optimisation")
    result = job["result"]
    local = run_local(SpacecraftOptimisation.model_validate(data), material_table(), 2)
    assert result["provenance"]["algorithm"] == local["algorithm"] == "NSGA-III"
    assert [r["design_key"] for r in result["front"]] == [r["design_key"] for r in local["front"]]
    assert all(len(r["objectives"]) == 3 for r in result["front"])
    assert result["hypervolume"] == pytest.approx(local["hypervolume"], rel=1e-12)
    assert 0 < result["hypervolume"] < 1


def test_the_cli_runs_it_on_the_service_with_the_local_front(stack, tmp_path):
    import subprocess

    from tests.integration.conftest import DEMISURV

    path = tmp_path / "spacecraft.json"
    path.write_text(json.dumps(small(seed=23)))
    runs = {}
    for where in (["--api", stack.base_url], ["--local", "--processes", "2"]):
        out = tmp_path / where[0].strip("-")
        done = subprocess.run([DEMISURV, "optimise", str(path), *where, "--out", str(out)],
                              capture_output=True, text=True, timeout=300,
                              env=stack.env | {"DEMISURV_API_KEY": stack.admin_key})
        assert done.returncode == 0, done.stderr
        runs[where[0]] = (json.loads((out / "front.json").read_text()),
                          sorted((out / "designs").glob("*.json")))
        assert (out / "front.png").read_bytes()[:4] == b"\x89PNG"
        assert (out / "front-variables.png").read_bytes()[:4] == b"\x89PNG"
        assert b"<svg" in (out / "front-variables.svg").read_bytes()[:600]
        csv_header = (out / "front.csv").read_text().splitlines()[0]
        assert "mass:tank.margin" in csv_header and "centre_of_mass.margin" in csv_header
    (remote, remote_docs), (local, local_docs) = runs["--api"], runs["--local"]
    assert [r["design_key"] for r in remote["front"]] == [r["design_key"] for r in local["front"]]
    assert remote["hypervolume"] == pytest.approx(local["hypervolume"], rel=1e-12)
    assert len(remote_docs) == len(local_docs) == len(local["front"]) > 0
    first = json.loads(remote_docs[0].read_text())
    assert first["spacecraft"]["components"] == json.loads(local_docs[0].read_text())[
        "spacecraft"]["components"]


def test_robust_design_runs_on_the_service_as_locally(stack):
    # each design's samples on the demise queue, its robust statistics through the design
    # cache's robust columns, the same front, statistics and provenance as the local run
    data = json.loads((ROOT / "examples/optimisation/spacecraft-robust.json").read_text())
    data["optimiser"] = {"population": 8, "generations": 2, "seed": 7}
    data["uncertainty"]["samples"] = 8
    location, job = run_on_service(stack, data, "robust spacecraft optimisation")
    result = job["result"]
    local, pairs = same_front_as_local(data, result)
    for a, b in pairs:
        assert a["robust"] == b["robust"] and a["robust"]["samples"] == 8
        assert a["objectives"][0] == pytest.approx(
            1 / (1 + a["robust"]["casualty_expectation_p95"] / 1e-4), rel=1e-12)
        assert "casualty_expectation_p95" in {m["constraint"] for m in a["margins"]}
    assert result["hypervolume"] == pytest.approx(local["hypervolume"], rel=1e-12)
    assert result["provenance"]["uncertainty"] == local["uncertainty"]
    with stack.client() as c:
        header = c.get(f"{location}/front", headers={"Accept": "text/csv"}).text.splitlines()[0]
    assert "casualty_expectation_p95_low" in header and "robust_samples" in header
