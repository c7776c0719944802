"""Attachment variables and positions along an attachment in a spacecraft design space: the
gateway's refusals naming the variable and the rule, decoding that puts each copy against its
face or panel (the placement check then passes), the attachment changing the re-entry tree,
E_c and the front, and designs keyed by their attachment."""

from __future__ import annotations

import json
import pathlib

import pytest

from models.materials import material_table
from services.optimisation.spacecraft_design import evaluate, space
from services.optimisation.spacecraft_design.local import run_local
from services.optimisation.spacecraft_design.plots import genes
from services.optimisation.spacecraft_design.results import front_row_columns
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.platform.errors import InputError
from services.spacecraft.expand import expand
from services.spacecraft.placement import check_placement

ROOT = pathlib.Path(__file__).parents[4]
MIXED = ROOT / "examples" / "optimisation" / "spacecraft-mixed.json"
SMALLSAT = ROOT / "examples" / "spacecraft" / "smallsat.json"
MATERIALS = material_table()
# the mixed example's structure: 1.8 x 1.8 x 2.4 m, 21 mm honeycomb faces but +x's 27 mm
INNER = {"+x": 0.9 - 0.027, "+y": 0.9 - 0.021, "-z": 1.2 - 0.021, "-y": 0.9 - 0.021}


def mixed(variables: list[dict], **changes) -> dict:
    data = json.loads(MIXED.read_text())
    data["variables"] = variables
    data.update(changes)
    return data


def smallsat(variables: list[dict]) -> dict:
    """The smallsat document (its camera attached to the deck panel) as an optimisation."""
    return {"kind": "spacecraft", "document": json.loads(SMALLSAT.read_text()),
            "variables": variables, "objectives": ["casualty_expectation", "total_mass_kg"]}


def space_of(data: dict) -> space.DesignSpace:
    return space.design_space(SpacecraftOptimisation.model_validate(data), MATERIALS)


def refusal(data: dict) -> list[tuple]:
    with pytest.raises(InputError) as exc:
        space_of(data)
    return exc.value.errors


def component(doc: dict, cid: str) -> dict:
    return next(c for c in doc["spacecraft"]["components"] if c["id"] == cid)


def placement_of(doc: dict):
    expansion = expand(doc, MATERIALS)
    return check_placement(expansion.document, expansion.parts, MATERIALS)


ATTACH = "components[obc].attachment"


@pytest.mark.parametrize("variable, says", [
    ({"path": ATTACH, "choices": ["+x", "tank"]},
     "choice 'tank': 'tank' is a tank, not a panel (a panel component, or a top-level "
     "unattached flat plate)"),
    ({"path": ATTACH, "choices": ["ghost"]}, "'ghost' is neither a face"),
    ({"path": ATTACH, "choices": ["obc"]}, "'obc' is the component itself"),
    ({"path": ATTACH, "choices": ["+x", "-z", "+x"]}, "repeated choices"),
    ({"path": ATTACH}, "needs choices"),
    ({"path": ATTACH, "choices": ["+x"], "min": 0}, "min does not apply to attachment"),
    ({"path": "components[array+y].attachment", "choices": ["+y", "-y"]},
     "a solar_array component is not placed in the structure"),
    ({"path": "components[obc].thickness_mm", "min": 1, "max": 2, "frame": "attachment"},
     "frame does not apply to thickness_mm"),
])
def test_a_bad_attachment_variable_is_refused_naming_it_and_the_rule(variable, says):
    (loc, message), = refusal(mixed([{"path": "components[rw-1].material",
                                      "choices": ["A316"]}, variable]))
    assert loc == ("variables", 1, "path")
    assert message.startswith(variable["path"] + ": ") and says in message


def test_a_face_a_non_box_structure_lacks_is_refused():
    data = mixed([{"path": ATTACH, "choices": ["+x", None]}])
    data["document"]["spacecraft"]["structure"] = {"shape": "cylinder", "radius_m": 1.3,
                                                   "length_m": 2.4, "material": "Al-6061-T6"}
    (loc, message), = refusal(data)
    assert loc == ("variables", 0, "path")
    assert "choice '+x': face +x: a cylinder structure has no faces" in message


def test_a_nested_or_unplaced_component_cannot_be_attached():
    data = mixed([{"path": ATTACH, "choices": ["+x"]}])
    obc = component(data["document"], "obc")
    obc["parent"] = "telescope"
    assert "nested in 'telescope'" in refusal(data)[0][1]
    obc["parent"], obc["position_m"] = None, None
    assert "it is not placed" in refusal(data)[0][1]


@pytest.mark.parametrize("variables, at, says", [
    # the body frame's x gene would be overridden on +x
    ([{"path": ATTACH, "choices": ["+x", "-z"]},
      {"path": "components[obc].position_m", "min": [0.5, 0.4, -1.0], "max": [0.6, 0.5, -0.7]}],
     1, "the body-frame gene along it would be ignored: give \"frame\": \"attachment\""),
    ([{"path": ATTACH, "choices": ["+x", None]},
      {"path": "components[obc].position_m", "frame": "attachment", "min": [0.4, -1.0],
       "max": [0.5, -0.7]}],
     1, "unattached in some designs"),
    ([{"path": "components[obc].position_m", "frame": "attachment", "min": [0.4, -1.0],
       "max": [0.5, -0.7]}],
     0, "unattached in some designs"),
    ([{"path": ATTACH, "choices": ["+x"]},
      {"path": "components[obc].position_m", "frame": "attachment", "min": [0.4, -1, 0],
       "max": [0.5, -0.7]}],
     1, "min needs 2 values"),
    ([{"path": "components[battery].attachment", "choices": ["-z", "+y"]},
      {"path": "components[battery].quantity", "min": 1, "max": 3, "spacing_m": [0.3, 0, 0.1]}],
     1, "spacing_m [0.3, 0.0, 0.1] has a component along z, the normal of attachment '-z'"),
    ([{"path": "components[rw-1].attachment", "choices": ["-z"]},
      {"path": "components[rw-1].quantity", "min": 1, "max": 3,
       "polygon": {"plane": "yz", "k2": 1.2}}],
     1, "polygon plane yz is not the plane of attachment '-z'"),
    ([{"path": "components[radiator].attachment", "choices": ["-x", "+x"]},
      {"path": ATTACH, "choices": ["radiator", None]}],
     1, "panel 'radiator' has an attachment variable of its own (variables[0])"),
    ([{"path": "components[radiator].quantity", "min": 1, "max": 2, "spacing_m": [0, 0.2, 0]},
      {"path": ATTACH, "choices": ["radiator"]}],
     1, "panel 'radiator' has several copies"),
])
def test_a_combination_that_would_ignore_a_gene_is_refused_naming_it(variables, at, says):
    errors = refusal(mixed(variables))
    assert [loc for loc, _ in errors] == [("variables", at, "path")], errors
    assert errors[0][1].startswith(variables[at]["path"] + ": ") and says in errors[0][1]


def test_decoding_puts_each_copy_on_the_face_keeping_its_place_in_the_plane():
    ds = space_of(mixed([
        {"path": "components[rw-1].attachment", "choices": ["+x", "+y"]},
        {"path": "components[rw-1].position_m", "frame": "attachment", "min": [0.45, -0.5],
         "max": [0.65, -0.1]},
        {"path": "components[battery].attachment", "choices": [None, "-z"]}]))
    assert ds.bounds() == ([0.0, 0.45, -0.5, 0.0], [1.0, 0.65, -0.1, 1.0],
                           [True, False, False, True])
    on_x = space.decode(ds, [0, 0.5, -0.2, 1])
    # the wheel's axis is x: its side 0.05 m from its centre lies on +x's inner surface; [u, v]
    # is [y, z] there, [x, z] on +y, where its radius 0.13 m reaches the face
    assert component(on_x, "rw-1")["positions_m"] == [[round(INNER["+x"] - 0.05, 9), 0.5, -0.2]]
    on_y = space.decode(ds, [1, 0.5, -0.2, 1])
    assert component(on_y, "rw-1")["positions_m"] == [[0.5, round(INNER["+y"] - 0.13, 9), -0.2]]
    # both battery copies (0.6 m either side in x) onto -z: their x kept, their z on the face
    battery = component(on_x, "battery")
    assert battery["attachment"] == "-z" and battery["position_m"] is None
    (x1, y1, z1), (x2, y2, z2) = battery["positions_m"]
    assert (x1, y1, x2, y2) == (0.6, 0.0, -0.6, 0.0) and z1 == z2 < -1.0
    for doc in (on_x, on_y):
        assert placement_of(doc).errors == []
    # unattached, the battery keeps the document's positions
    assert component(space.decode(ds, [0, 0.5, -0.2, 0]), "battery")["positions_m"] == [
        [0.6, 0.0, -0.3], [-0.6, 0.0, -0.3]]


def test_every_in_range_design_touches_what_it_is_attached_to():
    ds = space_of(mixed([
        {"path": "components[rw-1].attachment", "choices": ["+x", "+y"]},
        {"path": "components[rw-1].position_m", "frame": "attachment", "min": [0.45, -0.5],
         "max": [0.65, -0.1]},
        {"path": "components[telescope].attachment", "choices": [None, "-z", "-y"]},
        {"path": "components[obc].attachment", "choices": ["+x", "+y", "-z"]}]))
    lower, upper, _ = ds.bounds()
    for t in (0.0, 0.3, 0.7, 1.0):
        for choice in range(3):
            genes_ = [round(lo + t * (hi - lo)) if k in (0, 3, 4) else lo + t * (hi - lo)
                      for k, (lo, hi) in enumerate(zip(lower, upper))]
            genes_[3], genes_[4] = choice, choice
            result = placement_of(space.decode(ds, genes_))
            assert [m for loc, m in result.errors if loc[-1] == "attachment"] == [], genes_


def test_decoding_puts_a_component_against_its_panel_as_the_document_does():
    # the smallsat's camera hangs under its deck (z 0.1 m, 11 mm honeycomb) by hand at
    # z = 0.1 - 0.0055 - 0.175 = -0.0805; decoding it there from the choice gives the same
    ds = space_of(smallsat([
        {"path": "components[camera].attachment", "choices": ["deck", "+x"]},
        {"path": "components[camera].position_m", "frame": "attachment", "min": [0.2, -0.05],
         "max": [0.3, 0.05]}]))
    doc = space.decode(ds, [0, 0.25, 0.0])
    assert component(doc, "camera")["positions_m"] == [[0.25, 0.0, -0.0805]]
    assert placement_of(doc).errors == []
    # off the deck in its plane: a placement fault the search is led back from, no crash
    ds_far = space_of(smallsat([
        {"path": "components[camera].attachment", "choices": ["deck"]},
        {"path": "components[camera].position_m", "frame": "attachment", "min": [-0.4, -0.3],
         "max": [-0.3, 0.3]}]))
    request = SpacecraftOptimisation.model_validate(smallsat([
        {"path": "components[camera].attachment", "choices": ["deck"]}]))
    far = space.decode(ds_far, [0, -0.35, 0.0])
    assert any("does not touch panel 'deck'" in m for _, m in placement_of(far).errors)
    check = evaluate.check_design(request, far, MATERIALS)
    assert check["ok"] is False and check["violations"]["placement"] > 0


def _telescope_rows(choices):
    data = mixed([{"path": "components[telescope].attachment", "choices": choices}],
                 constraints=[])
    request = SpacecraftOptimisation.model_validate(data)
    ds = space.design_space(request, MATERIALS)
    return request, ds, [evaluate.evaluate_design(request, space.decode(ds, [g]), MATERIALS)
                         for g in range(len(choices))]


def test_an_attachment_is_the_re_entry_parent_and_changes_the_casualty_expectation():
    request, ds, (inside, on_face) = _telescope_rows([None, "-y"])
    docs = [space.decode(ds, [g]) for g in (0, 1)]
    parents = [next(r["parent"] for r in expand(d, MATERIALS).reentry_config()["objects"]
                    if r["id"] == "telescope") for d in docs]
    # unattached it is released at break-up from the structure; on -y with that face's panel
    assert parents == ["structure", "structure:face-y"]
    assert inside["feasible"] and on_face["feasible"]
    ec = [r["demise"]["casualty_expectation"] for r in (inside, on_face)]
    # measured: 2.722e-4 inside, 2.147e-4 released early with the -y face (21 % less)
    assert ec[1] < 0.85 * ec[0]
    assert on_face["objectives"][0] > inside["objectives"][0]


def test_the_attachment_keys_the_design_and_its_document():
    ds = space_of(mixed([{"path": "components[telescope].attachment",
                          "choices": [None, "-z", "-y"]}]))
    designs = [space.Design(space.values_of(ds, [g])) for g in (0, 1, 2, 1.4, -3)]
    assert [d.values for d in designs] == [(None,), ("-z",), ("-y",), ("-z",), (None,)]
    assert len({d.key() for d in designs}) == 3
    docs = [space.document_of(ds, d.values) for d in designs]
    assert len({space.document_key(d) for d in docs}) == 3
    assert space.document_key(docs[1]) == space.document_key(docs[3])
    assert space.variable_values(ds, designs[0]) == {"components[telescope].attachment": None}


def test_an_attachment_variable_binds_and_changes_the_front_reproducibly():
    def front(choices, processes=1):
        data = mixed([{"path": "components[telescope].attachment", "choices": choices}],
                     objectives=["casualty_expectation", "total_mass_kg"], constraints=[],
                     optimiser={"population": 4, "generations": 2, "seed": 5})
        return run_local(SpacecraftOptimisation.model_validate(data), MATERIALS, processes)

    fixed, free = front([None]), front([None, "-z", "-y"])
    assert [r["variables"] for r in fixed["front"]] == [
        {"components[telescope].attachment": None}]
    # the mass does not change with the attachment: the front is the lowest E_c, on -y
    assert [r["variables"] for r in free["front"]] == [
        {"components[telescope].attachment": "-y"}]
    assert free["front"][0]["demise"]["casualty_expectation"] < \
        0.85 * fixed["front"][0]["demise"]["casualty_expectation"]
    again = front([None, "-z", "-y"], processes=2)
    assert [r["design_key"] for r in again["front"]] == [r["design_key"] for r in free["front"]]
    assert again["hypervolume"] == free["hypervolume"]


def test_the_front_csv_and_plot_name_the_attachment_and_the_plane_coordinates():
    ds = space_of(mixed([
        {"path": "components[rw-1].attachment", "choices": ["+x", "+y"]},
        {"path": "components[rw-1].position_m", "frame": "attachment", "min": [0.45, -0.5],
         "max": [0.65, -0.1]},
        {"path": "components[telescope].attachment", "choices": [None, "-y"]}]))
    values = space.variable_values(ds, space.Design(space.values_of(ds, [1, 0.5, -0.2, 0])))
    row = {"design_key": "k", "variables": values, "objectives": [0.5], "constraint_violation": 0,
           "check": {}}
    columns = front_row_columns(row)
    assert columns["components[rw-1].position_m.u"] == 0.5
    assert columns["components[rw-1].position_m.v"] == -0.2
    assert columns["components[rw-1].attachment"] == "+y"
    assert columns["components[telescope].attachment"] is None
    axes = genes(ds)
    assert [g.name for g in axes] == [
        "components[rw-1].attachment", "components[rw-1].position_m.u",
        "components[rw-1].position_m.v", "components[telescope].attachment"]
    assert axes[3].tick_labels == ["none", "-y"] and axes[3].height(row) == 0.0
