"""Regenerate the documentation's figures (every PNG under docs/) from the committed examples,
through the code paths of the local commands and the workers: the optimisation front of
``demisurv optimise --local`` (reference and robust scenarios), the campaign plots of ``demisurv
campaign --local``, a study's plots as ``demisurv study --local`` draws them and the casualty
report of ``demisurv casualty``, rendered whole by a headless Chromium (Debian's ``chromium``,
as the browser tests use; the figure is skipped, saying so, where there is none).

Every run is seeded (the examples' seeds), so the figures and the numbers printed beside them
are the same on every run; the study runs the reference study's 48 cells with a smaller
optimiser (:data:`STUDY_OPTIMISER`) to fit the script in a few minutes on 2 cores. The printed
lines are what the pages quote: check them against the text after a run.

    .venv/bin/python scripts/doc_figures.py [--only NAME ...] [--out docs] [--processes N]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import sys
import tempfile
import time
from collections import Counter

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

EXAMPLES = ROOT / "examples"
#: the study's cells optimised smaller than the reference study's 80 x 60 (the cells' fronts
#: are then rougher, which the page says): 48 cells of 40 x 20, about 2 minutes of CPU time
STUDY_OPTIMISER = {"population": 40, "generations": 20}
CAMPAIGN_SAMPLES = 1000
#: the report's page width in CSS pixels (the page is captured down to its figure)
REPORT_WIDTH = 1000


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _front_lines(front: list[dict]) -> list[str]:
    kinds = Counter((r["material"], int(r["tanks"]), r["shape"]) for r in front)
    lmf = [r["liquid_mass_fraction"] for r in front]
    pnp = [r["probability_of_no_penetration"] for r in front]
    lines = [f"{len(front)} designs; LMF {min(lmf):.3g} to {max(lmf):.3g}; "
             f"PNP {min(pnp):.3f} to {max(pnp):.3f}"]
    lines += [f"  {n} x {m}, {t} tank(s), {s}" for (m, t, s), n in sorted(kinds.items())]
    return lines


def _rounded(values: dict) -> dict:
    return {k: None if v is None else round(v, 3) for k, v in values.items()}


def optimise(name: str, processes: int) -> tuple[bytes, list[str]]:
    """``demisurv optimise examples/optimisation/<name>.json --local``'s front.png."""
    from cli.sources import population, scenario as read_scenario
    from services.optimisation.local import run_local
    from services.optimisation.plots import front_figure

    scenario, table = read_scenario(str(EXAMPLES / "optimisation" / f"{name}.json"))
    started = time.perf_counter()
    result = run_local(scenario, table, processes, population=population())
    front = result["front"]
    png = front_figure(front, "png", all_points=result["population"], scenario=scenario)
    lines = [f"{time.perf_counter() - started:.1f} s on {processes} processes", *_front_lines(front)]
    robust = [r["robust"] for r in front if r.get("robust")]
    if robust:
        p = [b["demise_probability"] for b in robust]
        p95 = [b["casualty_expectation_p95"] for b in robust]
        materials = Counter(r["material"] for r in front)
        best = max(front, key=lambda r: (r["robust"]["demise_probability"],
                                         r["liquid_mass_fraction"]))
        lines += [f"  demise probability {min(p):.3f} to {max(p):.3f}; largest E_c p95 "
                  f"{max(p95):.2g}; materials {dict(materials)}",
                  f"  most demisable: {best['tanks']} x {best['material']} {best['shape']} "
                  f"{best['thickness_mm']:.2f} mm, LMF {best['liquid_mass_fraction']:.3g}, "
                  f"P = {best['robust']['demise_probability']:.3f} "
                  f"{best['robust']['demise_probability_interval']}"]
    return png, lines


def campaign(processes: int) -> tuple[dict[str, bytes], list[str]]:
    """``demisurv campaign examples/campaign/aluminium_tank.json --samples 1000 --seed 1
    --local --out ...``'s four PNG plots."""
    from cli.analyses import checked
    from cli.sources import materials, population
    from services.analyses.campaign.plots import campaign_figures
    from services.analyses.campaign.run import prepare, run_local_records, sample_columns, \
        summarise
    from services.analyses.casualty.risk import check_casualty_inputs
    from services.platform.settings import get_settings
    from services.spacecraft.requests import campaign_config

    document = json.loads((EXAMPLES / "campaign" / "aluminium_tank.json").read_text())
    document.update(samples=CAMPAIGN_SAMPLES, seed=1)
    table, grid, settings = materials(), population(), get_settings()
    check = lambda c, _m: check_casualty_inputs(c, grid)  # noqa: E731 -- the CLI's check
    config = checked(campaign_config, document, table,
                     max_samples=settings.max_campaign_samples, extra_check=check)
    campaign_ = prepare(config, table, grid, settings.max_campaign_samples, check)
    started = time.perf_counter()
    records, stopped = run_local_records(campaign_, settings.campaign_pilot_samples, None)
    columns = sample_columns(campaign_, records)
    result = summarise(campaign_, columns, stopped)
    figures = {name: content for name, (media, content)
               in campaign_figures(result, columns.ec).items() if media == "image/png"}
    lines = [f"{time.perf_counter() - started:.1f} s, {result['samples']} samples"]
    for f in result["fragments"]:
        lines.append(f"  {f['name']} ({f['id']}): " + "; ".join(
            f"{k} {v['probability']:.3f} [{v['interval'][0]:.3f}, {v['interval'][1]:.3f}]"
            for k, v in f["outcome_probabilities"].items() if "interval" in v))
        lines.append(f"    impact energy median {f['impact_energy_j']['median']:.3g} J; "
                     f"sensitivity of survival {_rounded(f['sensitivity']['survived'])}")
    ec = result["casualty_expectation"]
    lines.append(f"  E_c: mean {ec['mean']:.3g}, max {ec['max']:.3g}, p95 {ec['p95']:.3g}; "
                 f"sensitivity {_rounded(result['sensitivity']['outputs']['casualty_expectation'])}")
    return figures, lines


def casualty_report(out_png: pathlib.Path) -> list[str]:
    """``demisurv casualty examples/casualty/reference.json --out ...``'s report.html, captured
    by headless Chromium at :data:`REPORT_WIDTH` from its top to its figure, whole."""
    from cli.analyses import checked
    from cli.sources import materials, population
    from services.analyses.casualty.risk import check_casualty_inputs
    from services.analyses.runner import assess_casualty
    from services.spacecraft.requests import reentry_config

    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        return ["skipped: no chromium on PATH (apt-get install chromium)"]
    from playwright.sync_api import sync_playwright

    table, grid = materials(), population()
    config = checked(reentry_config, json.loads((EXAMPLES / "casualty" / "reference.json")
                                                .read_text()), table, casualty=True)
    check_casualty_inputs(config, grid)
    outcome = assess_casualty(config, table, grid)
    with tempfile.TemporaryDirectory() as folder:
        page_file = pathlib.Path(folder) / "report.html"
        page_file.write_bytes(outcome.artifacts["report.html"][1])
        with sync_playwright() as p:
            chrome = p.chromium.launch(executable_path=browser,
                                       args=["--no-sandbox", "--disable-gpu"])
            page = chrome.new_page(viewport={"width": REPORT_WIDTH, "height": 800})
            page.goto(page_file.as_uri())
            # from the top to below the latitude figure, whole (the assumptions and the
            # versions below it are tables of text the page describes in words)
            bottom = page.locator("#latitude-figure").bounding_box()
            height = bottom["y"] + bottom["height"] + 24
            page.screenshot(path=str(out_png), full_page=True,
                            clip={"x": 0, "y": 0, "width": REPORT_WIDTH, "height": height})
            chrome.close()
    r = outcome.result
    return [f"E_c {r['casualty_expectation']:.4g}, P {r['casualty_probability']:.4g}, "
            f"area {r['total_casualty_area_m2']:.4g} m^2, density "
            f"{r['effective_population_density_per_km2']:.4g} /km^2; outcomes {r['outcomes']}",
            *[f"  {f['name']}: {f['outcome']}, {f['mass_kg']:.4g} kg, "
              f"{f.get('impact_energy_j')} J, area {f.get('casualty_area_m2')}"
              for f in r["fragments"]]]


def study(processes: int) -> tuple[dict[str, bytes], list[str]]:
    """``demisurv study examples/studies/reference-study.json --local``'s plots, the cells'
    optimiser at :data:`STUDY_OPTIMISER`."""
    from cli.sources import materials, population
    from services.job_checks import check_optimisation
    from services.optimisation.study.local import run_study_local
    from services.optimisation.study.plots import PLOTS, study_figure
    from services.optimisation.study.schema import StudyRequest, check_cells, expand, study_axes
    from services.platform.settings import get_settings

    document = json.loads((EXAMPLES / "studies" / "reference-study.json").read_text())
    document["base"]["optimiser"].update(STUDY_OPTIMISER)
    request = StudyRequest.model_validate(document)
    settings = get_settings()
    cells = expand(request, settings.max_study_cells)
    table = materials()
    check_cells(cells, table, lambda cell, table: check_optimisation(settings, cell, table))
    started = time.perf_counter()
    def progress(done: int, count: int, generation: int, _generations: int) -> None:
        if generation == 1:  # a cell's first generation: say which, and when
            _say(f"  study: cell {done + 1} of {count} at {time.perf_counter() - started:.0f} s")

    rows, fronts = run_study_local(cells, table, processes, population(), progress)
    axes = study_axes([c.values for c in cells])
    figures = {name: study_figure(name, rows, axes, "png") for name in PLOTS}
    lines = [f"{time.perf_counter() - started:.1f} s, {len(cells)} cells"]
    for row, front in zip(rows, fronts):
        materials_ = Counter(r["material"] for r in front)
        shapes = Counter(r["shape"] for r in front)
        lines.append(f"  {row['cell']}: {len(front)} designs, PNP {row['min_pnp']:.3f}-"
                     f"{row['max_pnp']:.3f}, gap {row['lmf_gap']:.3f}, {dict(materials_)}, "
                     f"{dict(shapes)}, tanks {row['tanks']}, below 15 J {row['below_15_j']}")
    return figures, lines


#: the casualty report first: it names the code's commit, "-dirty" once a figure has changed
FIGURES = ("casualty-report", "reference-front", "robust-front", "campaign", "study")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", choices=FIGURES, default=list(FIGURES))
    parser.add_argument("--out", default=str(ROOT / "docs"), help="the docs folder")
    parser.add_argument("--processes", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    started = time.perf_counter()
    for name in args.only:
        t0 = time.perf_counter()
        if name in ("reference-front", "robust-front"):
            png, lines = optimise(name.split("-")[0], args.processes)
            (out / f"{name}.png").write_bytes(png)
        elif name == "campaign":
            figures, lines = campaign(args.processes)
            for plot, png in figures.items():
                (out / f"campaign-{plot}").write_bytes(png)  # plot: "<name>.png"
        elif name == "casualty-report":
            lines = casualty_report(out / "casualty-report.png")
        else:
            figures, lines = study(args.processes)
            (out / "study").mkdir(exist_ok=True)
            for plot, png in figures.items():
                (out / "study" / f"{plot}.png").write_bytes(png)
        _say(f"{name} ({time.perf_counter() - t0:.1f} s):")
        for line in lines:
            _say(f"  {line}")
    _say(f"all figures in {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
