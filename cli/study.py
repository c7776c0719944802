"""``demisurv study``: a parametric study, one optimisation per cell, here or on a running
service; writes summary.json, summary.csv, the study plots and fronts.zip into --out."""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

from cli import progress
from cli.client import api_url, checked, connect, follow, get_json, submit
from cli.io import claim_folder, json_text, read_json, validate, write_files

PLOT_NAMES = ("min_pnp", "lmf_gap", "composition")
STUDY_FILES = ("summary.json", "summary.csv", "fronts.zip", *(f"{n}.png" for n in PLOT_NAMES))


def write_study(out: pathlib.Path, rows: list[dict], summary_csv_text: str,
                files: dict[str, bytes]) -> None:
    write_files(out, {"summary.json": json_text(rows), "summary.csv": summary_csv_text, **files})
    print(f"\nstudy: {len(rows)} cells in {out}/summary.json, summary.csv, "
          + ", ".join(files), file=sys.stderr)


def cmd_study(args: argparse.Namespace) -> int:
    return _study_local(args) if args.local else _study_remote(args)


def _study_local(args: argparse.Namespace) -> int:
    from cli.sources import materials, population
    from services.job_checks import check_optimisation
    from services.optimisation.study.local import run_study_local
    from services.optimisation.study.plots import PLOTS, study_figure
    from services.optimisation.study.schema import StudyRequest, check_cells, expand, study_axes
    from services.optimisation.study.summary import fronts_zip, summary_csv
    from services.platform.settings import get_settings

    settings = get_settings()
    request = validate(StudyRequest, read_json(args.file))
    cells = expand(request, settings.max_study_cells)
    table = materials()
    # each cell checked as the gateway checks a study's (as a standalone optimisation)
    check_cells(cells, table, lambda cell, table: check_optimisation(settings, cell, table))
    out = claim_folder(args.out, args.force, STUDY_FILES)
    rows, fronts = run_study_local(cells, table, args.processes or os.cpu_count() or 1,
                                   population(), progress.cells)
    axes = study_axes([c.values for c in cells])
    files = {f"{name}.png": study_figure(name, rows, axes, "png") for name in PLOTS}
    files["fronts.zip"] = fronts_zip(rows, fronts, axes)
    write_study(out, rows, summary_csv(rows, axes), files)
    return 0


def _show_cells(study: dict) -> None:
    p = study["progress"]
    progress.cells(p["completed"] + p["failed"] + p["cancelled"], p["cells"],
                   p["generations_done"], 0)


def _study_remote(args: argparse.Namespace) -> int:
    api = api_url(args)
    document = read_json(args.file)
    out = claim_folder(args.out, args.force, STUDY_FILES)
    with connect(api, 120) as client:
        location = submit(client, api, "/v1/studies", document)
        study = follow(client, location, 2, 0.2, _show_cells)
        rows = get_json(client, f"{location}/summary")
        csv_text = checked(client.get(f"{location}/summary",
                                      headers={"Accept": "text/csv"})).text
        files = {f"{name}.png": checked(client.get(f"{location}/plots/{name}.png")).content
                 for name in PLOT_NAMES}
        files["fronts.zip"] = checked(client.get(f"{location}/fronts.zip")).content
    write_study(out, rows, csv_text, files)
    if study["status"] != "completed":
        print(f"the study is {study['status']}", file=sys.stderr)
        return 1
    return 0
