"""Survivability model: one 6-tank design (MODELS.md 6.1/6.3) after warm-up, and scaling."""

from __future__ import annotations

import time

from models.materials import material_table
from models.survivability.environment import builtin_environment
from services.analyses.survivability import tank_design_pnp, tank_scenario
from benchmarks.timing import median_seconds


def _median_ms(fn, repeat=40, warmup=3):
    return median_seconds(fn, repeat, warmup) * 1e3


def run() -> list[dict]:
    mats = material_table()
    al, ti = mats["Al-6061-T6"], mats["Ti-6Al-4V"]
    rows = []
    scenario = tank_scenario(1.7, al)
    n_el = scenario.environment.n
    t6 = _median_ms(lambda: tank_design_pnp(scenario, 6, "sphere", 0.2, 0.002, ti, 10))
    rows.append({"name": "survivability: one 6-tank design (spheres)", "value": t6, "unit": "ms",
                 "budget": 10.0, "better": "lower", "notes": f"{n_el} flux elements, 6 faces, cf_ball circle"})
    tc = _median_ms(lambda: tank_design_pnp(scenario, 6, "cylinder", 0.2, 0.002, ti, 10))
    rows.append({"name": "survivability: one 6-tank design (cylinders)", "value": tc, "unit": "ms",
                 "budget": 10.0, "better": "lower", "notes": f"{n_el} flux elements"})
    for n in (1, 2, 4):
        rows.append({"name": f"survivability: {n}-tank design", "value":
                     _median_ms(lambda n=n: tank_design_pnp(scenario, n, "sphere", 0.2, 0.002, ti, 10), repeat=20),
                     "unit": "ms", "notes": f"{n_el} flux elements"})
    for n_az_d, n_az_m, n_el_m in ((18, 4, 4), (72, 16, 12)):
        env = builtin_environment(800, 98, n_azimuth_debris=n_az_d, n_azimuth_meteoroid=n_az_m,
                                  n_elevation_meteoroid=n_el_m)
        sc = tank_scenario(1.7, al, environment=env)
        rows.append({"name": f"survivability: 6-tank design, {env.n} elements", "value":
                     _median_ms(lambda sc=sc: tank_design_pnp(sc, 6, "sphere", 0.2, 0.002, ti, 10), repeat=20),
                     "unit": "ms", "notes": "element-count scaling"})
    t0 = time.perf_counter()
    builtin_environment(800, 98)
    rows.append({"name": "survivability: build built-in flux elements (once per scenario)",
                 "value": (time.perf_counter() - t0) * 1e3, "unit": "ms"})
    return rows
