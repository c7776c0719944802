"""`demisurv study --local` of a spacecraft optimisation input, as a user runs it: its files,
and a cell the standalone checks refuse named before anything runs."""

import csv
import io
import json
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
DEMISURV = str(Path(sys.executable).with_name("demisurv"))
STUDY = json.loads((ROOT / "examples/studies/spacecraft-study.json").read_text())


def run_study(tmp_path: Path, study: dict) -> subprocess.CompletedProcess:
    path = tmp_path / "study.json"
    path.write_text(json.dumps(study))
    return subprocess.run([DEMISURV, "study", str(path), "--local", "--processes", "1",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=600, cwd=ROOT)


def test_a_spacecraft_study_writes_its_summary_plots_and_fronts(tmp_path):
    study = json.loads(json.dumps(STUDY))
    study["base"]["optimiser"].update(population=8, generations=2)
    study["axes"] = {"document.mission.lifetime_years": [3, 10]}
    out = run_study(tmp_path, study)
    assert out.returncode == 0, out.stderr
    folder = tmp_path / "out"
    rows = json.loads((folder / "summary.json").read_text())
    assert [r["cell"] for r in rows] == [{"document.mission.lifetime_years": y} for y in (3, 10)]
    assert all(sum(r["composition"]["components[tanks].material"].values()) == r["front_size"]
               for r in rows)
    table = list(csv.DictReader(io.StringIO((folder / "summary.csv").read_text())))
    assert [float(t["min_pnp"]) for t in table] == [r["min_pnp"] for r in rows]
    assert "components[tanks].quantity.3" in table[0]
    for name in ("min_pnp.png", "lmf_gap.png", "composition.png"):
        assert (folder / name).read_bytes()[:4] == b"\x89PNG"
    with zipfile.ZipFile(folder / "fronts.zip") as archive:
        front = json.loads(archive.read("cell-001/front.json"))
        assert len(front) == rows[1]["front_size"]
        assert front[0]["document"]["mission"]["lifetime_years"] == 10


def test_a_spacecraft_cell_the_checks_refuse_is_named_and_nothing_runs(tmp_path):
    study = STUDY | {"axes": {"variables[0].choices": [["A316"], ["Unobtainium"]]}}
    out = run_study(tmp_path, study)
    assert out.returncode == 2, out.stderr
    assert "cells[1].variables[0].path" in out.stderr and "Unobtainium" in out.stderr
    assert not (tmp_path / "out" / "summary.json").exists()
