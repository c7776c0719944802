"""Gateway throughput: POST /v1/sweeps (authenticate, validate, check the key's quota, insert
the job, enqueue) on one core, with authentication on."""

from __future__ import annotations

import asyncio
import json
import os
import subprocess
import time

from benchmarks.stack import DEMISURV, backing_services, gateway

SWEEP = {"spacecraft_mass_kg": [1000], "lifetime_years": [5], "altitude_km": [800]}
BUDGET = {"spacecraft_mass_kg": 2000, "cross_section_m2": 7.3, "altitude_km": 800,
          "inclination_deg": 98, "lifetime_years": 10}
REQUESTS, CONCURRENCY = 2000, 32


async def _connection(host: str, port: int, request: bytes, expect: bytes, count: int) -> int:
    """One keep-alive HTTP/1.1 connection sending ``count`` requests; returns failures.

    A raw-socket client: httpx costs more CPU per request than the gateway does, so it would
    measure itself rather than the server.
    """
    reader, writer = await asyncio.open_connection(host, port)
    failures = 0
    for _ in range(count):
        writer.write(request)
        head = await reader.readuntil(b"\r\n\r\n")
        if not head.startswith(expect):
            failures += 1
        length = int(head.lower().split(b"content-length:")[1].split(b"\r\n")[0])
        await reader.readexactly(length)
    writer.close()
    return failures


async def _hammer(base: str, path: str, body: dict, expect: int, keys: list[str]) -> float:
    """Each connection is a client with a key of its own (keys[i])."""
    host, port = base.removeprefix("http://").split(":")
    payload = json.dumps(body).encode()

    def request(key: str) -> bytes:
        return (f"POST {path} HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n"
                f"Authorization: Bearer {key}\r\n"
                f"Content-Length: {len(payload)}\r\n\r\n").encode() + payload

    status = f"HTTP/1.1 {expect}".encode()
    await _connection(host, int(port), request(keys[0]), status, 50)  # warm-up
    started = time.perf_counter()
    failures = await asyncio.gather(*(
        _connection(host, int(port), request(keys[i]), status, REQUESTS // CONCURRENCY)
        for i in range(CONCURRENCY)))
    elapsed = time.perf_counter() - started
    if sum(failures):
        raise RuntimeError(f"{sum(failures)} of {REQUESTS} requests to {path} failed")
    return (REQUESTS // CONCURRENCY) * CONCURRENCY / elapsed


def run() -> list[dict]:
    if hasattr(os, "sched_setaffinity") and os.cpu_count() > 1:
        os.sched_setaffinity(0, {1})  # the client on core 1, the gateway pinned to core 0
    with backing_services() as (env, backing):
        # authentication on, the default queue quota (each client queues fewer than its 200),
        # and every job sent to the broker (no client's running share is full: the path that
        # costs most)
        env |= {"DEMISURV_AUTH": "true", "DEMISURV_QUOTA_RUNNING_JOBS": "100000"}
        with gateway(env) as base:
            keys = [subprocess.run([DEMISURV, "keys", "create", f"bench-{i}"], env=env,
                                   check=True, capture_output=True, text=True).stdout.strip()
                    for i in range(CONCURRENCY)]
            enqueue = asyncio.run(_hammer(base, "/v1/sweeps", SWEEP, 202, keys))
            inline = asyncio.run(_hammer(base, "/v1/mission-budgets", BUDGET, 200, keys))
    notes = (f"{REQUESTS} requests from {CONCURRENCY} concurrent clients, each with an API key "
             f"of its own, one uvicorn process pinned to one core, {backing}, authentication "
             "and quotas on; the clients run on the other core")
    return [
        {"name": "gateway: POST /v1/sweeps (enqueue) throughput", "value": enqueue,
         "unit": "req/s", "budget": 300, "better": "higher", "notes": notes},
        {"name": "gateway: POST /v1/mission-budgets (inline) throughput", "value": inline,
         "unit": "req/s", "better": "higher", "notes": notes},
    ]
