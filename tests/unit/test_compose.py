"""The deployment files checked structurally: docker-compose.yml, the Dockerfile, .dockerignore,
and the deploy commands of the documentation (docs/howto/deploy.md) against the smoke test that
runs them (`make test-compose` runs the stack itself where a Docker engine is installed)."""

import fnmatch
import re
from pathlib import Path

import pytest
import yaml

from services.platform.settings import QUEUES

ROOT = Path(__file__).resolve().parents[2]
COMPOSE = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
SERVICES = COMPOSE["services"]
APP_SERVICES = ["api", "worker-demise", "worker-survivability", "worker-orchestrator"]
DOCKERFILE = (ROOT / "Dockerfile").read_text()


def stage(name: str) -> str:
    """The Dockerfile's text from ``FROM ... AS name`` to the next ``FROM``."""
    match = re.search(rf"^FROM \S+ AS {name}\n(.*?)(?=^FROM |\Z)", DOCKERFILE, re.M | re.S)
    assert match, f"no stage {name}"
    return match.group(1)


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


@pytest.mark.parametrize("name", ["migrate", *APP_SERVICES, "tests"])
def test_app_services_run_on_a_read_only_root_filesystem_writing_to_tmpfs_only(name):
    service = SERVICES[name]
    assert service["read_only"] is True
    assert service["tmpfs"] == ["/tmp"]
    assert service["environment"]["DEMISURV_DATA_DIR"].startswith("/tmp/")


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
        assert SERVICES[name]["command"][SERVICES[name]["command"].index("--name") + 1] == queue


@pytest.mark.parametrize("queue", QUEUES)
def test_a_worker_is_healthy_when_it_answers_by_its_name_that_it_consumes_its_queue(queue):
    kind, check = SERVICES[f"worker-{queue}"]["healthcheck"]["test"]
    assert kind == "CMD-SHELL"
    assert f"inspect active_queues -d {queue}@$$HOSTNAME" in check
    # celery's JSON reply lists the consumed queues; the check passes on this queue only
    assert check.endswith(f"""| grep -q '"name": "{queue}"'""")


def test_only_the_gateway_is_published_and_on_port_8000_of_the_hosts_loopback():
    published = {name: service["ports"] for name, service in SERVICES.items() if "ports" in service}
    assert list(published) == ["api"] and len(published["api"]) == 1
    # ${DEMISURV_PUBLISH_HOST:-127.0.0.1}:8000:8000, as compose interpolates it by default
    host, ports = re.fullmatch(r"\$\{DEMISURV_PUBLISH_HOST:-([^}]+)\}:(.+)",
                               published["api"][0]).groups()
    assert (host, ports) == ("127.0.0.1", "8000:8000")


def test_inside_its_container_the_gateway_listens_on_every_interface():
    # the published port reaches the container's interface, not its loopback
    command = SERVICES["api"]["command"]
    assert command[command.index("--host") + 1] == "0.0.0.0"


def test_gateway_serves_the_app_and_checks_readiness():
    api = SERVICES["api"]
    assert api["command"][:2] == ["demisurv", "api"]
    assert "/readyz" in " ".join(api["healthcheck"]["test"])


def test_tests_service_runs_the_same_suite_and_only_on_request():
    tests = SERVICES["tests"]
    assert tests["profiles"] == ["test"]
    assert tests["command"][:4] == ["python", "-m", "pytest", "tests"]
    assert tests["environment"]["DEMISURV_TEST_POSTGRES_URL"].startswith("postgresql+psycopg://")
    assert "@postgres:5432/" in tests["environment"]["DEMISURV_TEST_POSTGRES_URL"]
    assert tests["environment"]["DEMISURV_TEST_REDIS_URL"].startswith("redis://redis:6379/")


def test_dockerfile_builds_in_a_stage_the_runtime_only_copies_from():
    assert "FROM python:3.11-slim AS build" in DOCKERFILE
    assert "FROM python:3.11-slim AS runtime" in DOCKERFILE and "FROM runtime AS test" in DOCKERFILE
    build = stage("build")
    assert "-c requirements.lock" in build
    for package in ("models", "services", "workers", "api"):
        assert f"COPY {package} ./{package}" in build
    runtime = stage("runtime")
    assert "COPY --from=build /opt/demisurv /opt/demisurv" in runtime
    assert not re.search(r"pip|apt-get|gcc", runtime), "the runtime stage installs nothing"


def test_runtime_runs_as_a_non_root_user():
    users = re.findall(r"^USER (\S+)", stage("runtime"), re.M)
    assert users and users[-1] not in ("root", "0")
    assert re.findall(r"^USER (\S+)", stage("test"), re.M)[-1] == users[-1]


def test_the_numba_cache_is_built_at_image_build_time_and_read_from_a_writable_copy():
    build, runtime = stage("build"), stage("runtime")
    assert "NUMBA_CACHE_DIR=/opt/demisurv/cache/numba" in build
    assert "demisurv evaluate" in build  # the warm-up runs the models
    cache_dir = re.search(r"DEMISURV_CACHE_DIR=(\S+)", runtime).group(1)
    assert re.search(rf"NUMBA_CACHE_DIR={re.escape(cache_dir)}/", runtime)
    assert cache_dir.startswith("/tmp/")  # the compose services' tmpfs
    assert 'ENTRYPOINT ["/opt/demisurv/entrypoint.sh"]' in runtime
    entrypoint = (ROOT / "docker" / "entrypoint.sh").read_text()
    assert "cp -R /opt/demisurv/cache/." in entrypoint and 'exec "$@"' in entrypoint


def test_the_test_image_has_redis_server_and_the_whole_tree():
    test = stage("test")
    assert "redis-server" in test
    assert "COPY . ./" in test


@pytest.mark.parametrize("path", ["models", "services", "workers", "api", "tests", "examples",
                                  "docs", "validation", "openapi", "pyproject.toml",
                                  "requirements.lock", "README.md", "Dockerfile",
                                  "docker-compose.yml", ".dockerignore", "docker", "deploy"])
def test_dockerignore_keeps_what_the_images_and_the_suite_read(path):
    patterns = [line.strip() for line in (ROOT / ".dockerignore").read_text().splitlines()
                if line.strip() and not line.startswith("#")]
    assert (ROOT / path).exists()
    assert not any(fnmatch.fnmatch(path, p.removeprefix("**/")) for p in patterns)


def deploy_commands() -> list[str]:
    """The first command block of the deploy page (docs/howto/deploy.md)."""
    page = (ROOT / "docs" / "howto" / "deploy.md").read_text()
    block = re.search(r"^```\n(.*?)^```", page, re.M | re.S).group(1)
    return block.splitlines()


def test_the_documented_deploy_commands_are_run_word_for_word_by_the_smoke_test():
    smoke = (ROOT / "tests" / "compose" / "smoke.sh").read_text().splitlines()
    commands = deploy_commands()
    assert commands[:2] == ["make compose-build", "make compose-up"]
    assert commands[-1] == "make compose-down"
    position = 0
    for line in commands:
        assert line in smoke[position:], f"deploy page line not in smoke.sh (in order): {line}"
        position = smoke.index(line, position) + 1


def test_make_test_compose_runs_the_suite_in_the_stack_then_the_smoke_test():
    makefile = (ROOT / "Makefile").read_text()
    recipe = makefile.split("\ntest-compose:", 1)[1].split("\n\n", 1)[0]
    assert "--profile test run --rm -T tests" in recipe
    assert recipe.index("run --rm -T tests") < recipe.index("tests/compose/smoke.sh")
