"""The ``demisurv`` command line.

JSON commands read one object (stdin, or a file argument) and print one object. Bad input
prints ``<field path>: <rule>`` lines on stderr and exits with status 2, the same text the
gateway puts in its 422 problem document.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Callable

from pydantic import BaseModel, ValidationError

from services.platform.errors import InputError, format_error, pydantic_errors

EXIT_BAD_INPUT = 2


class BadInput(Exception):
    def __init__(self, lines: list[str]):
        self.lines = lines


def read_json(path: str | None) -> Any:
    text = sys.stdin.read() if path in (None, "-") else open(path).read()
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise BadInput([f"(root): invalid JSON: {exc}"]) from None


def validate(model: type[BaseModel], data: Any) -> BaseModel:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise BadInput([format_error(loc, msg) for loc, msg in pydantic_errors(exc)]) from None


def emit(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


# -- commands ---------------------------------------------------------------------------------

def cmd_budget(args: argparse.Namespace) -> int:
    from services.analyses.mission import MissionBudgetRequest, budget_response

    emit(budget_response(validate(MissionBudgetRequest, read_json(args.file))))
    return 0


def _materials():
    """Built-in and file materials (the CLI does not read the service's database)."""
    from models.materials import material_table
    from services.platform.materials import file_materials
    from services.platform.settings import get_settings

    return material_table(file_materials(get_settings()))


def _emit_analysis(outcome, plot_path: str | None) -> None:
    if plot_path:
        ((_media_type, content),) = outcome.artifacts.values()
        with open(plot_path, "wb") as handle:
            handle.write(content)
    emit(outcome.result)


def cmd_reentry(args: argparse.Namespace) -> int:
    from services.analyses.casualty.risk import check_casualty_inputs
    from services.analyses.runner import analyse_reentry
    from services.analyses.reentry.schema import ReentryConfig, check_reentry_config, parse_reentry_csv

    text = sys.stdin.read() if args.file in (None, "-") else open(args.file).read()
    if (args.file or "").lower().endswith(".csv") or not text.lstrip().startswith("{"):
        side = read_json(args.settings) if args.settings else None
        data = parse_reentry_csv(text, side)
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise BadInput([f"(root): invalid JSON: {exc}"]) from None
    config = validate(ReentryConfig, data)
    table = _materials()
    check_reentry_config(config, table)
    grid = _population()
    check_casualty_inputs(config, grid)
    _emit_analysis(analyse_reentry(config, table, grid, plot=bool(args.plot)), args.plot)
    return 0


def _population():
    from services.analyses.casualty.risk import deployment_population
    from services.platform.settings import get_settings

    try:
        return deployment_population(get_settings())
    except (OSError, ValueError) as exc:
        raise BadInput([f"DEMISURV_POPULATION_GRID_FILE: {exc}"]) from None


def cmd_casualty(args: argparse.Namespace) -> int:
    from services.analyses.casualty.risk import check_casualty_inputs
    from services.analyses.reentry.schema import CasualtyConfig, check_reentry_config
    from services.analyses.runner import assess_casualty

    config = validate(CasualtyConfig, read_json(args.file))
    table, grid = _materials(), _population()
    check_reentry_config(config, table)
    check_casualty_inputs(config, grid)
    outcome = assess_casualty(config, table, grid)
    if args.report:
        with open(args.report, "wb") as handle:
            handle.write(outcome.artifacts["report.html"][1])
    if args.report_json:
        with open(args.report_json, "w") as handle:
            json.dump(outcome.result, handle, indent=1, allow_nan=False)
    emit(outcome.result)
    return 0


def cmd_survivability(args: argparse.Namespace) -> int:
    from services.analyses.runner import analyse_survivability
    from services.analyses.survivability.schema import SurvivabilityRequest, check_survivability_request

    request = validate(SurvivabilityRequest, read_json(args.file))
    table = _materials()
    check_survivability_request(request, table)
    _emit_analysis(analyse_survivability(request, table, plot=bool(args.plot)), args.plot)
    return 0


def cmd_ble(args: argparse.Namespace) -> int:
    from pydantic import TypeAdapter

    from services.analyses.survivability.run import critical_diameter
    from services.analyses.survivability.schema import BleRequest

    adapter = TypeAdapter(BleRequest)
    try:
        request = adapter.validate_python(read_json(args.file))
    except ValidationError as exc:
        raise BadInput([format_error(loc, msg) for loc, msg in pydantic_errors(exc)]) from None
    emit(critical_diameter(request))
    return 0


def _scenario(path: str):
    from services.optimisation.scenario import Scenario
    from services.optimisation.scenario_checks import check_scenario

    scenario = validate(Scenario, read_json(path))
    table = _materials()
    check_scenario(scenario, table)
    return scenario, table


def cmd_evaluate(args: argparse.Namespace) -> int:
    from services.optimisation.design import DesignIn, check_design, parse_design
    from services.optimisation.problem import evaluate_design, problem_context, provenance

    scenario, table = _scenario(args.scenario)
    try:
        data = json.loads(args.design)
    except json.JSONDecodeError as exc:
        raise BadInput([f"--design: invalid JSON: {exc}"]) from None
    validate(DesignIn, data)
    design = parse_design(data)
    check_design(design, table)
    grid = _population()
    if args.campaign:
        emit(_design_campaign(scenario, table, design, grid))
        return 0
    row = evaluate_design(scenario, table, design, grid)
    emit({k: row[k] for k in ("feasible", "liquid_mass_fraction", "probability_of_no_penetration",
                              "pnp_clipped",
                              "tank_mass_kg", "propellant_mass_kg", "mass_ratio",
                              "max_pressure_mpa", "impact_energy_j", "casualty_area_m2",
                              "casualty_expectation", "landing_latitude_deg",
                              "landing_longitude_deg")}
         | ({"robust": row["robust"]} if "robust" in row else {})
         | {"design": design.to_dict(), "constraint_violation": row["constraint_violation"],
            "provenance": provenance(problem_context(scenario, table, grid))})
    return 0


def _design_campaign(scenario, table, design, grid) -> dict:
    """``evaluate --campaign``: the design's re-entry configuration with the scenario's
    uncertainty block, a campaign whose statistics are the design's robust ones."""
    from services.optimisation.design_reentry import design_reentry_document
    from services.optimisation.problem import design_layout, problem_context
    from services.optimisation.uncertainty import campaign_config

    if scenario.uncertainty is None:
        raise BadInput(["--campaign: the scenario has no uncertainty block"])
    layout = design_layout(problem_context(scenario, table, grid), design)
    if not layout.fits:
        raise BadInput(["--design: the tanks do not fit inside the structure"])
    return campaign_config(scenario, design_reentry_document(scenario, design, layout)
                           ).model_dump(mode="json")


def _progress_bar(k: int, n: int, hypervolume: float | None) -> None:
    width = 30
    filled = int(width * k / max(n, 1))
    hv = "" if hypervolume is None else f"  hypervolume {hypervolume:.4f}"
    print(f"\r[{'#' * filled}{'.' * (width - filled)}] generation {k}/{n}{hv}", end="",
          file=sys.stderr, flush=True)


def _write_front(out_dir: str, front: list[dict], evaluated: list[dict] | None,
                 png: bytes | None = None, demise: str = "liquid_mass_fraction") -> None:
    import pathlib

    from services.optimisation.results import front_csv

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "front.json").write_text(json.dumps(front, indent=2, allow_nan=False) + "\n")
    (out / "front.csv").write_text(front_csv(front))
    if png is None:
        from services.optimisation.plots import front_figure

        png = front_figure(front, "png", all_points=evaluated, demise=demise)
    (out / "front.png").write_bytes(png)
    print(f"\nfront: {len(front)} designs in {out}/front.json, front.csv, front.png",
          file=sys.stderr)


def cmd_optimise(args: argparse.Namespace) -> int:
    if args.local:
        from services.optimisation.local import run_local

        scenario, table = _scenario(args.file)
        result = run_local(scenario, table, args.processes, on_generation=_progress_bar,
                           population=_population())
        _write_front(args.out, result["front"], result["evaluated"],
                     demise=scenario.objectives.demise)
        return 0
    return _optimise_remote(args)


def _client(api: str, timeout: float):
    """An HTTP client of the service, sending the API key of DEMISURV_API_KEY if set."""
    import httpx

    key = os.environ.get("DEMISURV_API_KEY")
    return httpx.Client(base_url=api, timeout=timeout,
                        headers={"Authorization": f"Bearer {key}"} if key else None)


def _submit(client, api: str, path: str, document) -> str:
    """POST a job to the service; its Location (a 422 becomes the gateway's messages, exit 2)."""
    response = client.post(path, json=document)
    if response.status_code == 422:
        raise BadInput([f"{e['field']}: {e['message']}" for e in response.json()["errors"]])
    response.raise_for_status()
    location = response.headers["location"]
    print(f"submitted {api}{location}", file=sys.stderr)
    return location


def _optimise_remote(args: argparse.Namespace) -> int:
    import time

    with _client(args.api, 60) as client:
        location = _submit(client, args.api, "/v1/optimisations", read_json(args.file))
        while True:
            job = client.get(location, headers={"Prefer": "wait=2"}).json()
            progress = job.get("progress") or {}
            if "generation" in progress:
                _progress_bar(progress["generation"], progress["generations"],
                              progress.get("hypervolume"))
            if job["status"] in ("completed", "failed", "cancelled"):
                break
            time.sleep(0.2)
        if job["status"] != "completed":
            print(f"\nthe optimisation is {job['status']}: {job.get('error')}", file=sys.stderr)
            return 1
        front = client.get(f"{location}/front").json()["front"]
        png = client.get(f"{location}/front.png").content
    _write_front(args.out, front, None, png)
    return 0


def _campaign_bar(done: int, total: int) -> None:
    width = 30
    filled = int(width * done / max(total, 1))
    print(f"\r[{'#' * filled}{'.' * (width - filled)}] sample {done}/{total}", end="",
          file=sys.stderr, flush=True)


def _campaign_document(args: argparse.Namespace) -> dict:
    data = read_json(args.file)
    if not isinstance(data, dict):
        raise BadInput(["(root): expected a JSON object"])
    for name in ("samples", "seed", "method"):
        if getattr(args, name) is not None:
            data[name] = getattr(args, name)
    return data


def cmd_campaign(args: argparse.Namespace) -> int:
    document = _campaign_document(args)
    if not args.local:
        return _campaign_remote(args, document)
    from services.analyses.campaign.run import prepare, run_local
    from services.analyses.campaign.schema import CampaignConfig
    from services.analyses.casualty.risk import check_casualty_inputs
    from services.platform.settings import get_settings

    config = validate(CampaignConfig, document)
    table, grid = _materials(), _population()
    settings = get_settings()
    campaign = prepare(config, table, grid, settings.max_campaign_samples,
                       lambda c, _m: check_casualty_inputs(c, grid))
    try:
        result = run_local(campaign, settings.campaign_pilot_samples,
                           None if args.quiet else _campaign_bar)
    except ValueError as exc:
        print(f"\nthe campaign failed: {exc}", file=sys.stderr)
        return 1
    if not args.quiet:
        print(file=sys.stderr)
    emit(result)
    return 0


def _campaign_remote(args: argparse.Namespace, document: dict) -> int:
    import time

    with _client(args.api, 60) as client:
        location = _submit(client, args.api, "/v1/reentry-campaigns", document)
        while True:
            job = client.get(location, headers={"Prefer": "wait=1"}).json()
            progress = job.get("progress") or {}
            if not args.quiet and "samples_done" in progress:
                _campaign_bar(progress["samples_done"], progress["samples_planned"])
            if job["status"] in ("completed", "failed", "cancelled"):
                break
            time.sleep(0.1)
    if not args.quiet:
        print(file=sys.stderr)
    if job["status"] != "completed":
        print(f"the campaign is {job['status']}: {job.get('error')}", file=sys.stderr)
        return 1
    emit(job["result"])
    return 0


def cmd_keys(args: argparse.Namespace) -> int:
    """Operator: API keys in the service's database (DEMISURV_DATABASE_URL)."""
    from services.platform import keys
    from services.platform.db import session_scope
    from services.platform.settings import get_settings

    with session_scope(get_settings()) as session:
        if args.action == "create" and args.from_env:
            try:
                created = keys.create_key(session, args.name, admin=args.admin,
                                          token=os.environ.get(args.from_env, ""))
            except ValueError as exc:
                raise BadInput([f"{args.from_env}: {exc}"]) from None
            print(f"key {args.name!r} {'stored' if created else 'is active already'} (from "
                  f"{args.from_env})", file=sys.stderr)
        elif args.action == "create":
            try:
                token = keys.create_key(session, args.name, admin=args.admin)
            except ValueError as exc:  # a bad name, or the name taken
                raise BadInput([f"NAME: {exc}"]) from None
            print(token)  # alone on stdout: KEY=$(demisurv keys create NAME)
            print(f"key {args.name!r}{' (admin)' if args.admin else ''} created; it is shown "
                  "this once", file=sys.stderr)
        elif args.action == "revoke":
            if not keys.revoke_key(session, args.name):
                print(f"no active key named {args.name!r}", file=sys.stderr)
                return 1
            print(f"key {args.name!r} revoked (gateways stop accepting it within "
                  f"{get_settings().auth_cache_s:g} s)", file=sys.stderr)
        else:
            for key in keys.list_keys(session):
                state = f"revoked {key.revoked_at:%Y-%m-%d %H:%M}" if key.revoked_at else "active"
                print(f"{key.name}\t{key.prefix}...\t{'admin' if key.admin else 'user'}\t"
                      f"created {key.created_at:%Y-%m-%d %H:%M}\t{state}")
    return 0


def cmd_migrate(_args: argparse.Namespace) -> int:
    from services.platform.migrate import upgrade
    from services.platform.settings import get_settings

    url = get_settings().sqlalchemy_url
    upgrade(url)
    print(f"database at head: {url}", file=sys.stderr)
    return 0


def _open_only_on_loopback(host: str) -> None:
    """With authentication off the service is open to whoever reaches it: loopback only."""
    from services.platform.settings import get_settings, is_loopback

    if not get_settings().auth and not is_loopback(host):
        raise BadInput([f"--host {host}: authentication is off (DEMISURV_AUTH), so the service "
                        "binds a loopback address only; turn it on (and create a key with "
                        "`demisurv keys create NAME --admin`) to serve a network"])


def cmd_purge(args: argparse.Namespace) -> int:
    from services.platform import retention
    from services.platform.db import session_scope
    from services.platform.settings import get_settings

    settings = get_settings()
    days = args.days if args.days is not None else settings.retention_days
    if days is None or days <= 0:
        print("demisurv purge: give --days N (or set DEMISURV_RETENTION_DAYS)", file=sys.stderr)
        return 2
    before = retention.cutoff(days)
    if args.dry_run:
        with session_scope(settings) as session:
            found = retention.expired(session, before)
    else:
        found, _ = retention.purge(settings, before, settings.purge_batch)
    emit({"finished_before": before.isoformat(), "jobs": found.jobs, "studies": found.studies,
          "deleted": not args.dry_run})
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from services.embedded import run_embedded
    from services.platform.settings import get_settings

    _open_only_on_loopback(args.host or get_settings().api_host)
    return run_embedded(get_settings(), host=args.host, port=args.port)


def cmd_api(args: argparse.Namespace) -> int:
    import uvicorn

    from services.platform.settings import get_settings

    settings = get_settings()
    args.host = args.host or settings.api_host
    _open_only_on_loopback(args.host)
    uvicorn.run("api.main:create_app", factory=True, host=args.host,
                port=args.port or settings.api_port,
                workers=args.workers, log_level=args.log_level, access_log=False)
    return 0


def cmd_worker(args: argparse.Namespace) -> int:
    from services.platform.queue import worker_argv
    from services.platform.settings import QUEUES, get_settings

    queues = args.queues or ",".join(QUEUES)
    unknown = set(queues.split(",")) - set(QUEUES)
    if unknown:
        raise BadInput([f"--queues: unknown queue(s) {sorted(unknown)}; known: {list(QUEUES)}"])
    if args.beat:  # the reconciler's schedule; run it in one orchestrator worker
        os.makedirs(get_settings().data_dir, exist_ok=True)
    argv = [sys.executable, "-m", "celery", *worker_argv(queues, args.concurrency, args.log_level,
                                                          f"{args.name}@%h", args.beat)]
    os.execv(sys.executable, argv)  # the worker replaces this process (signals reach it)
    return 0


def _study_bar(cells_done: int, cells: int, generation: int, generations: int) -> None:
    width = 30
    filled = int(width * cells_done / max(cells, 1))
    inner = f"  generation {generation}/{generations}" if generations else ""
    print(f"\r[{'#' * filled}{'.' * (width - filled)}] cells {cells_done}/{cells}{inner}   ",
          end="", file=sys.stderr, flush=True)


def _write_study(out_dir: str, rows: list[dict], summary_csv_text: str, files: dict[str, bytes]
                 ) -> None:
    import pathlib

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(rows, indent=2, allow_nan=False) + "\n")
    (out / "summary.csv").write_text(summary_csv_text)
    for name, content in files.items():
        (out / name).write_bytes(content)
    print(f"\nstudy: {len(rows)} cells in {out}/summary.json, summary.csv, "
          + ", ".join(files), file=sys.stderr)


def cmd_study(args: argparse.Namespace) -> int:
    if args.local:
        return _study_local(args)
    return _study_remote(args)


def _study_local(args: argparse.Namespace) -> int:
    from services.optimisation.study.schema import StudyRequest, check_cells, expand, study_axes
    from services.optimisation.study.local import run_study_local
    from services.optimisation.study.plots import PLOTS, study_figure
    from services.optimisation.study.summary import fronts_zip, summary_csv
    from services.platform.settings import get_settings

    request = validate(StudyRequest, read_json(args.file))
    cells = expand(request, get_settings().max_study_cells)
    table = _materials()
    check_cells(cells, table)
    rows, fronts = run_study_local(cells, table, args.processes, _population(), _study_bar)
    axes = study_axes([c.values for c in cells])
    files = {f"{name}.png": study_figure(name, rows, axes, "png") for name in PLOTS}
    files["fronts.zip"] = fronts_zip(rows, fronts, axes)
    _write_study(args.out, rows, summary_csv(rows, axes), files)
    return 0


def _study_remote(args: argparse.Namespace) -> int:
    import time

    with _client(args.api, 120) as client:
        location = _submit(client, args.api, "/v1/studies", read_json(args.file))
        while True:
            study = client.get(location, headers={"Prefer": "wait=2"}).json()
            p = study["progress"]
            _study_bar(p["completed"] + p["failed"] + p["cancelled"], p["cells"],
                       p["generations_done"], 0)
            if study["status"] in ("completed", "failed", "cancelled"):
                break
            time.sleep(0.2)
        rows = client.get(f"{location}/summary").json()
        csv_text = client.get(f"{location}/summary", headers={"Accept": "text/csv"}).text
        files = {f"{name}.png": client.get(f"{location}/plots/{name}.png").content
                 for name in ("min_pnp", "lmf_gap", "composition")}
        files["fronts.zip"] = client.get(f"{location}/fronts.zip").content
    _write_study(args.out, rows, csv_text, files)
    if study["status"] != "completed":
        print(f"the study is {study['status']}", file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="demisurv", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    def add(name: str, func: Callable, help_: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_, description=help_)
        p.set_defaults(func=func)
        return p

    add("budget", cmd_budget, "mission delta-V budget, propellant and tank volume (JSON in, "
        "JSON out)").add_argument("file", nargs="?", help="JSON file (default: stdin)")
    p = add("reentry", cmd_reentry, "demise model: a spacecraft configuration (JSON or CSV) in, "
            "the released objects' fate out")
    p.add_argument("file", nargs="?", help="JSON or CSV file (default: stdin)")
    p.add_argument("--settings", help="CSV input only: JSON with initial_state, options, ...")
    p.add_argument("--plot", help="also write the trajectory plot (PNG) here")
    p = add("casualty", cmd_casualty, "ground casualty risk of an uncontrolled re-entry: a "
            "re-entry configuration plus orbit.inclination_deg and reentry_year in, E_c, the "
            "fragments' casualty areas and the verdicts out")
    p.add_argument("file", nargs="?", help="JSON file (default: stdin)")
    p.add_argument("--report", help="also write the compliance report (self-contained HTML) here")
    p.add_argument("--report-json", help="also write report.json here")
    p = add("survivability", cmd_survivability, "survivability model: structure, components, "
            "orbit, mission and environment in; penetration probabilities out")
    p.add_argument("file", nargs="?", help="JSON file (default: stdin)")
    p.add_argument("--plot", help="also write the flux-element and face-risk plot (PNG) here")
    add("ble", cmd_ble, "critical diameter of a ballistic limit equation (JSON in, JSON out)"
        ).add_argument("file", nargs="?", help="JSON file (default: stdin)")
    p = add("evaluate", cmd_evaluate, "one tank design in a scenario (JSON out)")
    p.add_argument("--scenario", required=True, help="scenario JSON file")
    p.add_argument("--design", required=True,
                   help='e.g. \'{"material": "A316", "tanks": 2, "thickness_mm": 1.5, '
                        '"shape": "cylinder"}\'')
    p.add_argument("--campaign", action="store_true",
                   help="print the design's re-entry configuration with the scenario's "
                        "uncertainty block instead: the campaign (demisurv campaign, POST "
                        "/v1/reentry-campaigns) whose statistics are the design's robust ones")
    p = add("optimise", cmd_optimise, "optimise a scenario's tank design: on a running service "
            "(--api) or locally (--local); writes front.json, front.csv, front.png")
    p.add_argument("file", help="scenario JSON file")
    p.add_argument("--api", default="http://127.0.0.1:8000", help="the service's base URL")
    p.add_argument("--local", action="store_true", help="run here with a process pool")
    p.add_argument("--processes", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", default="front", help="output folder")
    p = add("campaign", cmd_campaign, "Monte-Carlo re-entry campaign: a re-entry "
            "configuration plus \"uncertainties\" in; per fragment the survival probability "
            "with its 95 %% interval, the E_c distribution and sensitivities out (JSON)")
    p.add_argument("file", nargs="?", help="JSON file (default: stdin)")
    p.add_argument("--samples", type=int, help="N (replaces the file's \"samples\")")
    p.add_argument("--seed", type=int, help="replaces the file's \"seed\"")
    p.add_argument("--method", choices=("monte_carlo", "latin_hypercube", "sobol"))
    p.add_argument("--local", action="store_true", help="run here, in this process")
    p.add_argument("--api", default="http://127.0.0.1:8000", help="the service's base URL")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add("migrate", cmd_migrate, "migrate the database to the latest schema")
    p = add("keys", cmd_keys, "operator: API keys (create prints the new key alone on stdout)")
    key_actions = p.add_subparsers(dest="action", required=True)
    q = key_actions.add_parser("create", help="a new key; prints it (shown once)")
    q.add_argument("name", help="1 to 64 of A-Z a-z 0-9 . _ -")
    q.add_argument("--admin", action="store_true", help="sees and cancels every key's jobs")
    q.add_argument("--from-env", metavar="VAR", help="store the key held in this environment "
                   "variable instead of making one (prints nothing; exits 0 if it is active "
                   "under NAME already): the compose stack's DEMISURV_ADMIN_KEY")
    key_actions.add_parser("revoke", help="revoke the active key of that name").add_argument(
        "name")
    key_actions.add_parser("list", help="name, prefix, role, created, state")
    p = add("purge", cmd_purge, "delete the jobs (and studies) finished more than N days ago, "
            "with their artifacts and records")
    p.add_argument("--days", type=float, help="default DEMISURV_RETENTION_DAYS")
    p.add_argument("--dry-run", action="store_true", help="count them, delete nothing")
    p = add("run", cmd_run, "embedded mode: SQLite, filesystem broker, gateway and one worker")
    p.add_argument("--host", default=None, help="default DEMISURV_API_HOST (127.0.0.1)")
    p.add_argument("--port", type=int, default=None)
    p = add("api", cmd_api, "run the gateway (uvicorn)")
    p.add_argument("--host", default=None, help="default DEMISURV_API_HOST (127.0.0.1)")
    p.add_argument("--port", type=int, default=None, help="default DEMISURV_API_PORT (8000)")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--log-level", default="info")
    p = add("worker", cmd_worker, "run a Celery worker on some queues")
    p.add_argument("--queues", help="comma-separated: demise,survivability,orchestrator")
    p.add_argument("--concurrency", type=int, default=1,
                   help="task processes: 1 runs the solo pool, more the prefork pool")
    p.add_argument("--name", default="worker")
    p.add_argument("--beat", action="store_true",
                   help="also run the periodic reconciler (one orchestrator worker per stack)")
    p.add_argument("--log-level", default="INFO")
    p = add("study", cmd_study, "a parametric study, one optimisation per cell: on a running "
            "service (--api) or locally (--local); writes summary.json, summary.csv, the study "
            "plots and fronts.zip")
    p.add_argument("file", help="study JSON file: {\"base\": scenario, \"axes\": {path: values}}")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--api", default="http://127.0.0.1:8000", help="the service's base URL")
    where.add_argument("--local", action="store_true", help="run here with a process pool")
    p.add_argument("--processes", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", default="study", help="output folder")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except BadInput as exc:
        for line in exc.lines:
            print(line, file=sys.stderr)
        return EXIT_BAD_INPUT
    except InputError as exc:
        for loc, msg in exc.errors:
            print(format_error(loc, msg), file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
