"""Mission sizing model: one budget, and a sweep through the service layer."""

from __future__ import annotations

import time

from benchmarks.timing import median_seconds
from models.mission import mission_budget
from services.analyses.mission import MissionSweepRequest, run_mission_sweep


def _median_us(fn, repeat: int = 2000) -> float:
    return median_seconds(fn, repeat, warmup=1) * 1e6


def run() -> list[dict]:
    one = _median_us(lambda: mission_budget(2000.0, 7.29, 800.0, 10.0))
    request = MissionSweepRequest(spacecraft_mass_kg=[250.0 * k for k in range(1, 21)],
                                  lifetime_years=[1.0 * k for k in range(1, 11)],
                                  altitude_km=[500.0 + 50 * k for k in range(10)])
    started = time.perf_counter()
    run_mission_sweep(request)
    sweep_s = time.perf_counter() - started
    return [
        {"name": "mission budget, one mission (model only)", "value": one, "unit": "us"},
        {"name": "mission-sizing sweep, 2000 points (service layer)", "value": sweep_s * 1e3,
         "unit": "ms", "notes": "validation, model and JSON-ready result per point"},
    ]
