"""Gateway throughput: POST /v1/sweeps (authenticate, validate, check the key's quota, insert
the job, enqueue) on one core, with authentication on."""

from __future__ import annotations

import asyncio
import json
import os
import statistics
import subprocess
import time

import httpx

from benchmarks.stack import DEMISURV, GATEWAY_PIDS, backing_services, cpu_seconds, gateway
from services.platform.settings import Settings

SWEEP = {"spacecraft_mass_kg": [1000], "lifetime_years": [5], "altitude_km": [800]}
BUDGET = {"spacecraft_mass_kg": 2000, "cross_section_m2": 7.3, "altitude_km": 800,
          "inclination_deg": 98, "lifetime_years": 10}
REQUESTS, CONCURRENCY = 2000, 32
WAITERS = 300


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


async def _post_latency_ms(host: str, port: int, key: str, count: int = 200) -> float:
    """Median latency of ``count`` sequential POST /v1/sweeps on one keep-alive connection."""
    payload = json.dumps(SWEEP).encode()
    request = (f"POST /v1/sweeps HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json"
               f"\r\nAuthorization: Bearer {key}"
               f"\r\nContent-Length: {len(payload)}\r\n\r\n").encode() + payload
    reader, writer = await asyncio.open_connection(host, port)
    times = []
    for _ in range(count):
        started = time.perf_counter()
        writer.write(request)
        head = await reader.readuntil(b"\r\n\r\n")
        length = int(head.lower().split(b"content-length:")[1].split(b"\r\n")[0])
        await reader.readexactly(length)
        times.append(time.perf_counter() - started)
    writer.close()
    return statistics.median(times) * 1e3


async def _latency_under_waiters(base: str, database_url: str, waiters: int, key: str
                                 ) -> tuple[float, float, float, float]:
    """An unrelated POST's median latency alone, then with ``waiters`` requests holding
    ``Prefer: wait=60`` on jobs that do not finish (no worker runs); then the seconds until
    every waiter has its answer once the jobs are finished all at once."""
    from sqlalchemy import create_engine, text

    host, port = base.removeprefix("http://").split(":")
    alone = await _post_latency_ms(host, int(port), key)
    async with httpx.AsyncClient(base_url=base, timeout=60,
                                 headers={"Authorization": f"Bearer {key}"}) as client:
        ids = [(await client.post("/v1/sweeps", json=SWEEP)).json()["id"] for _ in range(waiters)]
    held = []
    for job_id in ids:
        reader, writer = await asyncio.open_connection(host, int(port))
        writer.write(f"GET /v1/sweeps/{job_id} HTTP/1.1\r\nHost: {host}\r\n"
                     f"Authorization: Bearer {key}\r\nPrefer: wait=60\r\n\r\n".encode())
        held.append((reader, writer))
    await asyncio.sleep(3)  # every waiter admitted and asleep
    pid = GATEWAY_PIDS[base]
    cpu, started = cpu_seconds(pid), time.perf_counter()
    await asyncio.sleep(5)
    idle_cpu = (cpu_seconds(pid) - cpu) / (time.perf_counter() - started)
    loaded = await _post_latency_ms(host, int(port), key)
    engine = create_engine(database_url)
    started = time.perf_counter()
    with engine.begin() as connection:  # as the workers would finish them, all at once
        connection.execute(text("UPDATE jobs SET status = 'cancelled' WHERE status = 'queued'"))
    engine.dispose()
    heads = await asyncio.gather(*(reader.readuntil(b"\r\n\r\n") for reader, _ in held))
    woken = time.perf_counter() - started
    if not all(head.startswith(b"HTTP/1.1 200") for head in heads):
        raise RuntimeError("a waiter was not answered 200")
    for _, writer in held:
        writer.close()
    return alone, loaded, woken, idle_cpu


def run() -> list[dict]:
    if hasattr(os, "sched_setaffinity") and os.cpu_count() > 1:
        os.sched_setaffinity(0, {1})  # the client on core 1, the gateway pinned to core 0
    with backing_services() as (env, backing):
        # authentication on, and every job sent to the broker (no client's running share or
        # queue is full: the path that costs most); each client queues about 60 jobs
        env |= {"DEMISURV_AUTH": "true", "DEMISURV_QUOTA_RUNNING_JOBS": "100000",
                "DEMISURV_QUOTA_QUEUED_JOBS": "100000"}
        with gateway(env) as base:
            keys = [subprocess.run([DEMISURV, "keys", "create", f"bench-{i}"], env=env,
                                   check=True, capture_output=True, text=True).stdout.strip()
                    for i in range(CONCURRENCY)]
            enqueue = asyncio.run(_hammer(base, "/v1/sweeps", SWEEP, 202, keys))
            inline = asyncio.run(_hammer(base, "/v1/mission-budgets", BUDGET, 200, keys))
            database_url = Settings(data_dir=env["DEMISURV_DATA_DIR"],
                                    database_url=env.get("DEMISURV_DATABASE_URL")).sqlalchemy_url
            alone, loaded, woken, idle_cpu = asyncio.run(
                _latency_under_waiters(base, database_url, WAITERS, keys[0]))
    notes = (f"{REQUESTS} requests from {CONCURRENCY} concurrent clients, each with an API key "
             f"of its own, one uvicorn process pinned to one core, {backing}, authentication "
             "and quotas on; the clients run on the other core")
    return [
        {"name": "gateway: POST /v1/sweeps (enqueue) throughput", "value": enqueue,
         "unit": "req/s", "budget": 300, "better": "higher", "notes": notes},
        {"name": "gateway: POST /v1/mission-budgets (inline) throughput", "value": inline,
         "unit": "req/s", "better": "higher", "notes": notes},
        {"name": "gateway: POST /v1/sweeps median latency, alone", "value": alone, "unit": "ms",
         "better": "lower", "notes": f"one connection, sequential; {backing}"},
        {"name": f"gateway: the same with {WAITERS} requests waiting (Prefer: wait=60)",
         "value": loaded, "unit": "ms", "better": "lower",
         "notes": "the waiters sleep until their job's NOTIFY (PostgreSQL) instead of polling"},
        {"name": f"gateway: its CPU while {WAITERS} requests wait and nothing else runs",
         "value": idle_cpu * 100, "unit": "% of a core", "better": "lower",
         "notes": "a polling waiter reads its job every 20-250 ms; a notified one sleeps"},
        {"name": f"gateway: {WAITERS} waiters answered after their jobs finish at once",
         "value": woken, "unit": "s", "better": "lower", "notes": backing},
    ]
