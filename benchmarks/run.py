"""Run every benchmark module and write bench-report.json plus a short table.

Each ``benchmarks/bench_*.py`` exposes ``run() -> list[dict]``; a dict has at least
``name``, ``value``, ``unit`` and may add ``budget`` (same unit), ``better`` ("lower" or
"higher") and ``notes``. Figures are reported, never asserted.

Modules run one after another with a pause between them (``--settle``): this 2-core machine
runs slower for a while after sustained load (the free-model queue overhead measured 24 ms
right after the demise benchmark's compile runs, 18 ms after 30 s idle), so each module starts
on a rested machine instead of inheriting the one before's load.
"""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import platform
import sys
import time
from pathlib import Path

import benchmarks


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="bench-report.json")
    parser.add_argument("--only", help="run modules whose name contains this text")
    parser.add_argument("--settle", type=float, default=30.0,
                        help="seconds idle before each module after the first")
    args = parser.parse_args(argv)
    rows: list[dict] = []
    selected = [info for info in sorted(pkgutil.iter_modules(benchmarks.__path__),
                                        key=lambda m: m.name)
                if info.name.startswith("bench_") and (not args.only or args.only in info.name)]
    for index, info in enumerate(selected):
        if index:
            time.sleep(args.settle)
        module = importlib.import_module(f"benchmarks.{info.name}")
        started = time.perf_counter()
        for row in module.run():
            row.setdefault("module", info.name)
            rows.append(row)
        print(f"# {info.name}: {time.perf_counter() - started:.1f} s", file=sys.stderr)
    report = {
        "machine": {"python": platform.python_version(), "platform": platform.platform(),
                    "processor": platform.processor()},
        "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "results": rows,
    }
    Path(args.out).write_text(json.dumps(report, indent=2) + "\n")
    print(f"{'benchmark':58} {'value':>12} {'unit':8} {'budget':>10}")
    for row in rows:
        budget = row.get("budget")
        mark = ""
        if budget is not None:
            ok = row["value"] <= budget if row.get("better", "lower") == "lower" else row["value"] >= budget
            mark = "ok" if ok else "OVER"
        budget_text = "" if budget is None else f"{budget:g}"
        print(f"{row['name']:58} {row['value']:12.4g} {row['unit']:8} {budget_text:>10} {mark}")
    print(f"report: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
