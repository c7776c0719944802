"""Database engine and sessions (SQLAlchemy 2). PostgreSQL in production, SQLite embedded."""

from __future__ import annotations

import os
import threading
from contextlib import contextmanager
from typing import Iterator

import orjson
from sqlalchemy import create_engine, event, text
from sqlalchemy.engine import Engine
from sqlalchemy.orm import Session

from services.platform.settings import Settings


def _dumps(value) -> str:
    return orjson.dumps(value, option=orjson.OPT_SERIALIZE_NUMPY).decode()


_engines: dict[tuple, Engine] = {}
_lock = threading.Lock()


def make_engine(url: str, pool_size: int, redoable: bool = False) -> Engine:
    if url.startswith("sqlite"):
        engine = create_engine(url, connect_args={"timeout": 30, "check_same_thread": False})

        @event.listens_for(engine, "connect")
        def _sqlite_pragmas(dbapi_connection, _record):  # gateway and worker share the file
            cursor = dbapi_connection.cursor()
            cursor.execute("PRAGMA journal_mode=WAL")
            cursor.execute("PRAGMA busy_timeout=30000")
            cursor.execute("PRAGMA foreign_keys=ON")
            cursor.close()

        return engine
    # The pool holds as many connections as the gateway's thread pool runs requests: with fewer,
    # overflow connections are opened and closed per request, which costs ~5 ms each.
    if redoable:
        # See session_scope(redoable=True): commits that return before their WAL record is on
        # disk, and no ping per checkout (a connection the server dropped fails its task, which
        # is retried on a fresh one): two of a generation's dozen round trips each. orjson
        # writes and reads a generation's 27 kB of genes and RNG state in 0.2 ms (json: 2 ms);
        # what it writes is checked finite where it is made (optimiser, evaluate_chunk), as
        # orjson would write NaN as null.
        return create_engine(url, pool_size=pool_size, max_overflow=pool_size,
                             connect_args={"options": "-c synchronous_commit=off"},
                             json_serializer=_dumps, json_deserializer=orjson.loads)
    return create_engine(url, pool_pre_ping=True, pool_size=pool_size, max_overflow=pool_size)


def get_engine(settings: Settings, redoable: bool = False) -> Engine:
    """One engine per process, URL, pool size and kind; a forked worker child makes its own
    (pid in the key)."""
    url, pool_size = settings.sqlalchemy_url, settings.database_pool_size
    key = (os.getpid(), url, pool_size, redoable)
    engine = _engines.get(key)
    if engine is None:
        with _lock:  # the gateway's threads race for the first engine
            engine = _engines.get(key) or _engines.setdefault(
                key, make_engine(url, pool_size, redoable))
    return engine


def get_autocommit_engine(settings: Settings) -> Engine:
    """The same pool, each statement its own transaction (one round trip for one INSERT)."""
    key = (os.getpid(), settings.sqlalchemy_url, settings.database_pool_size, "autocommit")
    engine = _engines.get(key)
    if engine is None:
        engine = _engines.setdefault(
            key, get_engine(settings).execution_options(isolation_level="AUTOCOMMIT"))
    return engine


@contextmanager
def session_scope(settings: Settings, redoable: bool = False) -> Iterator[Session]:
    """A session that commits on success and rolls back on error.

    ``redoable=True`` is for work whose loss the caller recovers from by doing it again (the
    optimisation's steps and evaluation tasks: the reconciler re-sends whatever is missing).
    On PostgreSQL its COMMIT returns before the WAL record reaches the disk
    (``synchronous_commit = off``): a database crash may lose the last fraction of a second of
    such commits, never corrupt them."""
    session = Session(get_engine(settings, redoable), expire_on_commit=False)
    try:
        yield session
        session.commit()
    except BaseException:
        session.rollback()
        raise
    finally:
        session.close()


def ping(settings: Settings) -> None:
    with get_engine(settings).connect() as connection:
        connection.execute(text("SELECT 1"))
