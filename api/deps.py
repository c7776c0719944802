"""Request dependencies: settings, a database session, the Celery client."""

from __future__ import annotations

from typing import Annotated, Iterator

from celery import Celery
from fastapi import Depends, Request
from sqlalchemy.orm import Session

from services.platform.db import session_scope
from services.platform.settings import Settings


# Dependencies that do no I/O are ``async def``: FastAPI runs a plain ``def`` dependency in the
# thread pool, a hop that costs more than the dependency itself.
async def get_settings_dep(request: Request) -> Settings:
    return request.app.state.settings


SettingsDep = Annotated[Settings, Depends(get_settings_dep)]


def get_db(settings: SettingsDep) -> Iterator[Session]:
    with session_scope(settings) as session:
        yield session


SessionDep = Annotated[Session, Depends(get_db)]


async def get_celery(request: Request) -> Celery:
    return request.app.state.celery


CeleryDep = Annotated[Celery, Depends(get_celery)]
