"""A study whose base is a spacecraft optimisation input: its paths (by id into the document's
components, by index into the lists), the cells refused by the schema and by the checks of a
standalone optimisation, its cells' fronts as their axis values say, and their summary."""

import copy
import json
from pathlib import Path

import pytest

from models.materials import material_table
from services.job_checks import check_optimisation
from services.optimisation.job_input import optimisation_input, optimisation_request
from services.optimisation.quality import unit_hypervolume
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.optimisation.study.local import run_study_local
from services.optimisation.study.plots import PLOTS, study_figure
from services.optimisation.study.schema import StudyRequest, check_cells, expand
from services.optimisation.study.summary import cell_summary, fronts_zip, summary_csv
from services.platform.errors import InputError, format_loc
from services.platform.settings import Settings

ROOT = Path(__file__).resolve().parents[4]
STUDY = json.loads((ROOT / "examples/studies/spacecraft-study.json").read_text())
BASE = STUDY["base"]
TANK = "document.spacecraft.components[tanks]"


def study(axes=None, cells=None, **base_changes) -> StudyRequest:
    base = copy.deepcopy(BASE) | base_changes
    return StudyRequest.model_validate({"base": base} | ({"axes": axes} if axes else {})
                                       | ({"cells": cells} if cells else {}))


def fields(exc: pytest.ExceptionInfo) -> dict[str, str]:
    return {format_loc(loc): message for loc, message in exc.value.errors}


def gateway_check(request, table):
    check_optimisation(Settings(), request, table)


def test_the_base_is_told_apart_by_its_kind_and_its_cells_are_spacecraft_inputs():
    cells = expand(StudyRequest.model_validate(STUDY), 100)
    assert all(isinstance(c.request, SpacecraftOptimisation) for c in cells)
    assert [(c.request.document.mission.lifetime_years, len(c.request.objectives))
            for c in cells] == [(3, 2), (3, 3), (10, 2), (10, 3)]
    # every other field is the base's
    assert all(c.request.variables == cells[0].request.variables for c in cells)


def test_a_components_field_is_selected_by_its_id_and_a_lists_item_by_its_index():
    cells = expand(study(cells=[{f"{TANK}.meop_mpa": 0.5, "variables[2].max": 4.0,
                                 "optimiser.seed": 7}]), 100)
    request = cells[0].request
    assert request.document.spacecraft.components[0].meop_mpa == 0.5
    assert (request.variables[2].path, request.variables[2].max) == (
        "components[tanks].thickness_mm", 4.0)
    assert request.optimiser.seed == 7
    # a constraint list set whole, then a constraint's field by index
    with_limit = study(axes={"constraints[0].max_kg": [40, 80]},
                       constraints=[{"type": "mass", "max_kg": 60, "component_kind": "tank"}])
    assert [c.request.constraints[0].max_kg for c in expand(with_limit, 100)] == [40, 80]


@pytest.mark.parametrize("path, says", [
    ("document.mission.lifetime_yrs", "document.mission has no field 'lifetime_yrs'"),
    ("document.components[tanks].material", "document has no field 'components'"),
    ("document.spacecraft.components[tank].material", "no item with id 'tank' (ids: tanks)"),
    ("document.spacecraft.components.material", "is a list: select its item"),
    ("variables[9].max", "variables has 4 items, selected by index 0 to 3"),
    ("variables[first].max", "selected by index"),
    ("constraints[0].max", "constraints is empty in the base"),
    ("optimiser.seed.value", "optimiser.seed is a value"),
    ("kind", "a study's cells are all inputs of one kind"),
])
def test_a_path_that_names_no_field_of_the_spacecraft_input_is_refused_naming_it(path, says):
    with pytest.raises(InputError) as exc:
        expand(study(axes={path: [1]}), 100)
    assert says in fields(exc)[f"axes.{path}"]


def test_an_explicit_cells_bad_path_is_named_with_the_cell():
    with pytest.raises(InputError) as exc:
        expand(study(cells=[{"optimiser.seed": 1}, {"document.orbit.altitude": 700}]), 100)
    assert list(fields(exc)) == ["cells[1].document.orbit.altitude"]


def test_a_path_inside_another_of_the_same_cell_is_refused():
    with pytest.raises(InputError) as exc:
        expand(study(axes={"document.mission": [{"lifetime_years": 5}],
                           "document.mission.lifetime_years": [3]}), 100)
    assert "lies inside document.mission" in fields(exc)["axes.document.mission.lifetime_years"]


def test_a_value_the_schema_refuses_is_named_in_the_cell_with_its_values():
    with pytest.raises(InputError) as exc:
        expand(study(axes={"document.mission.lifetime_years": [3, 500]}), 100)
    message = fields(exc)["cells[1].document.mission.lifetime_years"]
    assert "less than or equal to 100" in message
    assert '"document.mission.lifetime_years": 500' in message


def test_each_cell_passes_the_design_space_checks_against_its_document_and_the_materials():
    cells = expand(study(axes={"variables[0].choices": [["A316"], ["A316", "Unobtainium"]]}),
                   100)
    with pytest.raises(InputError) as exc:
        check_cells(cells, material_table(), gateway_check)
    (field, message), = fields(exc).items()
    assert field == "cells[1].variables[0].path"
    assert "'Unobtainium' is not in the material table" in message
    assert '"variables[0].choices": ["A316", "Unobtainium"]' in message


def test_each_cell_passes_the_gateway_checks_of_its_objectives_and_constraints():
    # the base ranks LMF on a grid: a cell whose objectives drop LMF is refused as alone
    cells = expand(study(axes={"objectives": [["liquid_mass_fraction", "total_mass_kg"],
                                              ["casualty_expectation", "total_mass_kg"]]},
                         resolution={"liquid_mass_fraction": 0.001}), 100)
    with pytest.raises(InputError) as exc:
        check_cells(cells, material_table(), gateway_check)
    assert list(fields(exc)) == ["cells[1].resolution.liquid_mass_fraction"]


def test_a_cells_job_stores_the_input_a_standalone_optimisation_of_it_stores():
    cell = expand(StudyRequest.model_validate(STUDY), 100)[3]
    stored = optimisation_input(cell.request)
    assert optimisation_request(stored) == SpacecraftOptimisation.model_validate(
        optimisation_request(stored)).model_dump(mode="json", by_alias=True)
    assert optimisation_request(stored)["document"]["mission"]["lifetime_years"] == 10
    assert optimisation_request(stored)["document"]["schema"] == "demisurv.spacecraft/1"


# -- the summary of spacecraft cells

def _design(material, quantity, shape, lmf, pnp, ec, mass, harmful, index, scores):
    return {"feasible": True, "objectives": scores, "constraint_violation": 0.0,
            "variables": {"components[tanks].material": material,
                          "components[tanks].quantity": quantity,
                          "components[tanks].thickness_mm": 1.0,
                          "components[tanks].shape": shape},
            "demise": {"casualty_expectation": ec, "liquid_mass_fraction": lmf,
                       "demisability_index": index, "harmful_copies": harmful},
            "survivability": {"probability_of_no_penetration": pnp},
            "check": {"mass_kg": mass}, "design_key": f"k{lmf}", "violations": {}}


FRONT = [_design("Ti-6Al-4V", 1, "sphere", 0.0, 0.99, 4.6e-4, 30.0, 7, 0.18, [0.0, 0.99]),
         _design("Al-6061-T6", 3, "sphere", 0.6, 0.97, 4.4e-4, 12.0, 6, 0.25, [0.6, 0.97]),
         _design("Al-6061-T6", 3, "cylinder", 1.0, 0.90, 4.3e-4, 10.0, 6, 0.28, [1.0, 0.90])]
REQUEST = optimisation_request(optimisation_input(expand(StudyRequest.model_validate(STUDY),
                                                         100)[0].request))


def test_a_spacecraft_cells_summary_has_every_figures_range_on_its_front():
    row = cell_summary(0, {"document.mission.lifetime_years": 3}, "job", "completed", FRONT,
                       REQUEST)
    assert row["front_size"] == 3
    assert row["objectives"] == ["liquid_mass_fraction", "probability_of_no_penetration"]
    assert (row["min_pnp"], row["max_pnp"]) == (0.90, 0.99)
    assert (row["min_lmf"], row["max_lmf"], row["lmf_gap"]) == (0.0, 1.0, 1.0)
    assert (row["min_casualty_expectation"], row["max_casualty_expectation"]) == (4.3e-4, 4.6e-4)
    assert (row["min_components_mass_kg"], row["max_components_mass_kg"]) == (10.0, 30.0)
    assert (row["min_harmful_fragments"], row["max_harmful_fragments"]) == (6, 7)
    assert (row["min_demisability_index"], row["max_demisability_index"]) == (0.18, 0.28)
    # the unit square against the origin, strips by decreasing first score
    assert row["hypervolume"] == pytest.approx(1.0 * 0.90 + 0.6 * (0.97 - 0.90)
                                               + 0.0 * (0.99 - 0.97))


def test_a_spacecraft_cells_composition_counts_each_categorical_and_quantity_variable():
    row = cell_summary(0, {}, "job", "completed", FRONT, REQUEST)
    assert row["composition"] == {
        "components[tanks].material": {"Al-6061-T6": 2, "Ti-6Al-4V": 1, "A316": 0},
        "components[tanks].quantity": {"1": 1, "2": 0, "3": 2},
        "components[tanks].shape": {"sphere": 2, "cylinder": 1}}  # no thickness: continuous


def test_three_objective_scores_have_their_hypervolume_in_the_unit_cube():
    assert unit_hypervolume([(0.5, 0.5, 0.5), (1.0, 1.0, 0.2)]) == pytest.approx(
        0.2 + 0.25 * 0.3)
    assert unit_hypervolume([]) == 0.0


def test_a_spacecraft_cell_that_did_not_complete_has_no_measures():
    row = cell_summary(1, {}, "job", "failed", None, REQUEST)
    assert row["status"] == "failed" and row["front_size"] is None
    assert row["min_pnp"] is None and row["composition"] == {}


def test_the_spacecraft_summary_csv_has_the_composition_by_path_and_the_axis_once():
    axes = ["document.mission.lifetime_years", "objectives"]
    rows = [cell_summary(0, {axes[0]: 3, axes[1]: REQUEST["objectives"]}, "a", "completed",
                         FRONT, REQUEST),
            cell_summary(1, {axes[0]: 10, axes[1]: REQUEST["objectives"]}, "b", "cancelled",
                         None, REQUEST)]
    lines = summary_csv(rows, axes).splitlines()
    header = lines[0].split(",")
    assert header.count("objectives") == 1  # the axis; the measure is the same list
    assert {"min_pnp", "max_components_mass_kg", "hypervolume",
            "components[tanks].material.A316", "components[tanks].quantity.3"} <= set(header)
    assert "materials.A316" not in header and "below_15_j" not in header
    first = next(iter(__import__("csv").reader(lines[1:2])))
    assert first[header.index("components[tanks].quantity.3")] == "2"
    assert first[header.index("max_pnp")] == "0.99"


def test_the_fronts_zip_has_a_spacecraft_cells_front_csv_with_its_variables():
    import io
    import zipfile

    rows = [cell_summary(0, {}, "a", "completed", FRONT, REQUEST)]
    archive = zipfile.ZipFile(io.BytesIO(fronts_zip(rows, [FRONT], [])))
    header = archive.read("cell-000/front.csv").decode().splitlines()[0].split(",")
    assert "components[tanks].material" in header and "probability_of_no_penetration" in header


@pytest.mark.parametrize("name", list(PLOTS))
def test_every_study_plot_renders_spacecraft_cells(name):
    axes = ["document.mission.lifetime_years", "document.spacecraft.mass_kg"]
    rows = [cell_summary(i, {axes[0]: y, axes[1]: m}, str(i), "completed", FRONT, REQUEST)
            for i, (y, m) in enumerate([(3, 1000), (10, 1000), (3, 2000), (10, 2000)])]
    assert study_figure(name, rows, axes, "png")[:4] == b"\x89PNG"


def test_a_composition_without_a_counted_variable_says_so():
    from services.optimisation.study.plots import composition_figure

    request = REQUEST | {"variables": [REQUEST["variables"][2]]}  # the thickness alone
    row = cell_summary(0, {"optimiser.seed": 1}, "a", "completed", FRONT, request)
    figure = composition_figure([row], ["optimiser.seed"])
    assert "no categorical or quantity variable to count" in [t.get_text()
                                                             for t in figure.axes[0].texts]


# -- the cells optimised: their fronts differ as their axis values say

@pytest.fixture(scope="module")
def lifetimes():
    """Two cells, 3 and 10 years, optimised locally (population 8, 3 generations, seed 1)."""
    request = study(axes={"document.mission.lifetime_years": [3, 10]},
                    optimiser=BASE["optimiser"] | {"population": 8, "generations": 3})
    cells = expand(request, 100)
    check_cells(cells, material_table(), gateway_check)
    return run_study_local(cells, material_table(), processes=1)


def test_a_longer_mission_lowers_pnp_on_the_front(lifetimes):
    (short, long_), fronts = lifetimes
    assert short["status"] == long_["status"] == "completed" and all(fronts)
    assert long_["max_pnp"] < short["max_pnp"] - 1e-3
    assert long_["min_pnp"] < short["min_pnp"] - 1e-3
    # the demise half does not read the lifetime: the same LMF range
    assert (long_["min_lmf"], long_["max_lmf"]) == (short["min_lmf"], short["max_lmf"])


def test_a_local_cells_row_is_its_front_summarised(lifetimes):
    rows, fronts = lifetimes
    for row, front in zip(rows, fronts):
        pnp = [r["survivability"]["probability_of_no_penetration"] for r in front]
        assert row["front_size"] == len(front) > 0
        assert (row["min_pnp"], row["max_pnp"]) == (min(pnp), max(pnp))
        assert sum(row["composition"]["components[tanks].shape"].values()) == len(front)
