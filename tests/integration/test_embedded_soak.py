"""Soak: `demisurv run` kept busy with mixed jobs for a while, and no job lost.

Deselected unless DEMISURV_SOAK_MINUTES is set (``make soak``, 30 minutes by default):

    DEMISURV_SOAK_MINUTES=30 .venv/bin/python -m pytest tests/integration/test_embedded_soak.py -s

Jobs of every kind are submitted in turn (budgets, re-entry analyses, casualty assessments,
survivability analyses, small optimisations, small campaigns, sweeps), a few at a time, until
the duration is over; then every job must end ``completed`` within a grace period. The figures
(jobs by kind, completed, failed, lost, worker restarts, latency) are printed and written to
``soak-report.json`` in the test's folder (or DEMISURV_SOAK_REPORT).
"""

from __future__ import annotations

import json
import os
import signal
import statistics
import time
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest

from tests.integration.embedded_mode import start_embedded

ROOT = Path(__file__).resolve().parents[2]
MINUTES = float(os.environ.get("DEMISURV_SOAK_MINUTES") or 0)
IN_FLIGHT = 3  # jobs outstanding at once: the one worker stays busy, the queue stays short
GRACE_S = 600.0  # after the duration, the time the last jobs have to finish

pytestmark = [pytest.mark.integration, pytest.mark.soak,
              pytest.mark.timeout(MINUTES * 60 + GRACE_S + 300)]


def _example(path: str) -> dict:
    return json.loads((ROOT / "examples" / path).read_text())


def _optimisation(i: int) -> dict:
    scenario = _example("optimisation/reference.json")
    scenario["optimiser"] |= {"population": 12, "generations": 4, "seed": i}  # new designs
    return scenario


def _campaign(i: int) -> dict:
    return _example("campaign/aluminium_tank.json") | {"samples": 64, "seed": i}


BUDGET = {"spacecraft_mass_kg": 2000, "cross_section_m2": 7.3, "altitude_km": 800,
          "inclination_deg": 98, "lifetime_years": 10}
#: kind -> (path, the i-th request); the budget is answered inline, the rest are jobs
KINDS = {
    "budget": ("/v1/mission-budgets", lambda i: BUDGET | {"lifetime_years": 1 + i % 15}),
    "reentry_analysis": ("/v1/reentry-analyses", lambda i: _example("reentry/reference.json")),
    "casualty_assessment": ("/v1/casualty-assessments",
                            lambda i: _example("casualty/reference.json")),
    "survivability_analysis": ("/v1/survivability-analyses",
                               lambda i: _example("survivability/six_tanks.json")),
    "optimisation": ("/v1/optimisations", _optimisation),
    "reentry_campaign": ("/v1/reentry-campaigns", _campaign),
    "mission_sweep": ("/v1/sweeps", lambda i: {"spacecraft_mass_kg": [500, 1000 + i],
                                               "lifetime_years": [3, 10], "altitude_km": [800]}),
}


@dataclass
class Submitted:
    kind: str
    location: str | None
    sent: float
    status: str = "queued"
    ended: float | None = None
    error: str | None = None


def _report(jobs: list[Submitted], restarts: int, minutes: float) -> dict:
    by_kind: dict[str, Counter] = defaultdict(Counter)
    latency: dict[str, list[float]] = defaultdict(list)
    for job in jobs:
        final = job.status if job.status in ("completed", "failed", "cancelled") else "lost"
        by_kind[job.kind][final] += 1
        if job.ended is not None:
            latency[job.kind].append(job.ended - job.sent)

    def summary(values: list[float]) -> dict:
        ordered = sorted(values)
        return {"median_s": round(statistics.median(ordered), 3),
                "p95_s": round(ordered[min(len(ordered) - 1, int(0.95 * len(ordered)))], 3),
                "max_s": round(ordered[-1], 3)} if ordered else {}

    total = Counter()
    for counts in by_kind.values():
        total.update(counts)
    return {"minutes": minutes, "jobs": len(jobs), "completed": total["completed"],
            "failed": total["failed"], "cancelled": total["cancelled"], "lost": total["lost"],
            "worker_restarts": restarts,
            "by_kind": {kind: {"submitted": sum(c.values()), **c, **summary(latency[kind])}
                        for kind, c in sorted(by_kind.items())}}


def test_the_embedded_mode_completes_every_job_of_a_long_mixed_load(tmp_path):
    minutes = MINUTES
    process, base = start_embedded(tmp_path)
    jobs: list[Submitted] = []
    outstanding: list[Submitted] = []
    try:
        with httpx.Client(base_url=base, timeout=60) as c:
            order = list(KINDS)
            end = time.monotonic() + minutes * 60
            i = 0
            while time.monotonic() < end or outstanding:
                if time.monotonic() > end + GRACE_S:
                    break
                while time.monotonic() < end and len(outstanding) < IN_FLIGHT:
                    kind = order[i % len(order)]
                    path, document = KINDS[kind]
                    sent = time.monotonic()
                    response = c.post(path, json=document(i))
                    i += 1
                    if kind == "budget":
                        assert response.status_code == 200, response.text
                        jobs.append(Submitted(kind, None, sent, "completed", time.monotonic()))
                        continue
                    assert response.status_code == 202, response.text
                    job = Submitted(kind, response.headers["location"], sent)
                    jobs.append(job)
                    outstanding.append(job)
                for job in list(outstanding):
                    state = c.get(job.location).json()
                    job.status = state["status"]
                    if job.status in ("completed", "failed", "cancelled"):
                        job.ended, job.error = time.monotonic(), state.get("error")
                        outstanding.remove(job)
                time.sleep(0.5)
    finally:
        log = process.text()
        process.stop(signal.SIGINT, timeout=30)
    report = _report(jobs, log.count("restarting it"), minutes)
    out = Path(os.environ.get("DEMISURV_SOAK_REPORT", tmp_path / "soak-report.json"))
    out.write_text(json.dumps(report, indent=2) + "\n")
    print("\nsoak:", json.dumps(report, indent=2))
    failed = [(j.kind, j.location, j.error) for j in jobs if j.status == "failed"]
    assert not failed, failed
    assert report["lost"] == 0 and report["cancelled"] == 0, report
    assert report["completed"] == report["jobs"] > 0
    assert "Unrecoverable error" not in log, log[-3000:]
