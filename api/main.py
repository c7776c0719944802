"""The gateway: ``uvicorn --factory api.main:create_app``."""

from __future__ import annotations

from fastapi import Depends, FastAPI

from api import problems
from api.auth import KeyCache, authenticate
from api.routes import (budgets, campaigns, casualty, health, materials, optimisations,
                        reentry, studies, survivability, sweeps)
from services.platform.queue import make_celery
from services.platform.settings import Settings, get_settings

DESCRIPTION = (
    "Spacecraft design-for-demise and design-for-survivability. Work that runs models is "
    "queued: POSTs answer 202 with a Location; send `Prefer: wait=N` to wait up to N seconds "
    "for the result. Errors are RFC 9457 problem documents naming the field and the rule. "
    "With authentication on, every endpoint but /healthz and /readyz needs an API key: "
    "`Authorization: Bearer <key>`."
)


def create_app(settings: Settings | None = None) -> FastAPI:
    app = FastAPI(title="demisurv", version="0.1.0", description=DESCRIPTION)
    app.state.settings = settings or get_settings()
    app.state.celery = make_celery(app.state.settings)  # a client: sends tasks by name
    app.state.key_cache = KeyCache(app.state.settings.auth_cache_s)
    problems.install(app)
    app.include_router(health.router)  # open: liveness and readiness
    for module in (materials, budgets, sweeps, reentry, casualty, campaigns, survivability,
                   optimisations, studies):
        app.include_router(module.router, dependencies=[Depends(authenticate)],
                           responses={401: {"description": "no valid API key"}})
    return app
