"""Unit-test fixtures: a migrated SQLite database and a gateway on it (no queue consumer)."""

import pytest

from services.platform.migrate import upgrade
from services.platform.settings import Settings


@pytest.fixture
def settings(tmp_path) -> Settings:
    # a database of the test's own: never the DEMISURV_DATABASE_URL of the environment (the
    # compose stack's test container points it at the stack's shared PostgreSQL)
    s = Settings(data_dir=tmp_path / "var", database_url=None, broker_url="filesystem://",
                 max_sweep_points=1000, auth=False)
    upgrade(s.sqlalchemy_url)
    return s


@pytest.fixture
def client(settings):
    from fastapi.testclient import TestClient

    from api.main import create_app

    with TestClient(create_app(settings)) as test_client:
        yield test_client
