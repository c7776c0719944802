"""``Idempotency-Key``: a client that lost the answer to a POST sends it again with the same
key and gets the job the first one created, not a second job.

A key is scoped to the API key that sent it. The request is remembered by the SHA-256 of its
path and its validated body (the JSON the job stores, so the order of fields and the spelling
of numbers do not matter); the same key with another request is refused (422), never
silently answered with a job for something else. The row is written in the transaction that
creates the job: two requests racing with one key create one job.
"""

from __future__ import annotations

import hashlib

import orjson
from collections.abc import Callable
from typing import TypeVar

from sqlalchemy import Connection, delete, insert, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from services.platform.errors import InputError
from services.platform.orm import IdempotencyKey, utcnow

_keys = IdempotencyKey.__table__


class IdempotencyKeyReused(ValueError):
    """The key was sent before with another request."""


def request_hash(path: str, body: dict) -> str:
    return hashlib.sha256(orjson.dumps({"path": path, "body": body},
                                       option=orjson.OPT_SORT_KEYS)).hexdigest()


def reused(exc: IdempotencyKeyReused) -> InputError:
    """The 422 of a key sent again with another request, naming the header."""
    return InputError(str(exc), loc=("header", "Idempotency-Key"))


def created_by(connection: Connection | Session, owner: str, key: str, digest: str) -> str | None:
    """The id of the resource the key created for this request; None if it is new.
    Raises IdempotencyKeyReused when it was sent with another request."""
    row = connection.execute(select(_keys.c.request_hash, _keys.c.resource_id).where(
        _keys.c.owner == owner, _keys.c.key == key)).first()
    if row is None:
        return None
    if row.request_hash != digest:
        raise IdempotencyKeyReused(
            f"the Idempotency-Key {key!r} was sent before with another request (path or body); "
            "use a new key for a new request")
    return row.resource_id


def forget(connection: Connection | Session, owner: str, key: str) -> None:
    """Drop a key whose resource is gone (purged): the request may create a new one."""
    connection.execute(delete(_keys).where(_keys.c.owner == owner, _keys.c.key == key))


def remember(connection: Connection | Session, owner: str, key: str, digest: str, resource_id: str) -> None:
    """Inside the transaction that creates the resource (IntegrityError: another request with
    the key got there first)."""
    connection.execute(insert(_keys), {"owner": owner, "key": key, "request_hash": digest,
                                       "resource_id": resource_id, "created_at": utcnow()})


Made = TypeVar("Made")


def create_once(db: Connection | Session, owner: str, key: str | None, digest: str | None,
                find: Callable[[str], Made | None], create: Callable[[], tuple[Made, str]]
                ) -> tuple[Made, bool]:
    """The one idempotent create, of a job or a study: ``create()`` (returning what it made and
    its id) in ``db``'s transaction, committed with the key's row; with a key sent before for
    the same request, what it created instead (``find(id)``; gone, purged: created anew):
    (made, replayed). Two requests racing with one key: the loser answers the winner's."""
    try:
        if key:
            earlier = created_by(db, owner, key, digest)
            if earlier is not None:
                found = find(earlier)
                if found is not None:
                    db.rollback()
                    return found, True
                forget(db, owner, key)  # what it created was purged
        made, made_id = create()
        if key:
            remember(db, owner, key, digest, made_id)
        db.commit()
        return made, False
    except IntegrityError:
        if not key:
            raise
        db.rollback()  # another request with the key created it first
        try:
            return find(created_by(db, owner, key, digest)), True
        except IdempotencyKeyReused as exc:
            raise reused(exc) from None
    except IdempotencyKeyReused as exc:
        raise reused(exc) from None
