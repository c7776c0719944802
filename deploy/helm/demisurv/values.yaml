# demisurv's Helm chart: the defaults are the compose stack's (docker-compose.yml), with the
# bundled PostgreSQL and Redis (Bitnami's charts) in place of its postgres and redis services.
# values.schema.json checks every value (helm install refuses the rest); values-production.yaml
# is a production example (your own database and broker, autoscaling on the queues).

# The image built by `docker compose build` (Dockerfile, target runtime): the gateway and every
# worker. Push it to a registry your cluster pulls from and name it here; the compose stack's
# own name is the default (a cluster that has it loaded, e.g. kind or minikube).
image:
  repository: demisurv
  tag: latest
  pullPolicy: IfNotPresent
imagePullSecrets: []

nameOverride: ""
fullnameOverride: ""

# Settings of every process (each becomes a DEMISURV_ variable: services/platform/settings.py).
# The chart computes from the time and memory limits below (termination grace, memory limits,
# probes), so they are values of their own rather than entries of `env`.
config:
  # every endpoint but /healthz and /readyz needs an API key (DEMISURV_AUTH; on in compose)
  auth: true
  # DEMISURV_DATA_DIR: on the pod's /tmp volume, as compose puts it on its tmpfs
  dataDir: /tmp/demisurv
  # DEMISURV_VISIBILITY_TIMEOUT_S (compose: 7200): Redis redelivers a task not acknowledged
  # within it, so it must exceed the longest task (the chart refuses one that does not)
  visibilityTimeoutS: 7200
  # Task time limits (settings.py: analysis_time_limit_s 600, evaluation_time_limit_s 300,
  # step_time_limit_s 300, hard_time_limit_grace_s 30; workers/limits.py arms them). Every
  # queue runs analysis-limited tasks (services/job_kinds.py: re-entry and casualty analyses
  # on demise, survivability analyses on survivability, mission sweeps on orchestrator), so the
  # longest task any worker may be running is 600 + 30 = 630 s: its pod's
  # terminationGracePeriodSeconds is that plus shutdownGraceMarginS (660 s), so that Celery's
  # warm shutdown on SIGTERM lets the task finish before the kubelet kills the pod.
  analysisTimeLimitS: 600
  evaluationTimeLimitS: 300
  stepTimeLimitS: 300
  hardTimeLimitGraceS: 30
  # DEMISURV_WORKER_MEMORY_LIMIT_MB (settings.py: 4096): the address space (RLIMIT_AS) of each
  # process that runs tasks; a task beyond it fails its job with MemoryError. Each worker's
  # memory limit is its task processes times this, plus the probe's and the /tmp volume's, so
  # that the kernel's OOM killer never takes a worker before the task's own MemoryError.
  workerMemoryLimitMb: 4096
  # DEMISURV_EVALUATION_TASKS_PER_QUEUE (settings.py: 2): a generation's designs go to each
  # worker queue in this many tasks; about the worker processes per queue (replicas times
  # concurrency: with autoscaling, at the scale you expect to run at)
  evaluationTasksPerQueue: 2
  # Any other setting, by its variable's name (docs/howto/deploy.md lists them), e.g.
  # DEMISURV_RETENTION_DAYS: "30". The chart's own (above, and the URLs) are refused here.
  env: {}

# The pods' termination grace is the longest task (above: 630 s) plus this: Celery's warm
# shutdown finishes the running task, then acknowledges it and closes its connections.
shutdownGraceMarginS: 30

# Database and broker URLs and the admin API key, from a Secret. Either name a Secret of your
# own (existingSecret, with the keys below; the bundled postgresql and redis must be off), or
# give the values here and the chart makes the Secret. With the bundled charts the URLs are
# composed from their services and their own Secrets' passwords.
secrets:
  existingSecret: ""
  keys:
    databaseUrl: database-url
    brokerUrl: broker-url
    adminKey: admin-key
  # postgresql+psycopg://USER:PASSWORD@HOST:5432/DB (with postgresql.enabled false)
  databaseUrl: ""
  # redis://[:PASSWORD@]HOST:6379/0 (with redis.enabled false)
  brokerUrl: ""
  # stored by the migration Job as the admin key `admin` (compose: DEMISURV_ADMIN_KEY); empty:
  # none (create keys with `kubectl exec deploy/<release>-demisurv-gateway -- demisurv keys
  # create NAME --admin`)
  adminKey: ""

gateway:
  replicas: 1
  # a request with `Prefer: wait` is held up to DEMISURV_MAX_WAIT_S (settings.py: 60 s); on
  # SIGTERM the gateway stops accepting and finishes the requests it holds
  terminationGracePeriodSeconds: 75
  # the compose stack's api command
  args: ["demisurv", "api", "--host", "0.0.0.0", "--port", "8000"]
  port: 8000
  service:
    type: ClusterIP
    port: 8000
  # no limit of the gateway's own: a request's work runs on the workers (one gateway process
  # idle: 110 MB resident, measured 2026-12-24)
  resources:
    requests: {cpu: 250m, memory: 256Mi}
    limits: {cpu: "1", memory: 1Gi}
  # readiness: compose's healthcheck (/readyz every 5 s, 5 s timeout, 5 retries, 10 s start
  # period); liveness: /healthz, which answers while the process serves
  readinessProbe:
    path: /readyz
    initialDelaySeconds: 10
    periodSeconds: 5
    timeoutSeconds: 5
    failureThreshold: 5
  livenessProbe:
    path: /healthz
    initialDelaySeconds: 10
    periodSeconds: 10
    timeoutSeconds: 5
    failureThreshold: 6
  nodeSelector: {}
  tolerations: []
  affinity: {}

# One Deployment per queue, each with the compose stack's command (`demisurv worker --queues Q
# --name Q --concurrency N`). The orchestrator's steps are light (milliseconds a generation);
# the demise and survivability workers run the models and autoscale.
workers:
  demise:
    # without an autoscaler; with one, its minimum is the floor (and this must stay 1)
    replicas: 1
    # processes per pod (compose: 2); more than 1 runs Celery's prefork pool
    concurrency: 2
    # cpu: one core per task process; memory: a worker of concurrency 2 idle after its warm-up
    # holds about 1.1 GB resident (main 460 MB, each child 330 MB, shared pages counted in
    # each; measured 2026-12-24); its limit is computed (config.workerMemoryLimitMb)
    resources:
      requests: {cpu: "2", memory: 1536Mi}
    autoscaling:
      # KEDA ScaledObject on the queue's Redis list (its waiting tasks); needs KEDA installed
      keda:
        enabled: false
        # at least 1: the gateway's /readyz wants a consumer on every queue, so a queue scaled
        # to zero would take the gateway out of its Service and no job would arrive to wake it
        # (KEDA's activation length only acts from zero: with 1 or more it is ignored)
        minReplicaCount: 1
        maxReplicaCount: 8
        # waiting tasks per pod the autoscaler aims at: twice the concurrency keeps every
        # process busy with as many tasks waiting
        listLength: 4
        pollingInterval: 15
        cooldownPeriod: 300
      # CPU HorizontalPodAutoscaler instead (never both on one Deployment: the chart refuses)
      hpa:
        enabled: false
        minReplicas: 1
        maxReplicas: 8
        targetCPUUtilizationPercentage: 80
    nodeSelector: {}
    tolerations: []
    affinity: {}
  survivability:
    replicas: 1
    concurrency: 2
    resources:
      requests: {cpu: "2", memory: 1536Mi}
    autoscaling:
      keda:
        enabled: false
        minReplicaCount: 1
        maxReplicaCount: 8
        listLength: 4
        pollingInterval: 15
        cooldownPeriod: 300
      hpa:
        enabled: false
        minReplicas: 1
        maxReplicas: 8
        targetCPUUtilizationPercentage: 80
    nodeSelector: {}
    tolerations: []
    affinity: {}
  # No beat: every worker takes part in electing who runs the reconciler's pass and the purge
  # (workers/celery_app.py, services/platform/periodic.py), so any number of orchestrators may
  # run; one is the compose stack's. It is not autoscaled (its queue holds steps, not models).
  orchestrator:
    replicas: 1
    concurrency: 1
    # a solo worker idle: about 460 MB resident
    resources:
      requests: {cpu: 500m, memory: 768Mi}
    nodeSelector: {}
    tolerations: []
    affinity: {}

# The workers' probes: compose's healthcheck (the worker answers, by its own name, that it
# consumes its own queue; about half a CPU second each, hence every 10 s). Readiness uses
# compose's timing; liveness the same command, rarely, and tolerant enough that a solo worker
# (concurrency 1) busy with its longest task (which keeps it from answering) is not restarted:
# its failureThreshold is computed from the longest task.
workerProbe:
  initialDelaySeconds: 30
  periodSeconds: 10
  timeoutSeconds: 10
  failureThreshold: 5
  livenessPeriodSeconds: 60
  # memory of the probe's process inside the pod's limit (a Python importing Celery: 80 MB
  # resident at most, measured)
  memoryMb: 256

# The migration (compose's migrate service): `demisurv migrate`, then the admin key if one is
# set. A hook: before install and upgrade with your own database; with the bundled PostgreSQL,
# after install (the database is part of the release) and before each upgrade.
migration:
  backoffLimit: 6
  activeDeadlineSeconds: 900
  resources:
    requests: {cpu: 250m, memory: 512Mi}
    limits: {cpu: "1", memory: 1Gi}

# Disruption budgets (policy/v1), one per Deployment: a node drain takes at most this many
# pods of each at once (a killed worker's task is sent again after its lease: 6 s).
podDisruptionBudget:
  enabled: true
  maxUnavailable: 1

# As compose: the image's user demisurv (uid 1000), a read-only root filesystem, /tmp a
# memory-backed volume (compose: tmpfs) where the entrypoint copies the compiled-kernel cache
# and DEMISURV_DATA_DIR lives; it counts toward each pod's memory (and the limits above).
podSecurityContext:
  runAsNonRoot: true
  runAsUser: 1000
  runAsGroup: 1000
  fsGroup: 1000
  seccompProfile:
    type: RuntimeDefault
securityContext:
  allowPrivilegeEscalation: false
  readOnlyRootFilesystem: true
  capabilities:
    drop: [ALL]
tmpVolume:
  medium: Memory
  sizeLimitMb: 1024

# KEDA's connection to the broker (its redis scaler takes an address, not a URL). With the
# bundled Redis it is derived; with your own give its address (host:port, resolvable from
# KEDA's operator, so namespace-qualified) and, if it needs one, the Secret holding its password.
keda:
  redis:
    address: ""
    databaseIndex: 0
    enableTLS: false
    passwordSecret:
      name: ""
      key: ""

# The optional dependencies (Bitnami's charts; `helm dependency build` fetches them). Their
# values are theirs; the chart reads only those below. For production use a managed
# PostgreSQL and Redis (values-production.yaml): these are one pod each, without backups.
postgresql:
  enabled: true
  auth:
    username: demisurv
    database: demisurv
redis:
  enabled: true
  architecture: standalone
  auth:
    enabled: true
  master:
    # its configuration has appendonly yes by default, as compose runs redis-server
    persistence:
      enabled: true
