"""Embedded mode end to end: `demisurv run` (what `make run` starts) on SQLite and the
filesystem broker, driven over HTTP, then stopped with Ctrl-C (SIGINT)."""

import os
import signal
from pathlib import Path

import httpx
import pytest

from tests.integration.conftest import DEMISURV, free_port, spawn, wait_until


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


@pytest.fixture
def embedded(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith("DEMISURV_")}
    env["DEMISURV_DATA_DIR"] = str(tmp_path / "var")
    port = free_port()
    process = spawn("embedded", [DEMISURV, "run", "--port", str(port)], env, tmp_path, cwd=tmp_path)
    try:
        wait_until(lambda: "is running at" in process.text(), 120, "embedded mode up", [process])
        yield process, f"http://127.0.0.1:{port}", tmp_path
    finally:
        process.stop(signal.SIGKILL)


def test_embedded_mode_serves_budgets_and_runs_sweeps_then_stops_cleanly_on_ctrl_c(embedded):
    process, base, workdir = embedded
    assert f"is running at {base}" in process.text()
    with httpx.Client(base_url=base, timeout=60) as c:
        wait_until(lambda: c.get("/readyz").status_code == 200, 60, "a consumer on every queue",
                   [process])
        assert c.get("/readyz").json()["checks"] == {
            "database": "ok", "broker": "ok",
            "queues": {"demise": "ok", "survivability": "ok", "orchestrator": "ok"}}
        assert c.get("/docs").status_code == 200  # documented: on in embedded mode
        budget = c.post("/v1/mission-budgets", json={
            "spacecraft_mass_kg": 2000, "cross_section_m2": 7.3, "altitude_km": 800,
            "inclination_deg": 98, "lifetime_years": 10}).json()
        assert budget["delta_v_m_s"]["total"] > 0
        response = c.post("/v1/sweeps", headers={"Prefer": "wait=30"}, json={
            "spacecraft_mass_kg": [500, 1000], "lifetime_years": [3, 10], "altitude_km": [800]})
        assert response.status_code == 200, response.text
        assert response.json()["status"] == "completed"
        assert response.json()["result"]["count"] == 4
    assert (workdir / "var" / "demisurv.db").exists()
    assert any((workdir / "var" / "broker").iterdir())
    assert len(processes_in(workdir)) >= 3  # run, gateway, worker (and its pool child)

    os.kill(process.popen.pid, signal.SIGINT)
    assert process.popen.wait(30) == 0
    assert "demisurv stopped" in process.text()
    wait_until(lambda: not processes_in(workdir), 10, "children gone")
    with pytest.raises(httpx.ConnectError):
        httpx.get(f"{base}/healthz", timeout=2)
