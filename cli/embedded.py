"""Embedded mode (``demisurv run``, ``make run``): migrate SQLite, start the gateway and one worker, stop both.

The broker is kombu's filesystem transport (a folder under the data directory), so nothing
needs installing. Ctrl-C (SIGINT) or SIGTERM stops both children and waits for them.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request

from services.platform.migrate import upgrade
from services.platform.queue import worker_argv
from services.platform.settings import QUEUES, Settings

STOP_TIMEOUT_S = 15.0


def _wait_healthy(url: str, processes: list[subprocess.Popen], timeout_s: float = 60.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if any(p.poll() is not None for p in processes):
            return False
        try:
            with urllib.request.urlopen(f"{url}/healthz", timeout=1) as response:
                if response.status == 200:
                    return True
        except OSError:
            time.sleep(0.1)
    return False


def _stop(processes: list[subprocess.Popen]) -> None:
    for p in processes:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + STOP_TIMEOUT_S
    for p in processes:
        try:
            p.wait(max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def run_embedded(settings: Settings, host: str | None = None, port: int | None = None) -> int:
    host = host or settings.api_host
    port = port or settings.api_port
    upgrade(settings.sqlalchemy_url)
    # the interactive documentation is on where only this machine reaches the gateway
    env = {"DEMISURV_DOCS": "true"} | os.environ.copy()
    python = sys.executable
    # Each child in its own session: the shutdown order is ours, not the terminal's.
    worker = subprocess.Popen(
        [python, "-m", "celery", *worker_argv(",".join(QUEUES), settings.worker_concurrency,
                                              "WARNING", "embedded@%h", beat=True)],
        env=env, start_new_session=True)
    api = subprocess.Popen(
        [python, "-m", "uvicorn", "--factory", "api.main:create_app", "--host", host,
         "--port", str(port), "--log-level", "warning"], env=env, start_new_session=True)
    processes = [api, worker]
    stopping = False

    def on_signal(signum, _frame):
        nonlocal stopping
        stopping = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    url = f"http://{host}:{port}"
    try:
        if not _wait_healthy(url, processes):
            print("demisurv: the gateway or the worker failed to start", file=sys.stderr)
            return 1
        print(f"demisurv is running at {url} (database {settings.sqlalchemy_url}, "
              f"broker {settings.broker_url} in {settings.broker_folder}; "
              + ("API keys required" if settings.auth else
                 "authentication off: open, on this machine only")
              + "); Ctrl-C stops it", flush=True)
        while not stopping:
            if any(p.poll() is not None for p in processes):
                print("demisurv: a child process exited; stopping", file=sys.stderr)
                return 1
            time.sleep(0.2)
        return 0
    finally:
        _stop(processes)
        print("demisurv stopped", file=sys.stderr, flush=True)
