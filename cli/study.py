"""``demisurv study``: a parametric study, one optimisation per cell, here or on a running
service; writes summary.json, summary.csv, the study plots and fronts.zip."""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from cli import progress
from cli.client import connect, follow, submit
from cli.io import read_json, validate
from cli.sources import materials, population


def write_study(out_dir: str, rows: list[dict], summary_csv_text: str, files: dict[str, bytes]
                ) -> None:
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(rows, indent=2, allow_nan=False) + "\n")
    (out / "summary.csv").write_text(summary_csv_text)
    for name, content in files.items():
        (out / name).write_bytes(content)
    print(f"\nstudy: {len(rows)} cells in {out}/summary.json, summary.csv, "
          + ", ".join(files), file=sys.stderr)


def cmd_study(args: argparse.Namespace) -> int:
    return _study_local(args) if args.local else _study_remote(args)


def _study_local(args: argparse.Namespace) -> int:
    from services.optimisation.study.local import run_study_local
    from services.optimisation.study.plots import PLOTS, study_figure
    from services.optimisation.study.schema import StudyRequest, check_cells, expand, study_axes
    from services.optimisation.study.summary import fronts_zip, summary_csv
    from services.platform.settings import get_settings

    request = validate(StudyRequest, read_json(args.file))
    cells = expand(request, get_settings().max_study_cells)
    table = materials()
    check_cells(cells, table)
    rows, fronts = run_study_local(cells, table, args.processes, population(), progress.cells)
    axes = study_axes([c.values for c in cells])
    files = {f"{name}.png": study_figure(name, rows, axes, "png") for name in PLOTS}
    files["fronts.zip"] = fronts_zip(rows, fronts, axes)
    write_study(args.out, rows, summary_csv(rows, axes), files)
    return 0


def _show_cells(study: dict) -> None:
    p = study["progress"]
    progress.cells(p["completed"] + p["failed"] + p["cancelled"], p["cells"],
                   p["generations_done"], 0)


def _study_remote(args: argparse.Namespace) -> int:
    with connect(args.api, 120) as client:
        location = submit(client, args.api, "/v1/studies", read_json(args.file))
        study = follow(client, location, 2, 0.2, _show_cells)
        rows = client.get(f"{location}/summary").json()
        csv_text = client.get(f"{location}/summary", headers={"Accept": "text/csv"}).text
        files = {f"{name}.png": client.get(f"{location}/plots/{name}.png").content
                 for name in ("min_pnp", "lmf_gap", "composition")}
        files["fronts.zip"] = client.get(f"{location}/fronts.zip").content
    write_study(args.out, rows, csv_text, files)
    if study["status"] != "completed":
        print(f"the study is {study['status']}", file=sys.stderr)
        return 1
    return 0
