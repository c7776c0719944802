"""API keys: stored as their SHA-256 only, looked up by it, revoked by name."""

import hashlib

import pytest
from sqlalchemy import select

from services.platform.db import session_scope
from services.platform.keys import (KeyNameTaken, create_key, list_keys, principal_of,
                                    revoke_key, token_hash)
from services.platform.orm import ApiKey


def test_a_key_is_256_random_bits_with_a_recognisable_prefix(settings):
    with session_scope(settings) as session:
        first, second = create_key(session, "alice"), create_key(session, "bob")
    assert first.startswith("dsv_") and len(first) == 4 + 43  # token_urlsafe(32)
    assert first != second


def test_only_the_sha256_of_a_key_and_its_first_characters_are_stored(settings):
    with session_scope(settings) as session:
        token = create_key(session, "alice")
        row = session.scalars(select(ApiKey)).one()
    assert row.token_hash == hashlib.sha256(token.encode()).hexdigest() == token_hash(token)
    assert row.prefix == token[:12]
    stored = " ".join(str(v) for v in (row.id, row.name, row.prefix, row.token_hash))
    assert token not in stored


def test_a_key_is_found_by_its_token_with_its_role(settings):
    with session_scope(settings) as session:
        user, admin = create_key(session, "alice"), create_key(session, "ops", admin=True)
        assert principal_of(session, user).name == "alice"
        assert principal_of(session, user).scope == principal_of(session, user).key_id
        assert principal_of(session, admin).admin and principal_of(session, admin).scope is None
        assert principal_of(session, user + "x") is None


def test_a_revoked_key_is_not_found_and_its_name_can_be_given_again(settings):
    with session_scope(settings) as session:
        old = create_key(session, "alice")
        assert revoke_key(session, "alice")
        assert principal_of(session, old) is None
        new = create_key(session, "alice")
        assert principal_of(session, new).name == "alice"
        assert not revoke_key(session, "nobody")
        assert [k.name for k in list_keys(session)] == ["alice", "alice"]


def test_two_active_keys_cannot_share_a_name(settings):
    with session_scope(settings) as session:
        create_key(session, "alice")
        with pytest.raises(KeyNameTaken):
            create_key(session, "alice")


@pytest.mark.parametrize("name", ["", "-x", "a/b", "a b", "x" * 65])
def test_a_key_name_is_from_a_safe_set(settings, name):
    with session_scope(settings) as session, pytest.raises(ValueError):
        create_key(session, name)


def test_a_given_key_is_stored_once_and_a_malformed_one_refused(settings):
    token = "dsv_" + "A" * 43
    with session_scope(settings) as session:
        assert create_key(session, "admin", admin=True, token=token) is True
        assert create_key(session, "admin", admin=True, token=token) is False  # idempotent
        assert principal_of(session, token).admin
        with pytest.raises(ValueError):
            create_key(session, "other", token="short")
