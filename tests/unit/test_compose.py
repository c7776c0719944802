"""docker-compose.yml checked structurally (no Docker engine runs on the development machines)."""

from pathlib import Path

import pytest
import yaml

from services.platform.settings import QUEUES

ROOT = Path(__file__).resolve().parents[2]
COMPOSE = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
SERVICES = COMPOSE["services"]
APP_SERVICES = ["api", "worker-demise", "worker-survivability", "worker-orchestrator"]


def test_the_stack_has_postgres_redis_the_gateway_and_one_worker_per_queue():
    assert set(SERVICES) >= {"postgres", "redis", *APP_SERVICES}


@pytest.mark.parametrize("name", ["postgres", "redis", *APP_SERVICES])
def test_every_long_running_service_has_a_healthcheck(name):
    check = SERVICES[name]["healthcheck"]["test"]
    assert check[0] in ("CMD", "CMD-SHELL") and len(check) > 1


@pytest.mark.parametrize("name", APP_SERVICES)
def test_app_services_wait_for_healthy_database_and_broker_and_migrations(name):
    deps = SERVICES[name]["depends_on"]
    assert deps["postgres"]["condition"] == "service_healthy"
    assert deps["redis"]["condition"] == "service_healthy"
    assert deps["migrate"]["condition"] == "service_completed_successfully"


@pytest.mark.parametrize("name", ["migrate", *APP_SERVICES, "tests"])
def test_app_services_use_the_one_image_and_point_at_the_stack(name):
    service = SERVICES[name]
    target = "test" if name == "tests" else "runtime"
    assert service["build"] == {"context": ".", "target": target}
    assert service["image"] == ("demisurv:test" if name == "tests" else "demisurv:latest")
    env = service["environment"]
    assert "@postgres:5432/" in env["DEMISURV_DATABASE_URL"]
    assert env["DEMISURV_DATABASE_URL"].startswith("postgresql+psycopg://")
    assert env["DEMISURV_BROKER_URL"].startswith("redis://redis:6379/")


def test_each_queue_has_exactly_one_worker_service_consuming_it():
    consumers = {}
    for name, service in SERVICES.items():
        command = service.get("command", [])
        if command[:2] == ["demisurv", "worker"]:
            queues = command[command.index("--queues") + 1].split(",")
            for queue in queues:
                consumers.setdefault(queue, []).append(name)
    assert set(consumers) == set(QUEUES)
    assert all(len(names) == 1 for names in consumers.values())
    for queue, (name,) in consumers.items():
        assert name == f"worker-{queue}"
        assert f"-d {queue}@$$HOSTNAME" in SERVICES[name]["healthcheck"]["test"][1]


def test_gateway_serves_the_app_and_checks_readiness():
    api = SERVICES["api"]
    assert api["command"][:2] == ["demisurv", "api"]
    assert "8000:8000" in api["ports"]
    assert "/readyz" in " ".join(api["healthcheck"]["test"])


def test_tests_service_runs_the_same_suite_and_only_on_request():
    tests = SERVICES["tests"]
    assert tests["profiles"] == ["test"]
    assert tests["command"][:4] == ["python", "-m", "pytest", "tests"]
    assert tests["environment"]["DEMISURV_TEST_POSTGRES_URL"].startswith("postgresql+psycopg://")
    assert tests["environment"]["DEMISURV_TEST_REDIS_URL"].startswith("redis://redis:6379/")


def test_dockerfile_installs_the_locked_dependencies_and_copies_every_package():
    dockerfile = (ROOT / "Dockerfile").read_text()
    assert "FROM python:3.11-slim AS runtime" in dockerfile and "FROM runtime AS test" in dockerfile
    assert "redis-server" in dockerfile.split("FROM runtime AS test")[1]
    for package in ("models", "services", "workers", "api", "tests"):
        assert f"COPY {package} ./{package}" in dockerfile
    assert "-c requirements.lock" in dockerfile
    assert "NUMBA_CACHE_DIR" in dockerfile
