"""The Helm chart (deploy/helm/demisurv) rendered by Helm's own template engine and checked
without a cluster: every manifest of the default and the production values against the
Kubernetes schemas (kubernetes-validate, strict), KEDA's objects against the fields of KEDA's
reference (tests/unit/data/keda-v1alpha1.schema.json), the refusals of values.schema.json and
of the templates, and the pods against the compose stack (docker-compose.yml): the same image,
commands, environment, probes, user and read-only root filesystem.

The renderer is helm-python-sdk: Helm v4's Go SDK built as a C library (libhelm_c) and called
through ctypes, so `helm template` and `helm lint` run here as Helm runs them, with no helm
binary and no network (the package registries we reach have no helm binary).
"""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path

import helm_python
import jsonschema
import kubernetes_validate
import pytest
import yaml

from services.platform.settings import QUEUES, Settings

ROOT = Path(__file__).resolve().parents[2]
CHART = ROOT / "deploy" / "helm" / "demisurv"
VALUES = yaml.safe_load((CHART / "values.yaml").read_text())
PRODUCTION = yaml.safe_load((CHART / "values-production.yaml").read_text())
COMPOSE = yaml.safe_load((ROOT / "docker-compose.yml").read_text())["services"]
KEDA_SCHEMA = json.loads((ROOT / "tests" / "unit" / "data" / "keda-v1alpha1.schema.json").read_text())
RELEASE, NAMESPACE = "demo", "science"
#: the Kubernetes versions every manifest is validated against: the oldest this chart's APIs
#: (policy/v1, autoscaling/v2) are all served by, and the newest kubernetes-validate knows
KUBERNETES_VERSIONS = ("1.25.0", kubernetes_validate.latest_version())
WORKER_QUEUES = ("demise", "survivability")  # the autoscaled ones; QUEUES adds orchestrator

#: What each values file renders, (kind, name) in the order of the templates.
DEFAULT_MANIFESTS = [
    ("PodDisruptionBudget", "demo-demisurv-gateway"),
    ("PodDisruptionBudget", "demo-demisurv-worker-demise"),
    ("PodDisruptionBudget", "demo-demisurv-worker-survivability"),
    ("PodDisruptionBudget", "demo-demisurv-worker-orchestrator"),
    ("Service", "demo-demisurv-gateway"),
    ("Deployment", "demo-demisurv-gateway"),
    ("Deployment", "demo-demisurv-worker-demise"),
    ("Deployment", "demo-demisurv-worker-survivability"),
    ("Deployment", "demo-demisurv-worker-orchestrator"),
    ("Job", "demo-demisurv-migrate"),
]
PRODUCTION_MANIFESTS = DEFAULT_MANIFESTS + [
    ("ScaledObject", "demo-demisurv-worker-demise"),
    ("ScaledObject", "demo-demisurv-worker-survivability"),
    ("TriggerAuthentication", "demo-demisurv-redis"),
]


@pytest.fixture(scope="module")
def chart():
    with helm_python.Chart.load(CHART) as loaded:
        yield loaded


def render(chart, values=None) -> list[dict]:
    """The manifests `helm template demo deploy/helm/demisurv -n science [-f values]` prints."""
    rendered = chart.render(values, name=RELEASE, namespace=NAMESPACE, is_install=True)
    return [doc for path in sorted(rendered) if not path.endswith("NOTES.txt")
            for doc in yaml.safe_load_all(rendered[path]) if doc]


def kinds(manifests) -> list[tuple[str, str]]:
    order = ["PodDisruptionBudget", "Service", "Deployment", "Job", "HorizontalPodAutoscaler",
             "ScaledObject", "TriggerAuthentication"]  # Helm's install order, then the CRDs
    return sorted(((m["kind"], m["metadata"]["name"]) for m in manifests),
                  key=lambda km: (order.index(km[0]), DEFAULT_MANIFESTS.index(km)
                                  if km in DEFAULT_MANIFESTS else 0, km[1]))


def one(manifests, kind, name) -> dict:
    found = [m for m in manifests if m["kind"] == kind and m["metadata"]["name"] == name]
    assert len(found) == 1, f"{kind}/{name}: {len(found)} rendered"
    return found[0]


def container(manifests, kind, name) -> dict:
    (only,) = one(manifests, kind, name)["spec"]["template"]["spec"]["containers"]
    return only


def env_of(c: dict) -> dict:
    return {e["name"]: e.get("value", e.get("valueFrom")) for e in c["env"]}


def refused(chart, values, *expected: str) -> str:
    with pytest.raises((helm_python.HelmValuesError, helm_python.HelmRenderError)) as caught:
        chart.render(values, name=RELEASE, namespace=NAMESPACE)
    message = str(caught.value)
    for part in expected:
        assert part in message, message
    return message


@pytest.fixture(scope="module")
def default(chart):
    return render(chart)


@pytest.fixture(scope="module")
def production(chart):
    return render(chart, PRODUCTION)


# --- what renders, and that Kubernetes would take it ---------------------------------------

def test_the_default_values_render_the_gateway_the_three_workers_the_budgets_and_the_migration(default):
    assert kinds(default) == DEFAULT_MANIFESTS


def test_the_production_values_add_a_keda_scaler_per_model_queue_and_its_redis_password(production):
    assert kinds(production) == PRODUCTION_MANIFESTS


@pytest.mark.parametrize("version", KUBERNETES_VERSIONS)
@pytest.mark.parametrize("values", ["default", "production"])
def test_every_manifest_validates_against_the_kubernetes_schemas(request, values, version):
    manifests = request.getfixturevalue(values)
    builtin = [m for m in manifests if not m["apiVersion"].startswith("keda.sh/")]
    assert builtin
    for manifest in builtin:
        try:
            kubernetes_validate.validate(manifest, version, strict=True)
        except kubernetes_validate.ValidationError as exc:
            pytest.fail(f"{manifest['kind']}/{manifest['metadata']['name']} (Kubernetes {version}): {exc}")


@pytest.mark.parametrize("values", ["default", "production"])
def test_keda_objects_have_only_the_fields_of_kedas_reference(request, values):
    for manifest in request.getfixturevalue(values):
        if manifest["apiVersion"].startswith("keda.sh/"):
            schema = {**KEDA_SCHEMA, "$ref": f"#/definitions/{manifest['kind']}"}
            jsonschema.Draft7Validator(schema).validate(manifest)


def test_the_keda_schema_refuses_what_the_api_server_would_not_take(production):
    """The vendored schema is not a rubber stamp: a number where KEDA's CRD wants a string, a
    misspelt scaler parameter, a missing list name all fail it."""
    scaled = one(production, "ScaledObject", "demo-demisurv-worker-demise")
    schema = {**KEDA_SCHEMA, "$ref": "#/definitions/ScaledObject"}
    validator = jsonschema.Draft7Validator(schema)
    for change in ({"listLength": 4}, {"listLenght": "4"}, {"listName": None}):
        broken = json.loads(json.dumps(scaled))
        metadata = broken["spec"]["triggers"][0]["metadata"]
        for key, value in change.items():
            if value is None:
                metadata.pop(key)
            else:
                metadata[key] = value
        assert not validator.is_valid(broken), change


def test_kubernetes_validate_refuses_a_broken_manifest(default):
    """The strict validation sees a field that is not Kubernetes' and a wrong type."""
    deployment = json.loads(json.dumps(one(default, "Deployment", "demo-demisurv-gateway")))
    deployment["spec"]["template"]["spec"]["containers"][0]["livenessprobe"] = {}
    with pytest.raises(kubernetes_validate.ValidationError):
        kubernetes_validate.validate(deployment, KUBERNETES_VERSIONS[0], strict=True)
    service = json.loads(json.dumps(one(default, "Service", "demo-demisurv-gateway")))
    service["spec"]["ports"][0]["port"] = "8000"
    with pytest.raises(kubernetes_validate.ValidationError):
        kubernetes_validate.validate(service, KUBERNETES_VERSIONS[0], strict=True)


@pytest.mark.parametrize("values", [None, PRODUCTION], ids=["default", "production"])
def test_helm_lint_finds_nothing_but_the_dependencies_helm_dependency_build_fetches(values):
    report = helm_python.lint(CHART, values, strict=True)
    serious = [m["error"] for m in report["messages"] if m["severity"] >= 2]
    assert serious == ["chart directory is missing these dependencies: postgresql,redis"], report


# --- the pods against the compose stack ------------------------------------------------------

def compose_command(service: str) -> list[str]:
    """A compose service's command as the container gets it (compose turns $$ into $)."""
    return [part.replace("$$", "$") for part in COMPOSE[service]["command"]]


def seconds(duration: str) -> int:
    return int(duration.removesuffix("s"))


@pytest.fixture(scope="module")
def compose_env() -> dict:
    return {key: str(value) for key, value in COMPOSE["api"]["environment"].items()}


@pytest.mark.parametrize("values", ["default", "production"])
def test_every_demisurv_container_has_the_compose_environment(request, values, compose_env):
    manifests = request.getfixturevalue(values)
    for kind, name in DEFAULT_MANIFESTS:
        if kind not in ("Deployment", "Job"):
            continue
        env = env_of(container(manifests, kind, name))
        for key, value in compose_env.items():
            assert key in env, f"{name}: no {key}"
            if key in ("DEMISURV_DATABASE_URL", "DEMISURV_BROKER_URL"):
                continue  # the cluster's own, from a Secret (below)
            assert env[key] == value, f"{name}: {key}={env[key]!r}, compose {value!r}"


def test_with_your_own_database_the_urls_come_from_the_secret(production):
    env = env_of(container(production, "Deployment", "demo-demisurv-gateway"))
    assert env["DEMISURV_DATABASE_URL"] == {"secretKeyRef": {"name": "demisurv-secrets", "key": "database-url"}}
    assert env["DEMISURV_BROKER_URL"] == {"secretKeyRef": {"name": "demisurv-secrets", "key": "broker-url"}}


def test_with_the_bundled_charts_the_urls_name_their_services_and_passwords(default):
    gateway = container(default, "Deployment", "demo-demisurv-gateway")
    names = [e["name"] for e in gateway["env"]]
    env = env_of(gateway)
    # Kubernetes expands $(VAR) only from a variable defined before it
    assert names.index("DB_PASSWORD") < names.index("DEMISURV_DATABASE_URL")
    assert names.index("BROKER_PASSWORD") < names.index("DEMISURV_BROKER_URL")
    assert env["DB_PASSWORD"] == {"secretKeyRef": {"name": "demo-postgresql", "key": "password"}}
    assert env["DEMISURV_DATABASE_URL"] == ("postgresql+psycopg://demisurv:$(DB_PASSWORD)"
                                            "@demo-postgresql:5432/demisurv")
    assert env["BROKER_PASSWORD"] == {"secretKeyRef": {"name": "demo-redis", "key": "redis-password"}}
    assert env["DEMISURV_BROKER_URL"] == "redis://:$(BROKER_PASSWORD)@demo-redis-master:6379/0"


def test_the_image_is_the_compose_stacks(default):
    for kind, name in DEFAULT_MANIFESTS:
        if kind in ("Deployment", "Job"):
            assert container(default, kind, name)["image"] == COMPOSE["api"]["image"]


@pytest.mark.parametrize("queue", QUEUES)
def test_each_worker_runs_the_compose_command_as_args_under_the_images_entrypoint(default, queue):
    worker = container(default, "Deployment", f"demo-demisurv-worker-{queue}")
    assert "command" not in worker  # the entrypoint copies the kernel cache to /tmp first
    assert worker["args"] == compose_command(f"worker-{queue}")


def test_the_gateway_and_the_migration_run_the_compose_commands(default):
    assert container(default, "Deployment", "demo-demisurv-gateway")["args"] == compose_command("api")
    migrate = container(default, "Job", "demo-demisurv-migrate")
    assert "command" not in migrate
    assert migrate["args"] == compose_command("migrate")
    assert env_of(migrate)["DEMISURV_ADMIN_KEY"]["secretKeyRef"]["optional"] is True


@pytest.mark.parametrize("queue", QUEUES)
def test_each_workers_probes_are_the_compose_healthcheck(default, queue):
    worker = container(default, "Deployment", f"demo-demisurv-worker-{queue}")
    check = COMPOSE[f"worker-{queue}"]["healthcheck"]
    assert check["test"][0] == "CMD-SHELL"
    command = ["sh", "-c", check["test"][1].replace("$$", "$")]
    ready, live = worker["readinessProbe"], worker["livenessProbe"]
    assert ready["exec"]["command"] == command == live["exec"]["command"]
    assert ready["periodSeconds"] == seconds(check["interval"])
    assert ready["timeoutSeconds"] == seconds(check["timeout"]) == live["timeoutSeconds"]
    assert ready["failureThreshold"] == check["retries"]
    assert ready["initialDelaySeconds"] == seconds(check["start_period"])


def test_the_gateways_readiness_is_the_compose_healthcheck_and_liveness_healthz(default):
    gateway = container(default, "Deployment", "demo-demisurv-gateway")
    check = COMPOSE["api"]["healthcheck"]
    port = int(compose_command("api")[-1])
    assert re.search(rf"http://127\.0\.0\.1:{port}/readyz", check["test"][-1])
    assert gateway["readinessProbe"]["httpGet"] == {"path": "/readyz", "port": "http"}
    assert gateway["livenessProbe"]["httpGet"] == {"path": "/healthz", "port": "http"}
    assert gateway["ports"] == [{"name": "http", "containerPort": port, "protocol": "TCP"}]
    ready = gateway["readinessProbe"]
    assert ready["periodSeconds"] == seconds(check["interval"])
    assert ready["timeoutSeconds"] == seconds(check["timeout"])
    assert ready["failureThreshold"] == check["retries"]
    assert ready["initialDelaySeconds"] == seconds(check["start_period"])
    service = one(default, "Service", "demo-demisurv-gateway")
    assert service["spec"]["ports"][0]["port"] == port
    # a request held by `Prefer: wait` (up to max_wait_s) finishes before the pod is killed
    pod = one(default, "Deployment", "demo-demisurv-gateway")["spec"]["template"]["spec"]
    assert pod["terminationGracePeriodSeconds"] > Settings.model_fields["max_wait_s"].default


@pytest.mark.parametrize("values", ["default", "production"])
def test_every_pod_runs_as_compose_does_non_root_read_only_with_a_writable_tmp(request, values):
    assert COMPOSE["api"]["read_only"] is True and COMPOSE["api"]["tmpfs"] == ["/tmp"]
    for kind, name in DEFAULT_MANIFESTS:
        if kind not in ("Deployment", "Job"):
            continue
        pod = one(request.getfixturevalue(values), kind, name)["spec"]["template"]["spec"]
        assert pod["securityContext"]["runAsNonRoot"] is True
        assert pod["securityContext"]["runAsUser"] == 1000  # the image's demisurv (Dockerfile)
        assert pod["automountServiceAccountToken"] is False
        (c,) = pod["containers"]
        assert c["securityContext"]["readOnlyRootFilesystem"] is True
        assert c["securityContext"]["allowPrivilegeEscalation"] is False
        assert c["securityContext"]["capabilities"]["drop"] == ["ALL"]
        assert c["volumeMounts"] == [{"name": "tmp", "mountPath": "/tmp"}]
        assert pod["volumes"][0]["emptyDir"]["medium"] == "Memory"  # compose: tmpfs
        assert env_of(c)["DEMISURV_DATA_DIR"].startswith("/tmp/")


# --- limits: time, memory, the termination grace ---------------------------------------------

def test_the_charts_time_and_memory_defaults_are_the_settings_defaults():
    values = VALUES["config"]
    fields = Settings.model_fields
    for value, field in [("analysisTimeLimitS", "analysis_time_limit_s"),
                         ("evaluationTimeLimitS", "evaluation_time_limit_s"),
                         ("stepTimeLimitS", "step_time_limit_s"),
                         ("hardTimeLimitGraceS", "hard_time_limit_grace_s"),
                         ("workerMemoryLimitMb", "worker_memory_limit_mb"),
                         ("visibilityTimeoutS", "visibility_timeout_s"),
                         ("evaluationTasksPerQueue", "evaluation_tasks_per_queue")]:
        assert values[value] == fields[field].default, value


def longest_task_s(env: dict) -> float:
    """workers/limits.py: a task's hard limit is its soft limit plus the grace."""
    soft = max(float(env[f"DEMISURV_{kind}_TIME_LIMIT_S"]) for kind in ("ANALYSIS", "EVALUATION", "STEP"))
    return soft + float(env["DEMISURV_HARD_TIME_LIMIT_GRACE_S"])


@pytest.mark.parametrize("values", ["default", "production"])
@pytest.mark.parametrize("queue", QUEUES)
def test_a_workers_termination_grace_outlasts_its_longest_task(request, values, queue):
    pod = one(request.getfixturevalue(values), "Deployment",
              f"demo-demisurv-worker-{queue}")["spec"]["template"]["spec"]
    env = env_of(pod["containers"][0])
    longest = longest_task_s(env)
    assert longest == 630  # settings: analysis 600 s + the hard limit's 30 s
    assert pod["terminationGracePeriodSeconds"] > longest
    assert int(env["DEMISURV_VISIBILITY_TIMEOUT_S"]) > longest
    live = pod["containers"][0]["livenessProbe"]  # a busy solo worker does not answer its probe
    assert live["periodSeconds"] * (live["failureThreshold"] - 1) >= longest


def test_a_longer_time_limit_lengthens_the_grace_and_the_liveness_tolerance(chart):
    manifests = render(chart, {"config": {"analysisTimeLimitS": 1800}})
    pod = one(manifests, "Deployment", "demo-demisurv-worker-demise")["spec"]["template"]["spec"]
    assert pod["terminationGracePeriodSeconds"] == 1800 + 30 + 30
    assert pod["containers"][0]["livenessProbe"]["failureThreshold"] == math.ceil(1830 / 60) + 1


@pytest.mark.parametrize("values", ["default", "production"])
@pytest.mark.parametrize("queue", QUEUES)
def test_a_workers_memory_limit_holds_every_task_process_at_its_address_space_cap(request, values, queue):
    c = container(request.getfixturevalue(values), "Deployment", f"demo-demisurv-worker-{queue}")
    concurrency = int(c["args"][c["args"].index("--concurrency") + 1])
    processes = 1 if concurrency == 1 else concurrency + 1  # solo, or prefork's children and main
    cap_mb = int(env_of(c)["DEMISURV_WORKER_MEMORY_LIMIT_MB"])
    limit = c["resources"]["limits"]["memory"]
    assert limit.endswith("Mi")
    # and the probe's process and the memory-backed /tmp
    extra = VALUES["workerProbe"]["memoryMb"] + VALUES["tmpVolume"]["sizeLimitMb"]
    assert int(limit.removesuffix("Mi")) == processes * cap_mb + extra
    assert c["resources"]["limits"]["cpu"] == str(concurrency + 1)
    assert c["resources"]["requests"]["cpu"] in (str(concurrency), "500m")


def test_a_lower_address_space_cap_lowers_the_memory_limit(chart):
    c = container(render(chart, {"config": {"workerMemoryLimitMb": 1024}}), "Deployment",
                  "demo-demisurv-worker-survivability")
    extra = VALUES["workerProbe"]["memoryMb"] + VALUES["tmpVolume"]["sizeLimitMb"]
    assert c["resources"]["limits"]["memory"] == f"{3 * 1024 + extra}Mi"


# --- the migration, the secrets, the budgets -------------------------------------------------

def test_the_migration_runs_before_install_with_your_database_after_with_the_bundled_one(default, production):
    def hook(manifests):
        return one(manifests, "Job", "demo-demisurv-migrate")["metadata"]["annotations"]["helm.sh/hook"]
    assert hook(production) == "pre-install,pre-upgrade"
    assert hook(default) == "post-install,pre-upgrade"


def test_urls_given_as_values_go_into_a_secret_made_before_the_migration(chart):
    manifests = render(chart, {"postgresql": {"enabled": False}, "redis": {"enabled": False},
                               "secrets": {"databaseUrl": "postgresql+psycopg://u:p@db:5432/d",
                                           "brokerUrl": "redis://:p@broker:6379/0", "adminKey": "k" * 32}})
    secret = one(manifests, "Secret", "demo-demisurv-secrets")
    assert secret["stringData"] == {"database-url": "postgresql+psycopg://u:p@db:5432/d",
                                    "broker-url": "redis://:p@broker:6379/0", "admin-key": "k" * 32}
    annotations = secret["metadata"]["annotations"]
    job = one(manifests, "Job", "demo-demisurv-migrate")["metadata"]["annotations"]
    assert annotations["helm.sh/hook"] == job["helm.sh/hook"] == "pre-install,pre-upgrade"
    assert int(annotations["helm.sh/hook-weight"]) < int(job["helm.sh/hook-weight"])
    for manifest in manifests:
        kubernetes_validate.validate(manifest, KUBERNETES_VERSIONS[-1], strict=True)


@pytest.mark.parametrize("values", ["default", "production"])
def test_every_deployment_has_a_disruption_budget_selecting_its_pods(request, values):
    manifests = request.getfixturevalue(values)
    for deployment in (m for m in manifests if m["kind"] == "Deployment"):
        budget = one(manifests, "PodDisruptionBudget", deployment["metadata"]["name"])
        assert budget["spec"]["selector"] == deployment["spec"]["selector"]
        assert budget["spec"]["maxUnavailable"] == 1


def test_no_two_deployments_select_the_same_pods(production):
    selectors = [json.dumps(m["spec"]["selector"], sort_keys=True) for m in production if m["kind"] == "Deployment"]
    assert len(selectors) == len(set(selectors)) == 4


# --- autoscaling -----------------------------------------------------------------------------

@pytest.mark.parametrize("queue", WORKER_QUEUES)
def test_keda_scales_each_model_worker_on_its_own_queues_redis_list(production, queue):
    name = f"demo-demisurv-worker-{queue}"
    scaled = one(production, "ScaledObject", name)
    assert scaled["spec"]["scaleTargetRef"] == {"name": name}
    deployment = one(production, "Deployment", name)
    assert "replicas" not in deployment["spec"]  # KEDA's HPA owns it; an upgrade would reset it
    (trigger,) = scaled["spec"]["triggers"]
    assert trigger["type"] == "redis"
    wanted = PRODUCTION["workers"][queue]["autoscaling"]["keda"]
    assert trigger["metadata"] == {"address": "redis.internal:6379", "listName": queue,
                                   "listLength": str(wanted["listLength"]), "databaseIndex": "0",
                                   "enableTLS": "false"}
    assert scaled["spec"]["minReplicaCount"] == wanted["minReplicaCount"] >= 1
    assert scaled["spec"]["maxReplicaCount"] == wanted["maxReplicaCount"]
    auth = one(production, "TriggerAuthentication", trigger["authenticationRef"]["name"])
    assert auth["spec"]["secretTargetRef"] == [{"parameter": "password", "name": "demisurv-redis-password",
                                                "key": "password"}]
    assert not [m for m in production if m["kind"] == "HorizontalPodAutoscaler"]


def test_the_list_keda_reads_is_the_one_celery_queues_on():
    """Celery's Redis transport keeps a queue's waiting messages in a list named after the queue
    (no priority steps, no key prefix here): the name the ScaledObject reads."""
    from services.platform.queue import celery_config

    config = celery_config(Settings(broker_url="redis://127.0.0.1:6379/0"))
    assert [q.name for q in config["task_queues"]] == list(QUEUES)
    options = config["broker_transport_options"]
    assert not {"priority_steps", "global_keyprefix", "sep"} & set(options), options


def test_with_the_bundled_redis_keda_reads_its_master_and_its_password_secret(chart):
    manifests = render(chart, {"workers": {"demise": {"autoscaling": {"keda": {"enabled": True}}}}})
    (trigger,) = one(manifests, "ScaledObject", "demo-demisurv-worker-demise")["spec"]["triggers"]
    assert trigger["metadata"]["address"] == "demo-redis-master.science.svc:6379"
    auth = one(manifests, "TriggerAuthentication", trigger["authenticationRef"]["name"])
    assert auth["spec"]["secretTargetRef"] == [{"parameter": "password", "name": "demo-redis",
                                                "key": "redis-password"}]
    assert not [m for m in manifests if m["kind"] == "ScaledObject"
                and m["metadata"]["name"] != "demo-demisurv-worker-demise"]


def test_a_cpu_autoscaler_instead_renders_an_hpa_and_no_scaled_object(chart):
    manifests = render(chart, {"workers": {"survivability": {"autoscaling": {"hpa": {"enabled": True}}}}})
    hpa = one(manifests, "HorizontalPodAutoscaler", "demo-demisurv-worker-survivability")
    assert hpa["spec"]["scaleTargetRef"]["name"] == "demo-demisurv-worker-survivability"
    assert hpa["spec"]["metrics"][0]["resource"]["target"]["averageUtilization"] == 80
    assert not [m for m in manifests if m["kind"] == "ScaledObject"]
    kubernetes_validate.validate(hpa, KUBERNETES_VERSIONS[0], strict=True)


BOTH = {"workers": {"demise": {"autoscaling": {"keda": {"enabled": True}, "hpa": {"enabled": True}}}}}


def test_keda_and_a_cpu_hpa_on_one_deployment_are_refused_by_the_schema(chart):
    refused(chart, BOTH, "/workers/demise/autoscaling", "'not' failed")


def test_keda_and_a_cpu_hpa_on_one_deployment_are_refused_by_the_templates_too(tmp_path):
    """helm install --skip-schema-validation still meets the template's refusal."""
    copy = tmp_path / "demisurv"
    shutil.copytree(CHART, copy)
    (copy / "values.schema.json").unlink()
    with helm_python.Chart.load(copy) as unchecked:
        refused(unchecked, BOTH, "workers.demise.autoscaling: keda and hpa are both enabled")


# --- values refused ---------------------------------------------------------------------------

def test_the_values_schema_is_a_draft_7_schema_closed_at_every_level_of_the_charts_own_values():
    schema = json.loads((CHART / "values.schema.json").read_text())
    jsonschema.Draft7Validator.check_schema(schema)
    open_objects, closed = [], []

    def walk(node, path):
        if isinstance(node, dict):
            if node.get("type") == "object" and "properties" in node and path.split(".")[1:2] not in (
                    ["postgresql"], ["redis"], ["podSecurityContext"], ["securityContext"]):
                (closed if node.get("additionalProperties") is False else open_objects).append(path)
            for key, value in node.items():
                walk(value, f"{path}.{key}" if key not in ("properties", "definitions") else path)
    walk(schema, "$")
    # the subcharts' values are theirs; the security contexts take any of Kubernetes' fields
    assert open_objects == [], open_objects
    assert len(closed) > 20  # the walk reaches them (image, config, gateway, each worker, ...)


@pytest.mark.parametrize(("values", "expected"), [
    ({"workers": {"demise": {"autoscaling": {"keda": {"minReplicaCount": 0}}}}},
     "/workers/demise/autoscaling/keda/minReplicaCount"),
    ({"workers": {"demise": {"autoscaling": {"keda": {"activationListLength": 2}}}}}, "activationListLength"),
    ({"workers": {"orchestrator": {"autoscaling": {}}}}, "autoscaling"),
    ({"config": {"env": {"DEMISURV_AUTH": "false"}}}, "DEMISURV_AUTH"),
    ({"config": {"env": {"PATH": "/x"}}}, "PATH"),
    ({"config": {"dataDir": "/home/demisurv"}}, "/config/dataDir"),
    ({"workers": {"demise": {"concurrency": 0}}}, "/workers/demise/concurrency"),
    ({"securityContext": {"readOnlyRootFilesystem": False, "allowPrivilegeEscalation": False}},
     "/securityContext/readOnlyRootFilesystem"),
    ({"secrets": {"brokerUrl": "amqp://x"}}, "/secrets/brokerUrl"),
    ({"bogus": 1}, "bogus"),
], ids=["scale-to-zero", "activation", "orchestrator-autoscaling", "owned-env", "foreign-env",
        "data-dir", "concurrency", "writable-root", "broker-url", "unknown"])
def test_the_schema_refuses(chart, values, expected):
    refused(chart, values, expected)


@pytest.mark.parametrize(("values", "expected"), [
    ({"config": {"visibilityTimeoutS": 630}}, "config.visibilityTimeoutS (630) must exceed the longest task (630 s"),
    ({"secrets": {"existingSecret": "mine"}}, "set postgresql.enabled and redis.enabled to false"),
    ({"postgresql": {"enabled": False}}, "no database: set secrets.databaseUrl"),
    ({"redis": {"enabled": False}}, "no broker: set secrets.brokerUrl"),
    ({"secrets": {"databaseUrl": "postgresql://u@db/d"}}, "set postgresql.enabled to false to use it"),
    ({"secrets": {"existingSecret": "mine", "adminKey": "k"}, "postgresql": {"enabled": False},
      "redis": {"enabled": False}}, "secrets.adminKey must be empty"),
    ({"redis": {"enabled": False}, "secrets": {"brokerUrl": "redis://r:6379/0"},
      "workers": {"survivability": {"autoscaling": {"keda": {"enabled": True}}}}},
     "workers.survivability.autoscaling.keda needs keda.redis.address"),
    ({"workers": {"demise": {"replicas": 3, "autoscaling": {"hpa": {"enabled": True}}}}},
     "workers.demise.replicas is not used with an autoscaler"),
    ({"keda": {"redis": {"address": "r.internal:6379"}}}, "keda.redis is for your own Redis"),
    ({"redis": {"enabled": False}, "secrets": {"brokerUrl": "redis://r:6379/0"},
      "keda": {"redis": {"address": "r.internal:6379"}}}, "keda.redis is read by the ScaledObjects only"),
    ({**PRODUCTION, "keda": {"redis": {**PRODUCTION["keda"]["redis"], "passwordSecret": {"name": "s", "key": ""}}}},
     "keda.redis.passwordSecret needs both name and key"),
], ids=["visibility-timeout", "existing-secret-with-bundled", "no-database", "no-broker",
        "url-with-bundled", "existing-secret-and-key", "keda-without-address", "replicas-with-autoscaler",
        "keda-redis-with-bundled", "keda-redis-without-keda", "half-a-password-secret"])
def test_the_templates_refuse(chart, values, expected):
    refused(chart, values, expected)


# --- the documentation's commands ------------------------------------------------------------

PAGE = (ROOT / "docs" / "howto" / "kubernetes.md").read_text()


def page_commands() -> list[str]:
    blocks = re.findall(r"^```\n(.*?)^```", PAGE, re.M | re.S)
    return [line.strip() for block in blocks for line in block.replace("\\\n", " ").splitlines()]


def test_the_pages_install_command_sets_only_values_the_chart_has_and_renders(chart):
    (install,) = [c for c in page_commands() if c.startswith("helm install demo ")]
    sets = dict(re.findall(r"--set ([\w.]+)=(\S+)", install))
    assert set(sets) == {"image.repository", "image.tag", "secrets.adminKey"}
    values: dict = {}
    for key, value in sets.items():
        *parents, leaf = key.split(".")
        node, defaults = values, VALUES
        for part in parents:
            node, defaults = node.setdefault(part, {}), defaults[part]
        assert leaf in defaults, key
        node[leaf] = "x" * 32 if value.startswith('"$(') else value
    manifests = render(chart, values)
    assert one(manifests, "Secret", "demo-demisurv-secrets")["stringData"] == {"admin-key": "x" * 32}


def test_the_pages_secrets_are_the_ones_the_production_values_name():
    creates = [c for c in page_commands() if c.startswith("kubectl -n science create secret generic")]
    secrets = {c.split()[6]: set(re.findall(r"--from-literal=([\w-]+)=", c)) for c in creates}
    keys = PRODUCTION["keda"]["redis"]["passwordSecret"]
    assert secrets == {PRODUCTION["secrets"]["existingSecret"]: set(VALUES["secrets"]["keys"].values()),
                       keys["name"]: {keys["key"]}}
    (install,) = [c for c in page_commands() if c.startswith("helm install demisurv ")]
    assert install.endswith("-f deploy/helm/demisurv/values-production.yaml")
