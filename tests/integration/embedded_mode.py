"""`demisurv run` started for a test: its own data folder, a free port, no DEMISURV_ settings of
the caller's (the embedded defaults: SQLite and the filesystem broker)."""

from __future__ import annotations

import os
from pathlib import Path

from tests.integration.conftest import DEMISURV, Process, free_port, spawn, wait_until


def start_embedded(workdir: Path, **settings: str) -> tuple[Process, str]:
    """Start it in ``workdir`` with these DEMISURV_ settings; (process, base URL) once up."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("DEMISURV_")}
    env["DEMISURV_DATA_DIR"] = str(workdir / "var")
    env |= {f"DEMISURV_{name.upper()}": value for name, value in settings.items()}
    port = free_port()
    process = spawn("embedded", [DEMISURV, "run", "--port", str(port)], env, workdir,
                    cwd=workdir)
    try:
        wait_until(lambda: "is running at" in process.text(), 120, "embedded mode up", [process])
    except BaseException:
        process.stop()
        raise
    return process, f"http://127.0.0.1:{port}"


def processes_in(directory: Path) -> list[int]:
    """PIDs of live processes whose working directory is ``directory``."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if Path(os.readlink(entry / "cwd")) == directory:
                    pids.append(int(entry.name))
            except OSError:
                pass
    return pids


def worker_pid(directory: Path) -> int | None:
    """The embedded worker's PID (the Celery process started in ``directory``)."""
    for pid in processes_in(directory):
        try:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"celery" in argv and b"worker" in argv:
            return pid
    return None
