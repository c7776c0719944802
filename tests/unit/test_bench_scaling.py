"""The scaling benchmark's pure parts (benchmarks/bench_scaling.py): the study cut to a size,
the derived compose file, and the rows made of its measurements. The measurement itself needs
a Docker engine: `python -m benchmarks.run --only scaling`."""

import math
from pathlib import Path

import pytest
import yaml

from benchmarks import bench_scaling as bench

ROOT = Path(__file__).resolve().parents[2]
SOURCE = yaml.safe_load((ROOT / "docker-compose.yml").read_text())


def test_the_full_size_is_the_reference_study_itself():
    assert bench.study_of(48)["axes"] == bench.STUDY["axes"]


@pytest.mark.parametrize("cells, shape", [(4, [4, 1, 1]), (8, [4, 2, 1]), (12, [4, 3, 1]),
                                          (3, [3, 1, 1]), (6, [3, 2, 1]), (1, [1, 1, 1])])
def test_a_smaller_study_keeps_each_axis_first_values(cells, shape):
    axes = bench.study_of(cells)["axes"]
    assert [len(v) for v in axes.values()] == shape
    assert math.prod(shape) == cells
    for path, values in axes.items():
        assert values == bench.STUDY["axes"][path][:len(values)]


def test_a_size_the_axes_cannot_make_is_refused():
    with pytest.raises(ValueError, match="DEMISURV_BENCH_SCALING_CELLS=5"):
        bench.study_of(5)


def test_sizes_come_from_the_environment(monkeypatch):
    monkeypatch.setenv("DEMISURV_BENCH_SCALING_CONTAINERS", "1,2")
    monkeypatch.setenv("DEMISURV_BENCH_SCALING_SAMPLES", "500")
    size = bench.sizes()
    assert size["containers"] == [1, 2] and size["samples"] == 500 and size["cells"] == 48


def test_the_derived_stack_is_the_compose_file_with_the_benchmarks_changes():
    doc = bench.derived_compose(SOURCE, {"DEMISURV_X": "1"})
    services = doc["services"]
    assert "tests" not in services and "x-demisurv" not in doc
    assert "ports" not in services["api"]  # no host port: never in another stack's way
    for name in ("api", "migrate", *bench.WORKERS, "worker-orchestrator"):
        assert services[name]["image"] == bench.IMAGE
        assert services[name]["environment"]["DEMISURV_X"] == "1"
        # the rest of the environment and the command are the compose file's
        source = SOURCE["services"][name]
        assert services[name]["command"] == source["command"]
        for key, value in source["environment"].items():
            assert services[name]["environment"][key] == value
    for name in (*bench.WORKERS, "worker-orchestrator"):
        assert services[name]["healthcheck"] == {"disable": True}
    assert services["postgres"] == SOURCE["services"]["postgres"]
    assert SOURCE["services"]["api"]["ports"]  # the source is not changed


def _measure(rate: float, cpu: float, commits: int) -> dict:
    return {"wall": 10.0, "rate": rate, "per_cpu_s": rate * 10 / cpu, "commits": commits,
            "cpu": {"postgres": 2.0, "worker-demise": cpu - 2.0}, "chunks": 20, "tasks": 40}


def test_rows_per_core_speedup_and_the_orchestrator_limit():
    size = {"containers": [1, 2], "cells": 4, "samples": 500, "optimisations": [1, 2, 4],
            "pgbench_s": 5}
    workers = [{"containers": 1, "campaign": _measure(100.0, 8.0, 300),
                "study": _measure(0.2, 8.0, 500)},
               {"containers": 2, "campaign": _measure(150.0, 9.0, 300),
                "study": _measure(0.3, 9.0, 500)}]
    orchestrator = [{"optimisations": n, "per_generation_ms": ms, "steps_s": s, "steps": 61 * n,
                     "wall": 2.0, "orchestrator_cpu_ms": cpu, "idle_cpu": 0.01, "step_ms": 4.0, "commits": 100,
                     "cpu": {}}
                    for n, ms, s, cpu in ((1, 15.0, 60.0, 6.0), (2, 19.0, 100.0, 5.0),
                                          (4, 35.0, 110.0, 5.5))]
    rows = {r["name"]: r for r in bench.rows_of(size, workers, orchestrator, 900.0, 2)}
    two = rows["scaling: 500-sample campaign, 2 container(s) per worker queue"]
    assert two["value"] == 150.0 and "x1.50 of 1 container(s)" in two["notes"]
    assert rows["scaling: 4-cell study, 2 container(s), per core"]["value"] == pytest.approx(0.15)
    assert rows["scaling: database commits/s, campaign, 1 container(s)"]["value"] == 30.0
    per_pg = rows["scaling: database commits per PostgreSQL CPU second (its pattern)"]
    assert per_pg["value"] == pytest.approx(1600 / 8.0)
    limit = rows["scaling: most zero-cost optimisations one orchestrator drives at "
                 "<= 20 ms per generation"]
    assert limit["value"] == 2  # 4 at once took 35 ms per generation
    own = rows["scaling: orchestrator steps/s on a core of its own (1 / CPU per step)"]
    assert own["value"] == pytest.approx(200.0)  # the least CPU per step, 5 ms
    assert "110 steps/s with 4 at once" in own["notes"]
    for row in rows.values():
        assert isinstance(row["value"], (int, float)) and row["unit"]


def test_the_sizing_guide_quotes_its_benchmark_run():
    """docs/howto/sizing.md's figures are rows of the run it links (its report beside it)."""
    import json

    page = (ROOT / "docs/howto/sizing.md").read_text()
    rows = {r["name"]: r["value"] for r in
            json.loads((ROOT / "docs/howto/sizing-bench-report.json").read_text())["results"]}
    assert all(name.startswith("scaling: ") for name in rows)
    figures = []
    for n in (1, 2, 4):
        study = f"scaling: 48-cell study, {n} container(s)"
        campaign = f"scaling: 10000-sample campaign, {n} container(s)"
        figures += [f"{rows[study + ' per worker queue']:.3g} cells/s",
                    f"{rows[study + ', per core']:.3g}", f"{rows[study + ', per CPU second']:.3g}",
                    f"{rows[campaign + ' per worker queue']:.0f} samples/s",
                    f"{rows[campaign + ', per core']:.0f}",
                    f"{rows[campaign + ', per CPU second']:.0f}"]
    for n in (1, 2, 4, 8, 16):
        gap = rows[f"scaling: orchestrator, {n} zero-cost optimisation(s) at once, per generation"]
        figures += [f"| {n} | {gap:.1f} ms | {rows[f'scaling: orchestrator steps/s, {n} at once']:.1f} |"]
    most = "scaling: most zero-cost optimisations one orchestrator drives at <= 20 ms per generation"
    figures += [f"{rows['scaling: orchestrator steps/s on a core of its own (1 / CPU per step)']:.1f} steps/s",
                f"{rows['scaling: database commits per PostgreSQL CPU second (its pattern)']:.0f} commits",
                f"{rows['scaling: database pgbench simple-update (4 clients)']:.0f} tps",
                f"drives at <= 20 ms per generation`: {rows[most]:.0f}"]
    missing = [f for f in figures if f not in page]
    assert not missing


def test_without_a_docker_engine_it_reports_one_skipped_row(monkeypatch):
    monkeypatch.setattr(bench.shutil, "which", lambda _name: None)
    rows = bench.run()
    assert len(rows) == 1 and rows[0]["name"].startswith("scaling: skipped")
    assert "Docker engine" in rows[0]["notes"] and rows[0]["value"] == 0
