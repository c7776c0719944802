"""Monte-Carlo re-entry campaign: 10 000 samples of the reference tank re-entry
(``examples/campaign/reference.json``: the reference configuration, break-up altitude and
flight-path angle uncertain) from POST to completed, through uvicorn, Redis, two worker
processes (every queue) and PostgreSQL, after a warm-up campaign has loaded the kernels in
both workers; samples per second per core against the single sample's time in one process.

Queue overhead per chunk: the same 2000-sample campaign with its chunks sized as usual and
forced into ``campaign_max_chunks`` = 200 chunks; the difference in wall time, times the two
workers, over the difference in chunks. The in-task part (database round trips and sampling,
the task's time less its model time) is read from the chunk rows.
"""

from __future__ import annotations

import json
import statistics
import tempfile
import time
from pathlib import Path

import httpx
from sqlalchemy import create_engine, text

from benchmarks.stack import backing_services, gateway, workers
from benchmarks.timing import median_seconds

ROOT = Path(__file__).resolve().parents[1]
CONFIG = json.loads((ROOT / "examples/campaign/reference.json").read_text())
MANY = {"DEMISURV_CAMPAIGN_CHUNK_S": "1e-9", "DEMISURV_CAMPAIGN_MAX_CHUNKS": "200"}


def _single_sample_ms() -> float:
    from models.casualty.population import default_grid
    from models.materials import material_table
    from services.analyses.campaign.run import prepare, sample_record
    from services.analyses.campaign.sampling import sample_values
    from services.analyses.campaign.schema import CampaignConfig

    campaign = prepare(CampaignConfig.model_validate(CONFIG), material_table(), default_grid(),
                       100000)
    values = sample_values("monte_carlo", 1, 1024, 0, 1024, campaign.inputs)
    counter = iter(range(1024))

    def one() -> None:
        k = next(counter)
        sample_record(campaign, k, values[k])

    return median_seconds(one, 300, 20) * 1e3


def _campaign(base: str, samples: int, seed: int) -> tuple[float, str]:
    with httpx.Client(base_url=base, timeout=120) as c:
        started = time.perf_counter()
        r = c.post("/v1/reentry-campaigns", json=CONFIG | {"samples": samples, "seed": seed})
        assert r.status_code == 202, r.text
        location = r.headers["location"]
        while True:
            job = c.get(location, headers={"Prefer": "wait=30"}).json()
            if job["status"] in ("completed", "failed", "cancelled"):
                break
        wall = time.perf_counter() - started
        assert job["status"] == "completed", job["error"]
    return wall, job["id"]


def _per_chunk_ms(engine, job_id: str, workers_: int = 2) -> float:
    """The last wave's wall time on ``workers_`` workers less its model time, per chunk."""
    with engine.connect() as c:
        wave = c.execute(text("SELECT wave, created_at, evaluated_at FROM campaign_waves "
                              "WHERE job_id = :j ORDER BY wave DESC LIMIT 1"), {"j": job_id}).one()
        model, chunks = c.execute(text("SELECT sum(compute_s), count(*) FROM campaign_chunks "
                                       "WHERE job_id = :j AND wave = :w"),
                                  {"j": job_id, "w": wave.wave}).one()
    wall = (wave.evaluated_at - wave.created_at).total_seconds()
    return (wall * workers_ - model) / chunks * 1e3


def _chunks(engine, job_id: str) -> list:
    with engine.connect() as c:
        return c.execute(text("SELECT compute_s, task_s, samples FROM campaign_chunks "
                              "WHERE job_id = :j"), {"j": job_id}).all()


def _peak_mb(pids: list[int]) -> float:
    """The largest peak resident set (VmHWM) of the processes, in MB."""
    peaks = []
    for pid in pids:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                peaks.append(int(line.split()[1]) / 1024)
    return max(peaks)


def _memory(env: dict, base: str, logs: str) -> tuple[float, float, float]:
    """Peak worker memory after 1 000 and after 40 000 samples (MB), and the latter's wall."""
    with workers(env, 2, logs) as pids:
        _campaign(base, 1000, 5)
        small = _peak_mb(pids)
        wall, _ = _campaign(base, 40000, 6)
        return small, _peak_mb(pids), wall


def run() -> list[dict]:
    single_ms = _single_sample_ms()
    logs = tempfile.mkdtemp(prefix="demisurv-bench-campaign-")
    with backing_services() as (env, backing), gateway(env) as base:
        engine = create_engine(env["DEMISURV_DATABASE_URL"])
        with workers(env, 2, logs):
            _campaign(base, 400, 1)  # loads the kernels in both workers
            walls, ids = [], []
            for seed in (2, 3):
                wall, job_id = _campaign(base, 10000, seed)
                walls.append(wall)
                ids.append(job_id)
            few_wall, few_id = _campaign(base, 2000, 4)
        with workers(env | MANY, 2, logs):
            _campaign(base, 400, 1)
            many_wall, many_id = _campaign(base, 2000, 4)
        small_mb, big_mb, big_wall = _memory(env, base, logs)
        rows = _chunks(engine, ids[-1])
        model_s = sum(r.compute_s for r in rows)
        few, many = _chunks(engine, few_id), _chunks(engine, many_id)
        in_task = statistics.median((r.task_s - r.compute_s) * 1e3 for r in many)
        wave_overhead = _per_chunk_ms(engine, many_id)
        engine.dispose()
    wall = min(walls)
    per_core = 10000 / wall / 2
    overhead_ms = (many_wall - few_wall) * 2 / (len(many) - len(few)) * 1e3
    return [
        {"name": "campaign: 10 000 samples of the reference tank re-entry through the stack",
         "value": wall, "unit": "s", "budget": 8.0,
         "notes": f"{backing}, two worker processes, 2 cores; runs {walls[0]:.2f} / "
                  f"{walls[1]:.2f} s; {len(rows)} chunks, {model_s:.2f} s of model time"},
        {"name": "campaign: samples per second per core (through the stack)",
         "value": per_core, "unit": "1/s", "better": "higher",
         "notes": f"one sample in one process: {single_ms:.2f} ms median "
                  f"({1000 / single_ms:.0f} samples/s)"},
        {"name": "campaign: one sample's re-entry in process, median", "value": single_ms,
         "unit": "ms"},
        {"name": "campaign: queue overhead per chunk", "value": overhead_ms, "unit": "ms",
         "budget": 5.0,
         "notes": f"2000 samples in {len(few)} chunks: {few_wall:.2f} s; in {len(many)} chunks: "
                  f"{many_wall:.2f} s; in-task database and sampling time {in_task:.2f} ms "
                  "median"},
        {"name": "campaign: worker peak memory growth, 1 000 to 40 000 samples",
         "value": big_mb - small_mb, "unit": "MB",
         "notes": f"peak resident set of the larger worker {small_mb:.0f} MB after 1 000 "
                  f"samples, {big_mb:.0f} MB after 40 000 ({big_wall:.1f} s)"},
        {"name": "campaign: queue overhead per chunk, from one wave's timestamps",
         "value": wave_overhead, "unit": "ms", "budget": 5.0,
         "notes": f"the {len(many)}-chunk run's last wave: its wall time x 2 workers less its "
                  "model time, per chunk"},
    ]
