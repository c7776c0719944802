"""A parametric study through the real gateway, Redis, Celery worker and PostgreSQL: its cells
are ordinary optimisations, each with the front of its scenario optimised alone; the CLI
follows it; cancel stops every cell; a study takes at most its share of running cells."""

import io
import json
import subprocess
import zipfile
from datetime import datetime
from pathlib import Path

import pytest

from models.materials import material_table
from services.optimisation.local import run_local
from services.optimisation.study.schema import StudyRequest, expand
from tests.integration.conftest import DEMISURV, wait_until

ROOT = Path(__file__).resolve().parents[2]
SMALL = json.loads((ROOT / "examples/studies/small-study.json").read_text())
FINAL = ("completed", "failed", "cancelled")


def designs(front):
    return [(r["material"], r["tanks"], r["thickness_mm"], r["shape"], r["objectives"])
            for r in front]


def without_jobs(rows):
    return [{k: v for k, v in r.items() if k != "job_id"} for r in rows]


def wait_for_study(client, location, timeout=600):
    wait_until(lambda: client.get(location).json()["status"] in FINAL, timeout, "study finished")
    return client.get(location).json()


@pytest.fixture(scope="module")
def followed(stack, tmp_path_factory):
    """The small study (2 classes x 2 lifetimes) run by ``demisurv study --api``, and the same
    study by ``demisurv study --local``."""
    folder = tmp_path_factory.mktemp("study")
    path = folder / "study.json"
    path.write_text(json.dumps(SMALL))
    remote = subprocess.run([DEMISURV, "study", str(path), "--api", stack.base_url, "--out",
                             str(folder / "api")], capture_output=True, text=True, timeout=600,
                            env=stack.env | {"DEMISURV_API_KEY": stack.admin_key})
    assert remote.returncode == 0, remote.stderr
    local = subprocess.run([DEMISURV, "study", str(path), "--local", "--processes", "2",
                            "--out", str(folder / "local")], capture_output=True, text=True,
                           timeout=600)
    assert local.returncode == 0, local.stderr
    return folder, remote.stderr


def test_every_cell_of_a_study_has_the_front_of_its_scenario_optimised_alone(stack, followed):
    folder, stderr = followed
    location = stderr.split(stack.base_url, 1)[1].split()[0]
    with stack.client() as c:
        study = c.get(location).json()
        assert study["status"] == "completed" and study["progress"]["completed"] == 4
        cells = expand(StudyRequest.model_validate(SMALL), 100)
        for cell, entry in zip(cells, study["cells"]):
            job = c.get(entry["links"]["self"]).json()
            assert job["links"]["study"] == location
            alone = run_local(cell.request, material_table(), processes=2)
            assert designs(job["result"]["front"]) == designs(alone["front"]), cell.values


def test_the_cli_writes_the_summary_the_same_through_the_service_and_locally(followed):
    folder, stderr = followed
    assert "submitted" in stderr and "cells 4/4" in stderr
    remote = json.loads((folder / "api/summary.json").read_text())
    local = json.loads((folder / "local/summary.json").read_text())
    assert [r["cell"] for r in remote] == [
        {"spacecraft.mass_kg": m, "mission.lifetime_years": y} for m in (1000, 2000)
        for y in (3, 10)]
    assert without_jobs(remote) == without_jobs(local)
    for row in remote:
        assert row["front_size"] == sum(row["materials"].values()) == sum(row["shapes"].values())
        assert row["lmf_gap"] == pytest.approx(row["max_lmf"] - row["min_lmf"])
    lines = (folder / "api/summary.csv").read_text().splitlines()
    assert len(lines) == 5 and lines[0].startswith("spacecraft.mass_kg,mission.lifetime_years")
    for name in ("min_pnp.png", "lmf_gap.png", "composition.png"):
        assert (folder / "api" / name).read_bytes()[:4] == b"\x89PNG"
    with zipfile.ZipFile(folder / "api/fronts.zip") as archive:
        fronts = sorted(n for n in archive.namelist() if n.endswith("front.json"))
        assert len(fronts) == 4
        assert [len(json.loads(archive.read(n))) for n in fronts] == [r["front_size"]
                                                                      for r in remote]


def test_the_study_serves_its_summary_as_json_and_csv_and_its_plots_as_png_and_svg(stack,
                                                                                  followed):
    _, stderr = followed
    location = stderr.split(stack.base_url, 1)[1].split()[0]
    with stack.client() as c:
        rows = c.get(f"{location}/summary").json()
        as_csv = c.get(f"{location}/summary", headers={"Accept": "text/csv"})
        svg = c.get(f"{location}/plots/lmf_gap.svg")
        unknown = c.get(f"{location}/plots/pareto.png")
        archive = zipfile.ZipFile(io.BytesIO(c.get(f"{location}/fronts.zip").content))
    assert len(rows) == 4 and as_csv.headers["content-type"].startswith("text/csv")
    assert svg.headers["content-type"].startswith("image/svg+xml") and b"<svg" in svg.content
    assert unknown.status_code == 404
    assert json.loads(archive.read("summary.json")) == rows


def test_cancelling_a_study_stops_every_cell(stack):
    study = json.loads(json.dumps(SMALL))
    study["base"]["optimiser"].update(generations=400)
    study["axes"] = {"mission.lifetime_years": [3, 10], "spacecraft.mass_kg": [1000, 2000]}
    with stack.client() as c:
        response = c.post("/v1/studies", json=study)
        assert response.status_code == 202, response.text
        location = response.headers["location"]
        wait_until(lambda: any((cell["progress"] or {}).get("generation", 0) >= 2
                               for cell in c.get(location).json()["cells"]), 240,
                   "a cell two generations in")
        assert c.delete(location).status_code == 202
        finished = wait_for_study(c, location, timeout=120)
        assert finished["status"] == "cancelled"
        # in the order given (PostgreSQL's jsonb, the stored request's, sorts keys by length)
        assert finished["axes"] == ["mission.lifetime_years", "spacecraft.mass_kg"]
        assert [cell["status"] for cell in finished["cells"]] == ["cancelled"] * 4
        for cell in finished["cells"]:
            job = c.get(cell["links"]["self"]).json()
            assert job["status"] == "cancelled"
            assert (job["progress"] or {}).get("generation", 0) < 400
        assert c.delete(location).status_code == 409
        assert len(c.get(f"{location}/summary").json()) == 4  # final: served, no measures
        assert c.get(f"{location}/summary").json()[0]["front_size"] is None


def test_a_study_runs_at_most_its_share_of_cells_at_once(stack):
    # six cells, DEMISURV_STUDY_RUNNING_CELLS = 4 (the default): the fifth cell starts only
    # after one of the first four finished, the sixth after two
    study = json.loads(json.dumps(SMALL))
    study["base"]["optimiser"].update(generations=2)
    study["axes"] = {"optimiser.seed": [21, 22, 23, 24, 25, 26]}
    with stack.client() as c:
        location = c.post("/v1/studies", json=study).headers["location"]
        finished = wait_for_study(c, location)
        assert finished["status"] == "completed"
        times = [c.get(cell["links"]["self"]).json() for cell in finished["cells"]]
    started = [datetime.fromisoformat(j["started_at"]) for j in times]
    ended = sorted(datetime.fromisoformat(j["finished_at"]) for j in times)
    running = finished["progress"]["running_cells"]
    assert running == 4
    for j in range(running, len(times)):
        assert started[j] >= ended[j - running], (j, started, ended)


SPACECRAFT = json.loads((ROOT / "examples/studies/spacecraft-study.json").read_text())


def test_a_spacecraft_study_through_the_stack_has_each_cells_front_and_the_local_summary(stack):
    """Two cells of the spacecraft example (3 and 10 years, its two objectives), small: each
    cell's front is its input optimised alone, the summary and the plots the service serves
    are the local study's."""
    from services.optimisation.spacecraft_design.local import run_local as run_spacecraft
    from services.optimisation.study.local import run_study_local

    study = json.loads(json.dumps(SPACECRAFT))
    study["base"]["optimiser"].update(population=8, generations=3)
    study["axes"] = {"document.mission.lifetime_years": [3, 10]}
    cells = expand(StudyRequest.model_validate(study), 100)
    local_rows, _ = run_study_local(cells, material_table(), processes=2)
    with stack.client() as c:
        response = c.post("/v1/studies", json=study)
        assert response.status_code == 202, response.text
        location = response.headers["location"]
        finished = wait_for_study(c, location, timeout=300)
        assert finished["status"] == "completed", finished
        for cell, entry in zip(cells, finished["cells"]):
            front = c.get(entry["links"]["self"]).json()["result"]["front"]
            alone = run_spacecraft(cell.request, material_table(), processes=2)["front"]
            assert [(r["design_key"], r["objectives"]) for r in front] == [
                (r["design_key"], r["objectives"]) for r in alone], cell.values
        rows = c.get(f"{location}/summary").json()
        plot = c.get(f"{location}/plots/composition.png")
    assert without_jobs(rows) == without_jobs(local_rows)
    assert rows[1]["min_pnp"] < rows[0]["min_pnp"]  # ten years: less survivable fronts
    assert plot.status_code == 200 and plot.content[:4] == b"\x89PNG"
