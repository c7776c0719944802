"""The gateway: ``uvicorn --factory api.main:create_app``."""

from __future__ import annotations

from fastapi import FastAPI

from api import openapi_document, problems
from api.request_rules import RequestRules
from api.routes import (budgets, campaigns, casualty, health, materials, optimisations,
                        reentry, studies, survivability, sweeps)
from services.platform.queue import make_celery
from services.platform.settings import Settings, get_settings

DESCRIPTION = (
    "Spacecraft design-for-demise and design-for-survivability. Work that runs models is "
    "queued: POSTs answer 202 with a Location; send `Prefer: wait=N` to wait up to N seconds "
    "for the result. Errors are RFC 9457 problem documents naming the field and the rule."
)


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()
    app = FastAPI(title="demisurv", version="0.1.0", description=DESCRIPTION,
                  generate_unique_id_function=openapi_document.operation_id)
    app.state.settings = settings
    app.state.celery = make_celery(app.state.settings)  # a client: sends tasks by name
    problems.install(app)
    app.add_middleware(RequestRules, max_body_bytes=settings.max_body_bytes)
    for module in (health, materials, budgets, sweeps, reentry, casualty, campaigns,
                   survivability, optimisations, studies):
        app.include_router(module.router)
    openapi_document.install(app)
    app.add_middleware(problems.ErrorsAsProblems)  # added last: outermost of our middleware
    return app
