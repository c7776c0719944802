from __future__ import annotations

from typing import Literal

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from pydantic import BaseModel
from starlette.concurrency import run_in_threadpool

from api.deps import SettingsDep
from services.platform.db import ping as ping_database
from services.platform.queue import ping_broker

router = APIRouter(tags=["health"])


class Health(BaseModel):
    status: Literal["ok"]


@router.get("/healthz", summary="Liveness: the gateway process answers")
def healthz() -> Health:
    return Health(status="ok")


@router.get("/readyz", summary="Readiness: the database and the broker answer",
            responses={503: {"description": "a dependency is down"}})
async def readyz(settings: SettingsDep):
    checks = {}
    for name, check in (("database", lambda: ping_database(settings)),
                        ("broker", lambda: ping_broker(settings))):
        try:
            await run_in_threadpool(check)
            checks[name] = "ok"
        except Exception as exc:  # report any failure as not ready, with its reason
            checks[name] = f"error: {type(exc).__name__}: {exc}"
    ready = all(v == "ok" for v in checks.values())
    return JSONResponse({"status": "ready" if ready else "not ready", "checks": checks},
                        status_code=200 if ready else 503)
