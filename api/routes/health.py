"""Liveness (/healthz: the process answers) and readiness (/readyz: the database, the broker and
a consumer on each queue). Readiness names each component's state, never an exception's text
(which would show the broker's or the database's address); the reason goes to the log."""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Literal

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse
from pydantic import BaseModel
from starlette.concurrency import run_in_threadpool

from services.platform.db import ping as ping_database
from services.platform.queue import consumed_queues, ping_broker
from services.platform.settings import QUEUES, Settings

router = APIRouter(tags=["health"])
log = logging.getLogger(__name__)


class Health(BaseModel):
    status: Literal["ok"]


@router.get("/healthz", summary="Liveness: the gateway process answers")
def healthz() -> Health:
    return Health(status="ok")


@router.get("/readyz", summary="Readiness: the database and the broker answer, and a worker "
                               "consumes each queue",
            responses={503: {"description": "a component is down or a queue has no consumer"}})
async def readyz(request: Request):
    readiness = request.app.state.readiness
    checks = await readiness.checks()
    ready = (checks["database"] == checks["broker"] == "ok"
             and all(state == "ok" for state in checks["queues"].values()))
    return JSONResponse({"status": "ready" if ready else "not ready", "checks": checks},
                        status_code=200 if ready else 503)


class Readiness:
    """The checks, run at most once per ``readiness_cache_s`` by one request at a time (a probe
    waits ``readiness_timeout_s`` for the workers' answers); the others reuse its answer."""

    def __init__(self, settings: Settings, celery):
        self.settings, self.celery = settings, celery
        self.lock = asyncio.Lock()
        self.answer: dict | None = None
        self.expires = 0.0

    async def checks(self) -> dict:
        async with self.lock:
            if self.answer is None or time.monotonic() >= self.expires:
                self.answer = await run_in_threadpool(self._probe)
                self.expires = time.monotonic() + self.settings.readiness_cache_s
            return self.answer

    def _probe(self) -> dict:
        database = self._state("database", lambda: ping_database(self.settings))
        broker = self._state("broker", lambda: ping_broker(self.settings))
        consumed: set[str] = set()
        if broker == "ok":
            try:
                consumed = consumed_queues(self.celery, self.settings.readiness_timeout_s)
            except Exception:  # noqa: BLE001 (reported as no consumer, the reason logged)
                log.warning("readiness: asking the workers for their queues failed",
                            exc_info=True)
        queues = {queue: "ok" if queue in consumed else
                  "no consumer" if broker == "ok" else "unknown" for queue in QUEUES}
        return {"database": database, "broker": broker, "queues": queues}

    @staticmethod
    def _state(name: str, check) -> str:
        try:
            check()
            return "ok"
        except Exception:  # noqa: BLE001 (any failure is "unavailable"; the log has why)
            log.warning("readiness: the %s is unavailable", name, exc_info=True)
            return "unavailable"
