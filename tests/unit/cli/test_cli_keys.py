"""`demisurv keys create NAME [--admin]` prints the new key alone on stdout; `revoke` and
`list`; `demisurv api` with authentication off binds loopback addresses only."""

import subprocess
import sys
from pathlib import Path

import pytest

from services.platform.db import session_scope
from services.platform.keys import principal_of

DEMISURV = str(Path(sys.executable).with_name("demisurv"))


@pytest.fixture
def env(settings, tmp_path):
    return {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path),
            "DEMISURV_DATABASE_URL": settings.sqlalchemy_url,
            "DEMISURV_DATA_DIR": str(settings.data_dir)}


def keys(env, *args):
    return subprocess.run([DEMISURV, "keys", *args], env=env, capture_output=True, text=True,
                          timeout=60)


def test_create_prints_the_key_alone_on_stdout_and_it_authenticates(env, settings):
    out = keys(env, "create", "alice")
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("\n") == 1 and out.stdout.startswith("dsv_")
    token = out.stdout.strip()
    admin = keys(env, "create", "ops", "--admin").stdout.strip()
    with session_scope(settings) as session:
        assert principal_of(session, token).name == "alice"
        assert not principal_of(session, token).admin
        assert principal_of(session, admin).admin


def test_revoke_stops_a_key_and_list_shows_it_without_the_key(env, settings):
    token = keys(env, "create", "alice").stdout.strip()
    assert keys(env, "revoke", "alice").returncode == 0
    assert keys(env, "revoke", "alice").returncode == 1  # no active key of that name
    with session_scope(settings) as session:
        assert principal_of(session, token) is None
    listed = keys(env, "list").stdout
    assert "alice" in listed and token[:12] in listed and token not in listed
    assert "revoked" in listed


def test_a_taken_or_bad_name_exits_2(env):
    assert keys(env, "create", "alice").returncode == 0
    assert keys(env, "create", "alice").returncode == 2
    assert keys(env, "create", "a/b").returncode == 2


def test_from_env_stores_the_operators_key_once(env, settings):
    token = "dsv_" + "Q" * 43
    env = env | {"DEMISURV_ADMIN_KEY": token}
    for _ in range(2):
        out = keys(env, "create", "admin", "--admin", "--from-env", "DEMISURV_ADMIN_KEY")
        assert out.returncode == 0 and out.stdout == "", out.stderr
    with session_scope(settings) as session:
        assert principal_of(session, token).admin


def test_the_open_gateway_refuses_to_bind_a_network_address(env):
    out = subprocess.run([DEMISURV, "api", "--host", "0.0.0.0", "--port", "1"], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "DEMISURV_AUTH" in out.stderr
