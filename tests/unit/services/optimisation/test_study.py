"""A study's cells, its checks, its release of cells (the fair share), its summary and plots."""

import json
from pathlib import Path

import pytest

from models.materials import material_table
from services.optimisation.scenario import Scenario
from services.optimisation.scenario_checks import check_scenario
from services.optimisation.study.schema import (StudyRequest, check_cells, expand, path_error,
                                         study_axes)
from services.optimisation.study.jobs import (cancel_study, cell_jobs, create_study, release,
                                              study_view)
from services.optimisation.study.plots import PLOTS, study_figure
from services.optimisation.study.summary import cell_summary, summary_csv
from services.platform import dispatch, jobs
from services.platform.db import session_scope
from services.platform.errors import InputError
from services.platform.orm import Job, Study

ROOT = Path(__file__).resolve().parents[4]
REFERENCE_STUDY = json.loads((ROOT / "examples/studies/reference-study.json").read_text())


def fields(exc: pytest.ExceptionInfo) -> dict[str, str]:
    from services.platform.errors import format_loc

    return {format_loc(loc): message for loc, message in exc.value.errors}


def test_the_reference_study_has_the_48_scenarios_of_examples_optimisation_as_its_cells():
    cells = expand(StudyRequest.model_validate(REFERENCE_STUDY), max_cells=100)
    assert len(cells) == 48
    for cell in cells:
        values = cell.values
        name = (f"sc{values['spacecraft.mass_kg']}_{values['mission.lifetime_years']}y_"
                f"{values['design_space.tanks.max']}tanks.json")
        example = json.loads((ROOT / "examples/optimisation" / name).read_text())
        assert cell.request == Scenario.model_validate(example), name
    names = {p.name for p in (ROOT / "examples/optimisation").glob("sc*.json")}
    assert len(names) == 48  # and every example file is a cell (48 distinct cells, 48 files)


def test_axes_expand_to_their_cartesian_product_last_axis_fastest():
    request = StudyRequest.model_validate({"axes": {"spacecraft.mass_kg": [500, 1000],
                                                    "mission.lifetime_years": [3, 5, 7]}})
    cells = expand(request, 100)
    assert [c.values for c in cells] == [
        {"spacecraft.mass_kg": m, "mission.lifetime_years": y}
        for m in (500, 1000) for y in (3, 5, 7)]
    assert [(c.request.spacecraft.mass_kg, c.request.mission.lifetime_years)
            for c in cells] == [(m, y) for m in (500, 1000) for y in (3, 5, 7)]


def test_explicit_cells_set_only_their_own_fields_over_the_base():
    request = StudyRequest.model_validate({
        "base": {"mission": {"lifetime_years": 4}},
        "cells": [{"spacecraft.mass_kg": 500}, {"design_space.tanks.max": 6}]})
    first, second = expand(request, 100)
    assert (first.request.spacecraft.mass_kg, first.request.mission.lifetime_years) == (500, 4)
    assert (second.request.design_space.tanks.max, second.request.spacecraft.mass_kg) == (6, 2000)
    assert study_axes([c.values for c in (first, second)]) == [
        "spacecraft.mass_kg", "design_space.tanks.max"]


@pytest.mark.parametrize("path", ["mission.lifetime_yers", "spacecraft.mass_kg.value",
                                  "orbit", "design_space.tanks.most", "colour"])
def test_a_path_that_names_no_scenario_field_is_refused_naming_axes_path(path):
    if path == "orbit":  # a block is a field too: its value replaces the block
        assert path_error(Scenario(), path) is None
        return
    request = StudyRequest.model_validate({"axes": {path: [1]}})
    with pytest.raises(InputError) as exc:
        expand(request, 100)
    assert "unknown scenario field" in fields(exc)[f"axes.{path}"]


def test_an_axis_without_values_is_refused_by_the_schema_naming_it():
    from pydantic import ValidationError

    with pytest.raises(ValidationError) as exc:
        StudyRequest.model_validate({"axes": {"mission.lifetime_years": []}})
    assert exc.value.errors()[0]["loc"] == ("axes", "mission.lifetime_years")


def test_more_cells_than_the_limit_are_refused_naming_the_setting():
    request = StudyRequest.model_validate({"axes": {"optimiser.seed": list(range(11)),
                                                    "mission.lifetime_years": [3, 5]}})
    with pytest.raises(InputError) as exc:
        expand(request, max_cells=20)
    assert "22 cells" in fields(exc)["axes"] and "DEMISURV_MAX_STUDY_CELLS" in fields(exc)["axes"]


def test_neither_or_both_of_axes_and_cells_are_refused():
    with pytest.raises(InputError) as neither:
        expand(StudyRequest.model_validate({}), 100)
    assert "axes" in fields(neither)
    with pytest.raises(InputError) as both:
        expand(StudyRequest.model_validate({"axes": {"optimiser.seed": [1]},
                                            "cells": [{"optimiser.seed": 2}]}), 100)
    assert "cells" in fields(both)


def test_a_cell_the_scenario_schema_refuses_is_named_with_its_values():
    request = StudyRequest.model_validate({"axes": {"mission.lifetime_years": [3, 500]}})
    with pytest.raises(InputError) as exc:
        expand(request, 100)
    message = fields(exc)["cells[1].mission.lifetime_years"]
    assert "less than or equal to 100" in message and '"mission.lifetime_years": 500' in message


def test_a_cell_that_fails_the_scenario_checks_is_named():
    # 1500 kg/m^3 makes the cube small: 4 to 6 tanks do not fit (check_scenario's fit rule)
    request = StudyRequest.model_validate({
        "base": {"spacecraft": {"density_kg_m3": 1500}},
        "axes": {"design_space.tanks.min": [1, 4], "design_space.tanks.max": [6]}})
    cells = expand(request, 100)
    with pytest.raises(InputError) as exc:
        check_cells(cells, material_table(), check_scenario)
    assert list(fields(exc)) == ["cells[1].design_space.tanks"]


FRONT = [
    {"material": "A316", "shape": "sphere", "tanks": 1, "liquid_mass_fraction": 0.2,
     "probability_of_no_penetration": 0.99, "mass_ratio": 0.3, "impact_energy_j": 900.0,
     "casualty_expectation": 2e-5, "objectives": [0.2, 0.99], "constraint_violation": 0.0},
    {"material": "Al-6061-T6", "shape": "cylinder", "tanks": 3, "liquid_mass_fraction": 0.9,
     "probability_of_no_penetration": 0.95, "mass_ratio": 0.1, "impact_energy_j": 0.0,
     "casualty_expectation": 0.0, "objectives": [0.9, 0.95], "constraint_violation": 0.0},
    {"material": "Al-6061-T6", "shape": "sphere", "tanks": 3, "liquid_mass_fraction": 1.0,
     "probability_of_no_penetration": 0.90, "mass_ratio": 0.12, "impact_energy_j": 14.0,
     "casualty_expectation": 0.0, "objectives": [1.0, 0.90], "constraint_violation": 0.0},
]
DESIGN_SPACE = {"materials": ["Al-6061-T6", "Ti-6Al-4V", "A316"], "shapes": ["sphere", "cylinder"],
                "tanks": {"min": 1, "max": 3}}
#: the cells' input as a cell's job stores it (a tank scenario: its design space is counted)
SCENARIO = {"design_space": DESIGN_SPACE}


def test_a_cells_summary_has_the_fronts_ranges_gap_composition_and_designs_below_15_j():
    row = cell_summary(0, {"mission.lifetime_years": 5}, "job", "completed", FRONT, SCENARIO)
    assert (row["front_size"], row["min_lmf"], row["max_lmf"]) == (3, 0.2, 1.0)
    assert row["lmf_gap"] == pytest.approx(0.8)
    assert (row["min_pnp"], row["max_pnp"]) == (0.90, 0.99)
    assert (row["min_mass_ratio"], row["max_mass_ratio"]) == (0.1, 0.3)
    assert row["materials"] == {"Al-6061-T6": 2, "Ti-6Al-4V": 0, "A316": 1}
    assert row["shapes"] == {"sphere": 2, "cylinder": 1}
    assert row["tanks"] == {"1": 1, "2": 0, "3": 2}
    assert row["below_15_j"] == 2  # 0 J (demised) and 14 J; 900 J is not
    # the front's hypervolume in the unit square, reference point (-0.1, -0.1)
    expected = (0.2 + 0.1) * (0.99 + 0.1) + (0.9 - 0.2) * (0.95 + 0.1) + (1.0 - 0.9) * (0.90 + 0.1)
    assert row["hypervolume"] == pytest.approx(expected)


def test_a_cell_that_did_not_complete_has_its_status_and_no_measures():
    row = cell_summary(1, {"optimiser.seed": 2}, "job", "cancelled", None, SCENARIO)
    assert row["status"] == "cancelled" and row["front_size"] is None and row["materials"] == {}


def test_the_summary_csv_has_a_line_per_cell_with_axes_measures_and_counts():
    rows = [cell_summary(0, {"mission.lifetime_years": 5}, "a", "completed", FRONT, SCENARIO),
            cell_summary(1, {"mission.lifetime_years": 7}, "b", "failed", None, SCENARIO)]
    lines = summary_csv(rows, ["mission.lifetime_years"]).splitlines()
    header = lines[0].split(",")
    assert header[:4] == ["mission.lifetime_years", "index", "job_id", "status"]
    assert "lmf_gap" in header and "materials.A316" in header and "tanks.3" in header
    assert lines[1].split(",")[header.index("materials.A316")] == "1"
    assert lines[2].split(",")[header.index("lmf_gap")] == ""


@pytest.mark.parametrize("name", list(PLOTS))
@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("svg", b"<?xml")])
def test_every_study_plot_renders(name, fmt, magic):
    axes = ["spacecraft.mass_kg", "mission.lifetime_years", "design_space.tanks.max"]
    rows = [cell_summary(i, {"spacecraft.mass_kg": m, "mission.lifetime_years": y,
                             "design_space.tanks.max": 3}, str(i), "completed", FRONT,
                         SCENARIO)
            for i, (m, y) in enumerate([(500, 3), (500, 5), (1000, 3), (1000, 5)])]
    assert study_figure(name, rows, axes, fmt)[:5].startswith(magic)


SHARE = 4  # the key's share of the workers (quota_running_jobs)


def _study(settings, cells: int, running: int, owner: str = "", released_now: int | None = None
           ) -> str:
    request = StudyRequest.model_validate({"axes": {"optimiser.seed": list(range(cells))}})
    with session_scope(settings) as session:
        study_id, released = create_study(session.connection(), request.model_dump(mode="json"),
                                          expand(request, 100), running, owner, SHARE)
        session.commit()
    assert len(released) == (min(cells, running) if released_now is None else released_now)
    return study_id


def test_a_study_releases_its_next_cell_only_when_one_of_its_running_cells_finishes(settings):
    study_id = _study(settings, cells=5, running=2)
    with session_scope(settings) as session:
        assert release(session.connection(), study_id, SHARE) == []  # two running: no room
        first = cell_jobs(session, study_id)[0].id
        jobs.complete_job(session, first, {"front": []})
        released = release(session.connection(), study_id, SHARE)
        session.commit()
        assert released == [cell_jobs(session, study_id)[2].id]
        assert session.get(Study, study_id).released == 3


def test_a_keys_studies_and_jobs_share_its_share_of_the_workers(settings):
    """Two studies of one key release at most SHARE cells between them, its held jobs wait
    behind them, and another key's study has a share of its own."""
    first = _study(settings, cells=3, running=3, owner="alice")
    second = _study(settings, cells=3, running=3, owner="alice", released_now=SHARE - 3)
    _study(settings, cells=3, running=3, owner="bob")
    with session_scope(settings) as session:
        job = jobs.create_job(session, "sweep", {}, "alice", dispatched=False)
        assert dispatch.running(session.connection(), "alice") == SHARE
        # the cells take its share
        assert dispatch.release(session.connection(), "alice", SHARE) == []
        assert release(session.connection(), second, SHARE) == []
        jobs.complete_job(session, cell_jobs(session, first)[0].id, {"front": []})
        # the freed slot, to a cell
        assert len(release(session.connection(), second, SHARE)) == 1
        session.commit()
        assert dispatch.release(session.connection(), "alice", SHARE) == []
        assert session.get(Job, job.id).dispatched_at is None


def test_cancelling_a_study_cancels_its_waiting_cells_and_asks_its_running_ones_to_stop(settings):
    study_id = _study(settings, cells=4, running=2)
    with session_scope(settings) as session:
        assert cancel_study(session, study_id)
        rows = cell_jobs(session, study_id)
        assert [r.status for r in rows] == ["queued", "queued", "cancelled", "cancelled"]
        assert all(jobs.get_job(session, r.id).cancel_requested for r in rows)
        assert release(session.connection(), study_id, SHARE) == []
        for r in rows[:2]:
            jobs.cancel_job(session, r.id)
        view = study_view(session, session.get(Study, study_id))
        assert view["status"] == "cancelled" and view["progress"]["cancelled"] == 4
        assert not cancel_study(session, study_id)  # nothing left to cancel


def test_the_reconcilers_send_no_waiting_cell_and_release_cells_a_failed_one_left(settings):
    from datetime import timedelta

    from services.optimisation.study.reconcile import reconcile as reconcile_studies
    from services.platform import barrier
    from services.platform.leases import Survey
    from services.platform.orm import utcnow
    from services.platform.queue import BrokerContents

    def survey(later_s: float) -> Survey:
        return Survey(settings, None, BrokerContents(settings),
                      utcnow() + timedelta(seconds=later_s))

    study_id = _study(settings, cells=4, running=2)
    sent = []
    # every first step "lost": stale an hour on; only the two released cells are sent again
    counts = barrier.reconcile(settings, lambda *args: sent.append(args), survey(3600))
    with session_scope(settings) as session:
        rows = cell_jobs(session, study_id)
        assert counts["steps"] == 2 and {args[1] for args in sent} == {rows[0].id, rows[1].id}
        jobs.fail_job(session, rows[0].id, "X", "a model error")
    sent.clear()
    counts = reconcile_studies(settings, lambda *args: sent.append(args))
    assert counts["cells"] == 1 and [args[1:] for args in sent] == [(rows[2].id, 0)]


# -- the study's plots, drawn by a worker (services.optimisation.study.artifacts)

def _artifacts(settings, study_id) -> dict:
    from services.platform.orm import StudyArtifact

    with session_scope(settings) as session:
        return {a.name: (a.media_type, a.content) for a in session.query(StudyArtifact)
                .filter_by(study_id=study_id)}


def _complete_with_hook(settings, job_id) -> list[tuple]:
    """What the orchestrator does when a cell's last generation is done."""
    from services.optimisation.study.artifacts import cell_finished

    with session_scope(settings) as session:
        assert jobs.complete_job(session, job_id, {"front": FRONT}, commit=False)
        messages = cell_finished(session, jobs.get_job(session, job_id), SHARE)
        session.commit()
    return messages


def test_a_finishing_cell_releases_the_next_and_the_last_draws_every_plot_as_png_and_svg(settings):
    from services.optimisation.study.artifacts import PLOT_FORMATS, PLOT_NAMES
    from services.platform.queue import OPTIMISATION_STEP

    study_id = _study(settings, cells=3, running=2)
    with session_scope(settings) as session:
        cells = [r.id for r in cell_jobs(session, study_id)]
    assert _complete_with_hook(settings, cells[0]) == [(OPTIMISATION_STEP, cells[2], 0)]
    assert _complete_with_hook(settings, cells[1]) == []
    assert _artifacts(settings, study_id) == {}  # a cell still runs
    assert _complete_with_hook(settings, cells[2]) == []
    stored = _artifacts(settings, study_id)
    assert sorted(stored) == sorted(f"{n}.{f}" for n in PLOT_NAMES for f in PLOT_FORMATS)
    assert all(stored[f"{n}.png"][0] == "image/png" and stored[f"{n}.png"][1][:4] == b"\x89PNG"
               and stored[f"{n}.svg"][0] == "image/svg+xml" and b"<svg" in stored[f"{n}.svg"][1]
               for n in PLOT_NAMES)


def test_the_stored_plots_are_those_the_local_study_draws_from_the_same_summary(settings):
    from services.optimisation.study.jobs import study_results

    study_id = _study(settings, cells=1, running=1)
    with session_scope(settings) as session:
        cell = cell_jobs(session, study_id)[0].id
    _complete_with_hook(settings, cell)
    with session_scope(settings) as session:
        rows, _, axes = study_results(session, session.get(Study, study_id))
    stored = _artifacts(settings, study_id)
    assert stored["min_pnp.png"][1] == study_figure("min_pnp", rows, axes, "png")
    assert stored["composition.svg"][1] == study_figure("composition", rows, axes, "svg")


def test_the_plot_names_are_the_plots_there_are():
    from services.optimisation.study.artifacts import PLOT_NAMES

    assert set(PLOT_NAMES) == set(PLOTS)


def test_a_job_of_no_study_asks_the_study_hook_for_nothing(settings):
    from services.optimisation.study.artifacts import cell_finished

    with session_scope(settings) as session:
        job = jobs.create_job(session, "optimisation", {})
        jobs.cancel_job(session, job.id)
        assert cell_finished(session, jobs.get_job(session, job.id), SHARE) == []


def test_a_study_final_without_its_plots_gets_them_from_the_reconcilers_task_once(settings):
    from services.optimisation.study.artifacts import draw_study_plots
    from services.optimisation.study.reconcile import reconcile as reconcile_studies
    from services.platform.queue import STUDY_PLOTS

    study_id = _study(settings, cells=2, running=2)
    with session_scope(settings) as session:
        for r in cell_jobs(session, study_id):  # failed by their evaluation tasks: no hook ran
            jobs.fail_job(session, r.id, "X", "a model error")
    sent = []
    assert reconcile_studies(settings, lambda *a: sent.append(a))["study_plots"] == 1
    assert sent == [(STUDY_PLOTS, study_id)]
    assert draw_study_plots(settings, study_id)
    assert len(_artifacts(settings, study_id)) == 6
    assert not draw_study_plots(settings, study_id)  # drawn already
    sent.clear()
    assert reconcile_studies(settings, lambda *a: sent.append(a))["study_plots"] == 0
    assert sent == []


def test_a_running_study_gets_no_plots(settings):
    from services.optimisation.study.artifacts import draw_study_plots

    study_id = _study(settings, cells=2, running=1)
    assert not draw_study_plots(settings, study_id)
    assert _artifacts(settings, study_id) == {}


def test_a_purged_study_takes_its_plots_with_it(settings):
    from datetime import timedelta

    from services.platform.orm import utcnow
    from services.platform.retention import purge

    study_id = _study(settings, cells=1, running=1)
    with session_scope(settings) as session:
        cell = cell_jobs(session, study_id)[0].id
    _complete_with_hook(settings, cell)
    assert _artifacts(settings, study_id)
    purged, _ = purge(settings, utcnow() + timedelta(days=1), batch=10)
    assert purged.studies == 1 and _artifacts(settings, study_id) == {}


def test_a_plot_that_cannot_be_drawn_leaves_the_cell_completed_and_stores_no_plot(settings,
                                                                                  monkeypatch):
    from services.optimisation.study import plots

    def broken(name, rows, axes, fmt):
        if name == "composition":
            raise ValueError("a figure bug")
        return b"drawn"

    monkeypatch.setattr(plots, "study_figure", broken)
    study_id = _study(settings, cells=1, running=1)
    with session_scope(settings) as session:
        cell = cell_jobs(session, study_id)[0].id
    assert _complete_with_hook(settings, cell) == []
    with session_scope(settings) as session:
        assert jobs.get_job(session, cell).status == "completed"
    assert _artifacts(settings, study_id) == {}  # none, not some: the reconciler's task redraws


def test_a_cell_the_engine_fails_runs_the_hooks_of_its_kind_too(settings, monkeypatch):
    from services.optimisation import orchestrator
    from services.optimisation.study.artifacts import cell_finished_hook
    from services.platform import hooks
    from services.platform.queue import OPTIMISATION_STEP

    monkeypatch.setattr(hooks, "_hooks", {})
    # as the workers' composition root does
    hooks.on_finish("optimisation", cell_finished_hook(SHARE))
    study_id = _study(settings, cells=2, running=1)
    with session_scope(settings) as session:
        cells = [r.id for r in cell_jobs(session, study_id)]
    sent = []
    orchestrator.fail(settings, cells[0], "ValueError", "a model error", lambda *a: sent.append(a))
    assert sent == [(OPTIMISATION_STEP, cells[1], 0)]
    orchestrator.fail(settings, cells[1], "ValueError", "a model error", lambda *a: sent.append(a))
    orchestrator.fail(settings, cells[1], "ValueError", "again", lambda *a: sent.append(a))
    assert len(sent) == 1 and len(_artifacts(settings, study_id)) == 6
    with session_scope(settings) as session:
        assert study_view(session, session.get(Study, study_id))["status"] == "failed"
        assert jobs.get_job(session, cells[1]).error["message"] == "a model error"
