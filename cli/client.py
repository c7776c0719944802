"""The HTTP client of a running service: submit a job, follow it until it ends."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable

from cli.io import BadInput

FINAL = ("completed", "failed", "cancelled")


def connect(api: str, timeout: float):
    """An HTTP client of the service, sending the API key of DEMISURV_API_KEY if set."""
    import httpx

    key = os.environ.get("DEMISURV_API_KEY")
    return httpx.Client(base_url=api, timeout=timeout,
                        headers={"Authorization": f"Bearer {key}"} if key else None)


def submit(client, api: str, path: str, document) -> str:
    """POST a job to the service; its Location (a 422 becomes the gateway's messages, exit 2)."""
    response = client.post(path, json=document)
    if response.status_code == 422:
        raise BadInput([f"{e['field']}: {e['message']}" for e in response.json()["errors"]])
    response.raise_for_status()
    location = response.headers["location"]
    print(f"submitted {api}{location}", file=sys.stderr)
    return location


def follow(client, location: str, wait_s: int, pause_s: float,
           on_state: Callable[[dict], None]) -> dict:
    """GET the job (long-polling ``Prefer: wait``) until it ends; ``on_state`` sees each state.
    Returns the last one."""
    while True:
        job = client.get(location, headers={"Prefer": f"wait={wait_s}"}).json()
        on_state(job)
        if job["status"] in FINAL:
            return job
        time.sleep(pause_s)
