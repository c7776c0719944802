"""``demisurv optimise``: a scenario's tank design optimised here or on a running service;
writes front.json, front.csv and front.png (and designs/ with --documents) into --out. A
spacecraft optimisation input: front.json, front.csv, front.png, front-variables.png and
.svg and designs/."""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

from cli import progress
from cli.client import api_url, checked, connect, follow, get_json, submit
from cli.io import claim_folder, json_text, read_json, write_files
from cli.sources import population, scenario as read_scenario

FRONT_FILES = ("front.json", "front.csv", "front.png")
#: a spacecraft optimisation's further files (services.optimisation.spacecraft_design.plots)
SPACECRAFT_FILES = ("front-variables.png", "front-variables.svg")


def write_front(out_dir: str | pathlib.Path, front: list[dict], population: list[dict] | None,
                png: bytes | None = None, scenario=None, summary: str | None = None) -> None:
    """The front's files; its plot drawn here (the service's own plot function, with the final
    population behind the front, as the service draws it) unless ``png`` is the service's."""
    from services.optimisation.results import front_csv

    out = pathlib.Path(out_dir)
    if png is None:
        from services.optimisation.plots import front_figure

        png = front_figure(front, "png", all_points=population, scenario=scenario)
    write_files(out, {"front.json": json_text(front), "front.csv": front_csv(front),
                      "front.png": png})
    print(f"\nfront: {len(front)} designs in {out}/front.json, front.csv, front.png",
          file=sys.stderr)
    if summary:  # what the numbers mean, the hypervolume's reference point among them
        print(summary, file=sys.stderr)


def _claim(args: argparse.Namespace, spacecraft: bool = False) -> pathlib.Path:
    """The output folder, refused before the run if it holds a front already (no --force);
    a spacecraft optimisation's files with it (its designs/ always)."""
    return claim_folder(args.out, args.force,
                        FRONT_FILES + (SPACECRAFT_FILES if spacecraft else ())
                        + (("designs",) if args.documents or spacecraft else ()))


def cmd_optimise(args: argparse.Namespace) -> int:
    if args.local and read_json(args.file).get("kind") == "spacecraft":
        return _optimise_spacecraft_local(args)
    if not args.local:
        return _optimise_remote(args)
    from services.optimisation.local import run_local

    scenario, table = read_scenario(args.file)
    out = _claim(args)
    grid = population()
    result = run_local(scenario, table, args.processes or os.cpu_count() or 1,
                       on_generation=progress.generations, population=grid)
    write_front(out, result["front"], result["population"], scenario=scenario,
                summary=result["summary"])
    if args.documents:
        from services.optimisation.results import front_design_document

        scenario_json = scenario.model_dump(mode="json")
        write_documents(out, [front_design_document(scenario_json, row, k, grid.year,
                                                    f"the local run in {args.out}")
                              for k, row in enumerate(result["front"])])
    return 0


def _optimise_spacecraft_local(args: argparse.Namespace) -> int:
    """A spacecraft optimisation input (``"kind": "spacecraft"``) run here: front.json,
    front.csv, front.png, the front's variables plotted (front-variables.png, .svg) and each
    front design's spacecraft document in designs/<k>.json."""
    from cli.io import validate
    from cli.sources import materials
    from services.optimisation.spacecraft_design.checks import check_request
    from services.optimisation.spacecraft_design.local import run_local
    from services.optimisation.spacecraft_design.plots import (case_name, front_figure,
                                                               front_variables_files)
    from services.optimisation.spacecraft_design.results import front_csv, front_document
    from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
    from services.optimisation.spacecraft_design.space import design_space

    request = validate(SpacecraftOptimisation, read_json(args.file))
    table = materials()
    grid = population()
    check_request(request, table, grid=grid)
    out = _claim(args, spacecraft=True)
    result = run_local(request, table, args.processes or os.cpu_count() or 1,
                       population=grid, on_generation=progress.generations)
    final_population = result.pop("final_population")
    front = [{k: v for k, v in row.items() if k != "document"} for row in result["front"]]
    plots = front_variables_files(result["front"], design_space(request, table),
                                  result["objectives"], case_name(request))
    write_files(pathlib.Path(out), {"front.json": json_text(result | {"front": front}),
                                    "front.csv": front_csv(result["front"]),
                                    "front.png": front_figure(result["front"], final_population,
                                                              result["objectives"], "png"),
                                    **{name: content for name, (_, content) in plots.items()}})
    write_documents(out, [front_document(row, k, f"the local run in {args.out}")
                          for k, row in enumerate(result["front"])])
    print(f"\nfront: {len(front)} designs ({result['algorithm']}, hypervolume "
          f"{result['hypervolume']:.4f} in the unit {'square' if len(result['objectives']) == 2 else 'cube'}"
          f") in {out}/front.json, front.csv, front.png, front-variables.png, "
          f"{result['timings']['wall_s']:.1f} s", file=sys.stderr)
    return 0


def write_documents(out_dir: str | pathlib.Path, documents: list[dict]) -> None:
    """Design k of the front as ``designs/<k>.json`` (a spacecraft document)."""
    out = pathlib.Path(out_dir) / "designs"
    write_files(out, {f"{k}.json": json_text(doc) for k, doc in enumerate(documents)})
    print(f"designs: {len(documents)} spacecraft documents in {out}/", file=sys.stderr)


def _show_generation(job: dict) -> None:
    p = job.get("progress") or {}
    if "generation" in p:
        progress.generations(p["generation"], p["generations"], p.get("hypervolume"))


def _optimise_remote(args: argparse.Namespace) -> int:
    api = api_url(args)
    document = read_json(args.file)
    out = _claim(args, spacecraft=document.get("kind") == "spacecraft")
    with connect(api, 60) as client:
        location = submit(client, api, "/v1/optimisations", document)
        job = follow(client, location, 2, 0.2, _show_generation)
        if job["status"] != "completed":
            print(f"\nthe optimisation is {job['status']}: {job.get('error')}", file=sys.stderr)
            return 1
        if document.get("kind") == "spacecraft":  # what --local writes of it
            front = get_json(client, f"{location}/front")["front"]
            documents = [get_json(client, f"{location}/designs/{k}") for k in range(len(front))]
            result = job["result"] | {"front": [{k: v for k, v in row.items() if k != "document"}
                                                for row in front]}
            files = {"front.json": json_text(result),
                     "front.csv": checked(client.get(f"{location}/front",
                                                     headers={"Accept": "text/csv"})).text}
            for name in ("front.png", *SPACECRAFT_FILES):
                files[name] = checked(client.get(f"{location}/{name}")).content
            write_files(pathlib.Path(out), files)
            write_documents(out, documents)
            return 0
        front = get_json(client, f"{location}/front")["front"]
        png = checked(client.get(f"{location}/front.png")).content
        documents = [get_json(client, f"{location}/designs/{k}") for k in range(len(front))
                     ] if args.documents else None
    write_front(out, front, None, png, summary=(job.get("result") or {}).get("summary"))
    if documents is not None:
        write_documents(out, documents)
    return 0
