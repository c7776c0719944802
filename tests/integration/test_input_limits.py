"""Hostile and merely large input at the real gateway (uvicorn on PostgreSQL): refused with a
4xx problem document, cheaply, never a 500; and a 500 leaves the connection usable."""

from __future__ import annotations

import http.client
import json
import threading
import time
from pathlib import Path

import httpx
import pytest

from tests.integration.conftest import free_port, wait_until

SURVIVABILITY = {"structure": {"shape": "cube", "side_m": 2.0},
                 "components": [{"id": "tank", "shape": "sphere", "radius_m": 0.3,
                                 "material": "Ti-6Al-4V", "thickness_mm": 1.5}],
                 "orbit": {"altitude_km": 800, "inclination_deg": 98}, "mission_years": 5}


def post_text(client: httpx.Client, path: str, text: str) -> httpx.Response:
    return client.post(path, content=text.encode("utf-8", "surrogatepass"),
                       headers={"content-type": "application/json"})


def rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS")


@pytest.mark.parametrize("text", ['"a\\u0000b"', '"\\ud800"'])
def test_nul_and_lone_surrogates_are_422_on_postgresql(stack, text):
    with stack.client() as c:
        response = post_text(c, "/v1/survivability-analyses",
                             json.dumps(SURVIVABILITY).replace('"tank"', text))
        assert response.status_code == 422, response.text
        assert response.json()["errors"][0]["field"] == "components[0].id"


def test_a_nul_in_a_job_id_is_a_404_on_postgresql(stack):
    with stack.client() as c:
        for path in ["/v1/sweeps/%00", "/v1/reentry-analyses/%00", "/v1/optimisations/x%00/front",
                     "/v1/studies/%00"]:
            assert c.get(path).status_code == 404, path


def test_nan_in_a_survivability_float_is_422_on_postgresql(stack):
    with stack.client() as c:
        text = json.dumps(SURVIVABILITY).replace('"thickness_mm": 1.5', '"thickness_mm": NaN')
        response = post_text(c, "/v1/survivability-analyses", text)
        assert response.status_code == 422
        assert "finite number" in response.json()["errors"][0]["message"]


def test_a_49_mb_body_is_refused_without_growing_the_gateway(stack):
    pid = stack.processes["api"].popen.pid
    before = rss_kb(pid)
    body = b'{"spacecraft_mass_kg": [' + b"1," * (49 << 19) + b"1]}"

    def chunks():  # without Content-Length: counted as it streams
        for start in range(0, len(body), 1 << 16):
            yield body[start:start + (1 << 16)]

    with stack.client() as c:
        for content in (body, chunks()):
            try:
                response = c.post("/v1/sweeps", content=content,
                                  headers={"content-type": "application/json"})
                assert response.status_code == 413
            except httpx.TransportError:
                pass  # the gateway answered 413 and closed before the client finished sending
    grown_mb = (rss_kb(pid) - before) / 1024
    print(f"\ngateway RSS growth after two 49 MB bodies: {grown_mb:.1f} MB")
    assert grown_mb < 50


def spheres(count: int) -> list[dict]:
    return [{"shape": "sphere", "radius_m": 0.004, "material": "Al-6061-T6", "thickness_mm": 1,
             "position_m": [-0.45 + 0.02 * (i % 45), -0.45 + 0.02 * (i // 45 % 45),
                            -0.4 + 0.02 * (i // 2025)]} for i in range(count)]


def test_two_thousand_components_are_refused_at_once(stack):
    body = json.dumps({"structure": {"shape": "cube", "side_m": 1.0}, "components": spheres(2000),
                       "orbit": {"altitude_km": 800, "inclination_deg": 98}, "mission_years": 5})
    with stack.client() as c:
        times = []
        for _ in range(7):
            start = time.perf_counter()
            response = post_text(c, "/v1/survivability-analyses", body)
            times.append(time.perf_counter() - start)
            assert response.status_code == 422
        assert "at most 1000 items" in response.json()["errors"][0]["message"]
        at_limit = json.loads(body)
        at_limit["components"] = spheres(100)
        start = time.perf_counter()
        assert c.post("/v1/survivability-analyses", json=at_limit).status_code == 202
        accepted_s = time.perf_counter() - start
    median = sorted(times)[len(times) // 2]
    print(f"\n2000 components refused in {median * 1e3:.1f} ms (median of 7); "
          f"100 accepted in {accepted_s * 1e3:.1f} ms")
    assert median < 1.0  # 12.5 s of gateway CPU before the limit and the sort and sweep


@pytest.fixture
def gateway_with_a_failing_route(tmp_path):
    """uvicorn serving the app, plus a route that raises (no route of the app should)."""
    import uvicorn

    from api.main import create_app
    from services.platform.migrate import upgrade
    from services.platform.settings import Settings

    settings = Settings(data_dir=tmp_path, database_url=None, broker_url="filesystem://")
    upgrade(settings.sqlalchemy_url)
    app = create_app(settings)

    @app.get("/test/boom", include_in_schema=False)
    def boom():
        raise RuntimeError("a bug")

    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="critical"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    wait_until(lambda: server.started, 30, "uvicorn started")
    yield port
    server.should_exit = True
    thread.join(10)


def test_a_500_is_a_problem_document_and_the_connection_stays_open(gateway_with_a_failing_route):
    connection = http.client.HTTPConnection("127.0.0.1", gateway_with_a_failing_route, timeout=10)
    connection.request("GET", "/test/boom")
    response = connection.getresponse()
    body = json.loads(response.read())
    assert response.status == 500
    assert response.getheader("content-type").startswith("application/problem+json")
    assert body["status"] == 500 and "a bug" not in json.dumps(body)
    connection.request("GET", "/healthz")  # the same connection
    assert connection.getresponse().status == 200
    connection.close()
