"""POST /v1/studies: bad studies refused with 422 naming the field; a good one creates one
queued optimisation per cell, linked to the study (no worker consumes the queue here)."""

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
SMALL = json.loads((ROOT / "examples/studies/small-study.json").read_text())


def fields_of(response):
    return {e["field"]: e["message"] for e in response.json()["errors"]}


def test_an_unknown_axis_path_is_refused_naming_axes_and_the_path(client):
    response = client.post("/v1/studies", json=SMALL | {"axes": {"mission.lifetime_yrs": [3]}})
    assert response.status_code == 422
    assert "unknown scenario field" in fields_of(response)["axes.mission.lifetime_yrs"]


def test_an_empty_axis_is_refused_naming_it(client):
    response = client.post("/v1/studies", json=SMALL | {"axes": {"mission.lifetime_years": []}})
    assert response.status_code == 422
    assert "at least 1 item" in fields_of(response)["axes.mission.lifetime_years"]


def test_a_cell_with_an_unknown_material_is_refused_naming_the_cell(client):
    study = SMALL | {"axes": {"spacecraft.wall.material": ["Al-6061-T6", "Unobtainium"]}}
    response = client.post("/v1/studies", json=study)
    assert response.status_code == 422
    assert list(fields_of(response)) == ["cells[1].spacecraft.wall.material"]


def test_too_many_cells_are_refused_naming_the_setting(client):
    study = SMALL | {"axes": {"optimiser.seed": list(range(101))}}
    response = client.post("/v1/studies", json=study)
    assert response.status_code == 422
    assert "DEMISURV_MAX_STUDY_CELLS" in fields_of(response)["axes"]


def test_a_study_is_one_queued_optimisation_per_cell_linked_to_it(client):
    response = client.post("/v1/studies", json=SMALL)
    assert response.status_code == 202, response.text
    location = response.headers["location"]
    study = client.get(location).json()
    assert [c["cell"] for c in study["cells"]] == [
        {"spacecraft.mass_kg": m, "mission.lifetime_years": y} for m in (1000, 2000)
        for y in (3, 10)]
    assert study["status"] == "queued" and study["progress"]["queued"] == 4
    cell = client.get(study["cells"][3]["links"]["self"]).json()
    assert cell["links"]["study"] == location
    # the cell's input is the scenario of its cell: posting it runs that cell on its own
    assert client.get(cell["links"]["input"]).json() == cell["input"]["scenario"]
    assert cell["input"]["scenario"]["spacecraft"]["mass_kg"] == 2000
    assert cell["input"]["scenario"]["mission"]["lifetime_years"] == 10
    assert client.get(f"{location}/summary").status_code == 409  # cells not finished


def test_deleting_a_study_cancels_every_cell_then_refuses_a_second_time(client):
    location = client.post("/v1/studies", json=SMALL).headers["location"]
    assert client.delete(location).status_code == 202
    study = client.get(location).json()
    assert study["cancel_requested"] is True
    for cell in study["cells"]:
        assert client.get(cell["links"]["self"]).json()["status"] in ("queued", "cancelled")
    assert client.get("/v1/studies/nope").status_code == 404


def test_a_studys_plots_are_the_bytes_a_worker_stored_once_it_is_final(client, settings):
    from services.optimisation.study.artifacts import draw_study_plots, study_artifact
    from services.platform import jobs
    from services.platform.db import session_scope

    location = client.post("/v1/studies", json=SMALL).headers["location"]
    plot = f"{location}/plots/lmf_gap.svg"
    assert client.get(plot).status_code == 409  # its cells are not finished
    client.delete(location)
    with session_scope(settings) as session:
        for cell in client.get(location).json()["cells"]:
            jobs.cancel_job(session, cell["job_id"])
    assert client.get(location).json()["status"] == "cancelled"
    assert client.get(plot).status_code == 409  # final, not drawn yet
    assert draw_study_plots(settings, location.rsplit("/", 1)[1])
    served = client.get(plot)
    with session_scope(settings) as session:
        stored = study_artifact(session, location.rsplit("/", 1)[1], "lmf_gap.svg")
        assert served.status_code == 200 and served.content == stored.content
    assert served.headers["content-type"].startswith("image/svg+xml")
    assert client.get(f"{location}/plots/min_pnp.png").content[:4] == b"\x89PNG"
    assert client.get(f"{location}/plots/pareto.png").status_code == 404


def test_the_studies_list_pages_newest_first_with_a_cursor_and_repeats_none(client):
    made = [client.post("/v1/studies", json=SMALL | {"name": f"study {k}"})
            .headers["location"].rsplit("/", 1)[1] for k in range(3)]
    first = client.get("/v1/studies", params={"limit": 2}).json()
    assert first["next_cursor"] is not None and len(first["items"]) == 2
    second = client.get("/v1/studies", params={"limit": 2, "cursor": first["next_cursor"]}).json()
    assert second["next_cursor"] is None
    listed = [item["id"] for item in first["items"] + second["items"]]
    assert listed == made[::-1]  # newest first, each once
    assert [item["name"] for item in first["items"]] == ["study 2", "study 1"]


def test_one_cell_studies_take_their_keys_share_of_the_workers_as_its_jobs_do(settings):
    """The audit (issue 26): 40 one-cell studies ran 36 optimisations at once for a key of
    share 4, another key's optimisation taking 6.1 s instead of 1.1 s. A key's cells and jobs
    together go to the workers at most quota_running_jobs at a time, also while its cells run;
    another key's job goes at once."""
    from fastapi.testclient import TestClient
    from sqlalchemy import func, select, update

    from api.main import create_app
    from services.platform.db import session_scope
    from services.platform.keys import create_key
    from services.platform.orm import ApiKey, Job

    auth = settings.model_copy(update={"auth": True})
    share = auth.quota_running_jobs
    with session_scope(auth) as session:
        tokens = {name: create_key(session, name) for name in ("alice", "bob")}
        owners = {name: session.scalar(select(ApiKey.id).where(ApiKey.name == name))
                  for name in tokens}
    app = create_app(auth)

    def post(name: str, path: str, body: dict) -> None:
        with TestClient(app, headers={"Authorization": f"Bearer {tokens[name]}"}) as client:
            response = client.post(path, json=body)
        assert response.status_code == 202, response.text

    def sent(name: str) -> int:
        """The key's unfinished jobs and cells sent to the workers."""
        with session_scope(auth) as session:
            return session.scalar(select(func.count()).select_from(Job).where(
                Job.owner == owners[name], Job.dispatched_at.is_not(None),
                Job.status.in_(("queued", "running"))))

    for seed in range(3 * share):
        post("alice", "/v1/studies", SMALL | {"axes": {"optimiser.seed": [seed]}})
    assert sent("alice") == share
    with session_scope(auth) as session:  # the workers start what they were sent
        session.execute(update(Job).where(Job.owner == owners["alice"],
                                          Job.dispatched_at.is_not(None))
                        .values(status="running"))
        session.commit()
    post("alice", "/v1/studies", SMALL | {"axes": {"optimiser.seed": [99]}})
    post("alice", "/v1/optimisations", SMALL["base"])
    assert sent("alice") == share
    post("bob", "/v1/optimisations", SMALL["base"])
    assert sent("bob") == 1


# -- a study over a spacecraft optimisation input ("kind": "spacecraft")

SPACECRAFT = json.loads((ROOT / "examples/studies/spacecraft-study.json").read_text())


def test_a_spacecraft_study_is_one_queued_spacecraft_optimisation_per_cell(client):
    response = client.post("/v1/studies", json=SPACECRAFT)
    assert response.status_code == 202, response.text
    study = client.get(response.headers["location"]).json()
    assert study["axes"] == ["document.mission.lifetime_years", "objectives"]
    assert study["progress"]["queued"] == 4
    cell = client.get(study["cells"][3]["links"]["self"]).json()
    stored = cell["input"]["spacecraft_optimisation"]
    assert stored["kind"] == "spacecraft" and stored["document"]["schema"] == "demisurv.spacecraft/1"
    assert stored["document"]["mission"]["lifetime_years"] == 10
    assert stored["objectives"] == ["casualty_expectation", "probability_of_no_penetration",
                                    "total_mass_kg"]
    # posting the cell's input runs that cell on its own
    alone = client.get(cell["links"]["input"]).json()
    assert alone == stored
    assert client.post("/v1/optimisations", json=alone).status_code == 202


def test_a_spacecraft_studys_unknown_path_is_refused_naming_axes_and_the_path(client):
    path = "document.spacecraft.components[tank].material"
    response = client.post("/v1/studies", json=SPACECRAFT | {"axes": {path: ["A316"]}})
    assert response.status_code == 422
    assert "no item with id 'tank'" in fields_of(response)[f"axes.{path}"]


def test_a_spacecraft_base_the_schema_refuses_is_named_in_the_base(client):
    base = json.loads(json.dumps(SPACECRAFT["base"]))
    base["objectives"] = ["liquid_mass_fraction"]
    response = client.post("/v1/studies", json=SPACECRAFT | {"base": base})
    assert response.status_code == 422
    assert list(fields_of(response)) == ["base.objectives"]


def test_a_spacecraft_cell_the_design_space_checks_refuse_is_named_with_its_values(client):
    axes = {"variables[1].max": [3, 20_000]}
    response = client.post("/v1/studies", json=SPACECRAFT | {"axes": axes})
    assert response.status_code == 422
    errors = fields_of(response)
    assert list(errors) == ["cells[1].variables[1].path"]
    assert "outside the schema's bounds" in errors["cells[1].variables[1].path"]
    assert '"variables[1].max": 20000' in errors["cells[1].variables[1].path"]


def test_a_spacecraft_documents_bad_field_is_named_from_the_document_alone_and_in_a_base(client):
    """"document" is also a union tag of the analyses' bodies: it stays in the path of a
    spacecraft optimisation's field, posted alone or as a study's base."""
    base = json.loads(json.dumps(SPACECRAFT["base"]))
    base["document"]["mission"]["lifetime_years"] = 500
    alone = client.post("/v1/optimisations", json=base)
    assert alone.status_code == 422
    assert list(fields_of(alone)) == ["document.mission.lifetime_years"]
    study = client.post("/v1/studies", json=SPACECRAFT | {"base": base})
    assert study.status_code == 422
    assert list(fields_of(study)) == ["base.document.mission.lifetime_years"]
