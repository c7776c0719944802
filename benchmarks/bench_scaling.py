"""Measured scaling on the compose stack (issue 27 item 3): the figures of the sizing guide
(docs/howto/sizing.md).

The stack is docker-compose.yml itself, run under a compose project of its own
(``demisurvbenchscaling``, so it never touches another stack) and an image tag of its own, with
these changes, written to a derived compose file: the gateway publishes no port (it is reached
at its container's address), the workers' healthchecks are off (each costs half a CPU second
every 10 s per container: with 10 containers a quarter of this machine's 2 cores would be
charged to the scaling; a worker counts as up when its log says " ready."), and a key may run
64 jobs at once (the orchestrator part runs up to 16 optimisations side by side). Everything
is removed afterwards (``down -v``); the image is kept (its layers are the build cache).

* **Workers**: for 1, 2 and 4 containers of each of ``worker-demise`` and
  ``worker-survivability`` (``--scale``; each container runs 2 processes, the compose file's
  ``--concurrency 2``): a 10 000-sample re-entry campaign (examples/campaign/reference.json) and
  the 48-cell reference study (examples/studies/reference-study.json, design cache emptied
  first), POST to completed; samples and cells per second, per core of the machine, and per
  CPU second the stack's containers spent (cgroup cpuacct), which holds even when other work
  shares the cores. A warm-up campaign and a small study run first at each size.
* **Orchestrator**: one orchestrator container (one process) driving 1, 2, 4, 8, 16 copies of
  the reference optimisation (80 x 60) at once with zero-cost evaluations: the design cache
  holds every design (one real run first) and ``DEMISURV_DISPATCH_CACHED_DESIGNS`` sends them
  through the queues anyway, the tasks returning the cached scores without running a model
  (bench_optimisation's "free models"). Steps per second: generation records written per
  second while every copy runs; per generation: the median time between a job's consecutive
  records; the largest number of copies at or under 20 ms per generation (SERVICE.md 5's
  queue-overhead budget); and the orchestrator's CPU per step, whose inverse is what one
  orchestrator process can step when it has a core to itself.
* **Database**: ``pg_stat_database.xact_commit`` of the stack's database before and after each
  run: commits per second at the run's chunk rate, commits per chunk or task, and commits per
  CPU second of the PostgreSQL container (its capacity per core); beside them pgbench's
  built-in simple-update (one commit per transaction, 4 clients) in a scratch database of the
  same server, the commit rate the server sustains on this disk.

Sizes (environment, for a short check run): DEMISURV_BENCH_SCALING_CONTAINERS ("1,2,4"),
DEMISURV_BENCH_SCALING_CELLS (48; taken from the reference study's axes in order),
DEMISURV_BENCH_SCALING_SAMPLES (10000), DEMISURV_BENCH_SCALING_OPTIMISATIONS ("1,2,4,8,16"),
DEMISURV_BENCH_SCALING_PGBENCH_S (20). Without an answering Docker engine the module reports
one row saying it was skipped.
"""

from __future__ import annotations

import contextlib
import copy
import json
import os
import secrets
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import yaml

ROOT = Path(__file__).resolve().parents[1]
PROJECT = "demisurvbenchscaling"
IMAGE = f"{PROJECT}/demisurv:latest"
WORKERS = ("worker-demise", "worker-survivability")
CONCURRENCY = 2  # processes per worker container: docker-compose.yml's --concurrency 2
STUDY = json.loads((ROOT / "examples/studies/reference-study.json").read_text())
SMALL_STUDY = json.loads((ROOT / "examples/studies/small-study.json").read_text())
CAMPAIGN = json.loads((ROOT / "examples/campaign/reference.json").read_text())
OPTIMISATION = json.loads((ROOT / "examples/optimisation/reference.json").read_text())
BUDGET_S = 0.020  # SERVICE.md 5: queue overhead per generation
IDLE_S = 10.0  # seconds the idle orchestrator's CPU is measured over


def _ints(name: str, default: str) -> list[int]:
    return [int(v) for v in os.environ.get(name, default).split(",") if v.strip()]


def sizes() -> dict:
    """The run's sizes from the environment (defaults: the full measurement)."""
    return {"containers": _ints("DEMISURV_BENCH_SCALING_CONTAINERS", "1,2,4"),
            "cells": int(os.environ.get("DEMISURV_BENCH_SCALING_CELLS", "48")),
            "samples": int(os.environ.get("DEMISURV_BENCH_SCALING_SAMPLES", "10000")),
            "optimisations": _ints("DEMISURV_BENCH_SCALING_OPTIMISATIONS", "1,2,4,8,16"),
            "pgbench_s": int(os.environ.get("DEMISURV_BENCH_SCALING_PGBENCH_S", "20"))}


def study_of(cells: int, study: dict = STUDY) -> dict:
    """The reference study cut to ``cells`` cells: each axis in order keeps its first values,
    as many as divide what is left (48: 4 x 4 x 3; 4: the four masses, 3 years, 3 tanks)."""
    axes, left = {}, cells
    for path, values in study["axes"].items():
        keep = max(k for k in range(1, len(values) + 1) if left % k == 0)
        axes[path] = values[:keep]
        left //= keep
    if left != 1:
        raise ValueError(f"DEMISURV_BENCH_SCALING_CELLS={cells}: not a product of the "
                         f"reference study's axes {[len(v) for v in study['axes'].values()]}")
    return study | {"name": f"{study['name']} (first {cells} cells)", "axes": axes}


def compose_command() -> list[str] | None:
    """``docker compose`` (v2) where it is installed, else docker-compose 1.29, as the
    Makefile's; None when no Docker engine answers."""
    if shutil.which("docker") is None or subprocess.run(
            ["docker", "info"], capture_output=True).returncode != 0:
        return None
    if subprocess.run(["docker", "compose", "version"], capture_output=True).returncode == 0:
        return ["docker", "compose"]
    return ["docker-compose"] if shutil.which("docker-compose") else None


def derived_compose(source: dict, extra_env: dict[str, str]) -> dict:
    """docker-compose.yml's services for the benchmark: own image tag, no published port, no
    worker healthchecks, ``extra_env`` in every demisurv service's environment."""
    doc = copy.deepcopy(source)
    doc.pop("x-demisurv", None)
    doc.pop("x-worker-health", None)
    for name, service in doc["services"].items():
        if service.get("image", "").startswith("demisurv:"):
            service["image"] = IMAGE
            service["environment"] = {**service.get("environment", {}), **extra_env}
        if name == "api":
            service.pop("ports", None)
        if name.startswith("worker-"):
            service["healthcheck"] = {"disable": True}
    doc["services"].pop("tests", None)
    return doc


class Stack:
    """The benchmark's compose project: up, scale, SQL, CPU counters, down."""

    def __init__(self, compose: list[str], workdir: str):
        self.compose_cmd, self.workdir = compose, workdir
        self.source = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
        self.admin_key = "dsv_" + secrets.token_urlsafe(32)
        self.env = os.environ | {"DEMISURV_ADMIN_KEY": self.admin_key,
                                 "COMPOSE_PROJECT_NAME": PROJECT}
        self.file = os.path.join(workdir, "compose.yml")
        self.configure({})
        self.base = ""

    def configure(self, extra: dict[str, str]) -> None:
        extra = {"DEMISURV_QUOTA_RUNNING_JOBS": "64", **extra}
        Path(self.file).write_text(yaml.safe_dump(derived_compose(self.source, extra)))

    def compose(self, *args: str, check: bool = True) -> str:
        done = subprocess.run([*self.compose_cmd, "-p", PROJECT, "-f", self.file,
                               "--project-directory", str(ROOT), *args], env=self.env,
                              capture_output=True, text=True)
        if check and done.returncode != 0:
            raise RuntimeError(f"compose {' '.join(args)}: {done.stderr[-2000:]}")
        return done.stdout

    def build(self) -> None:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                                text=True).stdout.strip()
        self.compose("build", "--build-arg", f"DEMISURV_COMMIT={commit}", "api")

    def up(self, workers: int, timeout_s: float = 300) -> None:
        """Every service up with ``workers`` containers per worker queue, each worker ready."""
        scale = [a for w in WORKERS for a in ("--scale", f"{w}={workers}")]
        self.compose("up", "-d", *scale)
        deadline = time.monotonic() + timeout_s
        for service in (*WORKERS, "worker-orchestrator"):
            for cid in self.ids(service):
                while " ready." not in _logs(cid):
                    if time.monotonic() > deadline:
                        raise RuntimeError(f"{service} {cid[:12]} not ready in {timeout_s} s")
                    time.sleep(1)
        ip = subprocess.run(["docker", "inspect", "--format",
                             "{{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}",
                             self.ids("api")[0]], capture_output=True, text=True).stdout.strip()
        self.base = f"http://{ip}:8000"
        while True:
            with contextlib.suppress(httpx.HTTPError):
                if httpx.get(f"{self.base}/readyz", timeout=2).status_code == 200:
                    return
            if time.monotonic() > deadline:
                raise RuntimeError("the gateway is not ready")
            time.sleep(1)

    def ids(self, service: str) -> list[str]:
        return self.compose("ps", "-q", service).split()

    def all_ids(self) -> list[str]:
        return self.compose("ps", "-q").split()

    def sql(self, query: str) -> list[list[str]]:
        out = subprocess.run(["docker", "exec", self.ids("postgres")[0], "psql", "-U",
                              "demisurv", "-d", "demisurv", "-At", "-F", "\t", "-c", query],
                             capture_output=True, text=True, check=True).stdout
        return [line.split("\t") for line in out.splitlines() if line]

    def commits(self) -> int:
        return int(self.sql("SELECT xact_commit FROM pg_stat_database "
                            "WHERE datname = 'demisurv'")[0][0])

    def down(self) -> None:
        self.compose("down", "-v", "--remove-orphans", "-t", "20", check=False)

    def client(self) -> httpx.Client:
        return httpx.Client(base_url=self.base, timeout=120,
                            headers={"Authorization": f"Bearer {self.admin_key}"})


def _logs(container_id: str) -> str:
    done = subprocess.run(["docker", "logs", container_id], capture_output=True, text=True)
    return done.stdout + done.stderr


def cpu_s(container_id: str) -> float:
    """CPU seconds a container has used (cgroup v1 cpuacct, else v2 cpu.stat); nan if unread."""
    for path, scale in ((f"/sys/fs/cgroup/cpuacct/docker/{container_id}/cpuacct.usage", 1e-9),
                        (f"/sys/fs/cgroup/system.slice/docker-{container_id}.scope/cpu.stat",
                         1e-6)):
        with contextlib.suppress(OSError, ValueError, IndexError):
            text_ = Path(path).read_text()
            if path.endswith("cpu.stat"):
                return int(text_.split("usage_usec")[1].split()[0]) * scale
            return int(text_) * scale
    return float("nan")


class Meter:
    """Wall time, CPU seconds per service and database commits over a block."""

    def __init__(self, stack: Stack):
        self.stack = stack

    def __enter__(self):
        self.services = {cid: svc for svc in ("postgres", "redis", "api", "worker-orchestrator",
                                              *WORKERS) for cid in self.stack.ids(svc)}
        self.cpu0 = {cid: cpu_s(cid) for cid in self.services}
        self.commits0 = self.stack.commits()
        self.t0 = time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.t0
        self.commits = self.stack.commits() - self.commits0
        self.cpu: dict[str, float] = {}
        for cid, service in self.services.items():
            self.cpu[service] = self.cpu.get(service, 0.0) + cpu_s(cid) - self.cpu0[cid]
        return False

    @property
    def total_cpu(self) -> float:
        return sum(self.cpu.values())


def _progress(measurement: dict) -> None:
    """Each measurement as it is made (a long run's figures survive its interruption)."""
    print(f"# bench_scaling: {json.dumps(measurement)}", file=sys.stderr, flush=True)


def _wait(client: httpx.Client, location: str) -> dict:
    while True:
        doc = client.get(location, headers={"Prefer": "wait=30"}).json()
        if doc["status"] in ("completed", "failed", "cancelled"):
            if doc["status"] != "completed":
                raise RuntimeError(f"{location} ended {doc['status']}: {doc.get('error')}")
            return doc


def _post(client: httpx.Client, path: str, body: dict) -> str:
    response = client.post(path, json=body)
    if response.status_code != 202:
        raise RuntimeError(f"POST {path}: {response.status_code} {response.text[:500]}")
    return response.headers["location"]


def campaign(stack: Stack, samples: int, seed: int) -> tuple[Meter, str]:
    with stack.client() as c, Meter(stack) as meter:
        job = _wait(c, _post(c, "/v1/reentry-campaigns",
                             CAMPAIGN | {"samples": samples, "seed": seed}))
    return meter, job["id"]


def study(stack: Stack, body: dict) -> tuple[Meter, dict]:
    with stack.client() as c, Meter(stack) as meter:
        doc = _wait(c, _post(c, "/v1/studies", body))
    return meter, doc


def _per_unit(meter: Meter, units: float) -> dict:
    return {"wall": meter.wall, "rate": units / meter.wall,
            "per_cpu_s": units / meter.total_cpu, "cpu": dict(meter.cpu),
            "commits": meter.commits}


def measure_workers(stack: Stack, size: dict) -> list[dict]:
    """Campaign and study throughput at each worker-container count."""
    body = study_of(size["cells"])
    out = []
    for n in size["containers"]:
        stack.up(n)
        campaign(stack, 400, 1)  # loads the kernels where the tasks land
        stack.sql("TRUNCATE design_evaluations")
        study(stack, SMALL_STUDY)
        meter, job_id = campaign(stack, size["samples"], 2)
        chunks = int(stack.sql(f"SELECT count(*) FROM campaign_chunks "
                               f"WHERE job_id = '{job_id}'")[0][0])
        camp = _per_unit(meter, size["samples"]) | {"chunks": chunks}
        stack.sql("TRUNCATE design_evaluations")
        meter, doc = study(stack, body)
        tasks = int(stack.sql(f"SELECT count(*) FROM evaluation_tasks t JOIN jobs j "
                              f"ON j.id = t.job_id WHERE j.study_id = '{doc['id']}'")[0][0])
        out.append({"containers": n, "campaign": camp,
                    "study": _per_unit(meter, size["cells"]) | {"tasks": tasks}})
        _progress(out[-1])
    return out


def _generation_times(stack: Stack, job_ids: list[str]) -> dict[str, list[float]]:
    ids = ",".join(f"'{j}'" for j in job_ids)
    times: dict[str, list[float]] = {j: [] for j in job_ids}
    for job_id, t in stack.sql(f"SELECT job_id, extract(epoch FROM created_at) FROM "
                               f"optimisation_generations WHERE job_id IN ({ids}) "
                               f"ORDER BY job_id, generation"):
        times[job_id].append(float(t))
    return times


def measure_orchestrator(stack: Stack, size: dict) -> list[dict]:
    """Zero-cost optimisations side by side on one orchestrator."""
    stack.configure({"DEMISURV_DISPATCH_CACHED_DESIGNS": "true"})
    stack.up(1)
    with stack.client() as c:
        _wait(c, _post(c, "/v1/optimisations", OPTIMISATION))  # fills the design cache
    # what the orchestrator spends with no job (its share of the reconciler's passes, Celery's
    # heartbeats), charged to no step
    orchestrator = stack.ids("worker-orchestrator")[0]
    idle0, t0 = cpu_s(orchestrator), time.perf_counter()
    time.sleep(IDLE_S)
    idle = (cpu_s(orchestrator) - idle0) / (time.perf_counter() - t0)
    out = []
    for n in size["optimisations"]:
        with stack.client() as c, Meter(stack) as meter:
            locations = [_post(c, "/v1/optimisations", OPTIMISATION) for _ in range(n)]
            jobs = [_wait(c, loc) for loc in locations]
        times = _generation_times(stack, [j["id"] for j in jobs])
        gaps = [b - a for t in times.values() for a, b in zip(t[1:], t[2:])]  # from record 1 on
        start = max(t[1] for t in times.values())  # every copy running: from the last one's
        end = min(t[-1] for t in times.values())   # first step to the first one's last
        inside = sum(1 for t in times.values() for x in t if start <= x <= end)
        steps = sum(len(t) for t in times.values())
        steps_s = (inside - 1) / (end - start) if end > start and inside > 1 else float("nan")
        step_ms = [float(s) for (s,) in stack.sql(
            "SELECT (stats->>'step_s')::float * 1000 FROM optimisation_generations WHERE "
            "job_id IN (" + ",".join(f"'{j['id']}'" for j in jobs) + ") AND generation > 0")]
        out.append({"optimisations": n, "per_generation_ms": statistics.median(gaps) * 1e3,
                    "steps_s": steps_s, "steps": steps, "wall": meter.wall,
                    "orchestrator_cpu_ms": (meter.cpu["worker-orchestrator"]
                                            - idle * meter.wall) / steps * 1e3,
                    "idle_cpu": idle,
                    "step_ms": statistics.median(step_ms), "commits": meter.commits,
                    "cpu": dict(meter.cpu)})
        _progress(out[-1])
    return out


def pgbench(stack: Stack, seconds: int) -> float:
    """pgbench simple-update tps (4 clients, 2 threads) in a scratch database."""
    pg = stack.ids("postgres")[0]
    run = ["docker", "exec", pg]
    subprocess.run([*run, "createdb", "-U", "demisurv", "pgbench_scratch"], check=True,
                   capture_output=True)
    try:
        subprocess.run([*run, "pgbench", "-U", "demisurv", "-i", "-q", "-s", "4",
                        "pgbench_scratch"], check=True, capture_output=True)
        out = subprocess.run([*run, "pgbench", "-U", "demisurv", "-n", "-b", "simple-update",
                              "-c", "4", "-j", "2", "-T", str(seconds), "pgbench_scratch"],
                             check=True, capture_output=True, text=True).stdout
    finally:
        subprocess.run([*run, "dropdb", "-U", "demisurv", "pgbench_scratch"],
                       capture_output=True)
    return float(next(line for line in out.splitlines() if line.startswith("tps")).split()[2])


def rows_of(size: dict, workers: list[dict], orchestrator: list[dict], tps: float,
            cores: int) -> list[dict]:
    """The report's rows from the measurements (pure: tested on its own)."""
    rows: list[dict] = []
    first = workers[0]
    for kind, unit, what in (("campaign", "samples", f"{size['samples']}-sample campaign"),
                             ("study", "cells", f"{size['cells']}-cell study")):
        for w in workers:
            m, n = w[kind], w["containers"]
            speedup = m["rate"] / first[kind]["rate"]
            cpu = ", ".join(f"{s} {v:.1f}" for s, v in m["cpu"].items())
            rows.append({
                "name": f"scaling: {what}, {n} container(s) per worker queue",
                "value": m["rate"], "unit": f"{unit}/s", "better": "higher",
                "notes": f"{m['wall']:.1f} s wall; {n * CONCURRENCY} processes per queue; "
                         f"x{speedup:.2f} of {first['containers']} container(s); CPU s: {cpu}"})
            rows.append({"name": f"scaling: {what}, {n} container(s), per core",
                         "value": m["rate"] / cores, "unit": f"{unit}/s", "better": "higher",
                         "notes": f"over the machine's {cores} cores"})
            rows.append({"name": f"scaling: {what}, {n} container(s), per CPU second",
                         "value": m["per_cpu_s"], "unit": f"{unit}/cpu-s", "better": "higher",
                         "notes": "over the CPU time of every container of the stack"})
    for w in workers:
        for kind, per in (("campaign", "chunk"), ("study", "task")):
            m = w[kind]
            units = m["chunks"] if kind == "campaign" else m["tasks"]
            rows.append({
                "name": f"scaling: database commits/s, {kind}, {w['containers']} container(s)",
                "value": m["commits"] / m["wall"], "unit": "1/s",
                "notes": f"{m['commits']} commits for {units} {per}s "
                         f"({m['commits'] / max(units, 1):.1f} per {per}, "
                         f"{units / m['wall']:.1f} {per}s/s); PostgreSQL CPU "
                         f"{m['cpu']['postgres']:.1f} s; xact_commit: every transaction, the "
                         "gateway's and reconciler's reads included"})
    pg_cpu = sum(w[k]["cpu"]["postgres"] for w in workers for k in ("campaign", "study"))
    commits = sum(w[k]["commits"] for w in workers for k in ("campaign", "study"))
    rows.append({"name": "scaling: database commits per PostgreSQL CPU second (its pattern)",
                 "value": commits / pg_cpu, "unit": "1/cpu-s", "better": "higher",
                 "notes": f"{commits} commits in the worker runs, {pg_cpu:.1f} s of PostgreSQL "
                          "CPU: the commit rate one PostgreSQL core carries"})
    rows.append({"name": "scaling: database pgbench simple-update (4 clients)", "value": tps,
                 "unit": "tps", "better": "higher",
                 "notes": f"{size['pgbench_s']} s in a scratch database of the stack's "
                          "PostgreSQL: one commit per transaction"})
    for o in orchestrator:
        rows.append({
            "name": f"scaling: orchestrator, {o['optimisations']} zero-cost optimisation(s) "
                    "at once, per generation",
            "value": o["per_generation_ms"], "unit": "ms", "budget": BUDGET_S * 1e3,
            "notes": f"median gap between a job's generation records; {o['steps']} steps in "
                     f"{o['wall']:.1f} s; step itself {o['step_ms']:.1f} ms median; "
                     f"{o['commits']} commits"})
        rows.append({
            "name": f"scaling: orchestrator steps/s, {o['optimisations']} at once",
            "value": o["steps_s"], "unit": "1/s", "better": "higher",
            "notes": f"generation records per second while every copy runs; orchestrator CPU "
                     f"{o['orchestrator_cpu_ms']:.1f} ms per step (less its idle "
                     f"{o['idle_cpu'] * 1e3:.0f} ms/s)"})
    within = [o["optimisations"] for o in orchestrator if o["per_generation_ms"] <= BUDGET_S * 1e3]
    rows.append({"name": "scaling: most zero-cost optimisations one orchestrator drives at "
                         "<= 20 ms per generation", "value": max(within, default=0),
                 "unit": "jobs", "better": "higher",
                 "notes": f"of {[o['optimisations'] for o in orchestrator]} at once, measured"})
    busiest = max(orchestrator, key=lambda o: o["steps_s"])
    cpu_ms = min(o["orchestrator_cpu_ms"] for o in orchestrator)
    rows.append({"name": "scaling: orchestrator steps/s on a core of its own (1 / CPU per step)",
                 "value": 1e3 / cpu_ms, "unit": "1/s", "better": "higher",
                 "notes": f"{cpu_ms:.1f} ms of orchestrator CPU per step (least over the runs); "
                          f"measured at most {busiest['steps_s']:.0f} steps/s with "
                          f"{busiest['optimisations']} at once on {cores} shared cores; "
                          f"at 20 ms per generation that core drives "
                          f"{1e3 / cpu_ms * BUDGET_S:.1f} optimisations"})
    return rows


def run() -> list[dict]:
    compose = compose_command()
    if compose is None:
        return [{"name": "scaling: skipped, no Docker engine answers", "value": 0,
                 "unit": "-", "notes": "`docker info` failed or no compose command: the "
                 "compose-stack scaling needs a Docker engine"}]
    size = sizes()
    study_of(size["cells"])  # a bad size fails before anything starts
    workdir = tempfile.mkdtemp(prefix="demisurv-bench-scaling-")
    stack = Stack(compose, workdir)
    stack.down()  # a previous run's leftovers, if it was killed
    try:
        stack.build()
        workers = measure_workers(stack, size)
        tps = pgbench(stack, size["pgbench_s"])
        orchestrator = measure_orchestrator(stack, size)
    finally:
        stack.down()
        shutil.rmtree(workdir, ignore_errors=True)
    return rows_of(size, workers, orchestrator, tps, os.cpu_count() or 1)


if __name__ == "__main__":
    for row in run():
        print(f"{row['name']:78} {row['value']:10.4g} {row['unit']}  {row.get('notes', '')}")
