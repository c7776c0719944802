# A production example: `helm install demisurv deploy/helm/demisurv -f values-production.yaml`.
# Your own PostgreSQL and Redis (managed, backed up), their URLs and the admin key in a Secret
# you create first, the image from your registry, two gateways, and the model workers scaled by
# KEDA on their queues' lengths (KEDA installed in the cluster). docs/howto/kubernetes.md
# walks through it.

image:
  # built and pushed by your CI: docker compose build --build-arg DEMISURV_COMMIT=$(git rev-parse HEAD)
  repository: registry.example.com/demisurv/demisurv
  tag: "0.1.0"
  pullPolicy: IfNotPresent

config:
  evaluationTasksPerQueue: 8
  env:
    DEMISURV_RETENTION_DAYS: "90"
    # behind the TLS-terminating ingress or load balancer
    DEMISURV_HSTS_MAX_AGE_S: "31536000"

# kubectl create secret generic demisurv-secrets \
#   --from-literal=database-url='postgresql+psycopg://demisurv:PASSWORD@db.internal:5432/demisurv' \
#   --from-literal=broker-url='redis://:PASSWORD@redis.internal:6379/0' \
#   --from-literal=admin-key="$(openssl rand -hex 32)"
secrets:
  existingSecret: demisurv-secrets

gateway:
  replicas: 2
  resources:
    requests: {cpu: 500m, memory: 512Mi}
    limits: {cpu: "2", memory: 1Gi}
  affinity:
    podAntiAffinity:
      preferredDuringSchedulingIgnoredDuringExecution:
        - weight: 100
          podAffinityTerm:
            topologyKey: kubernetes.io/hostname
            labelSelector:
              matchLabels:
                app.kubernetes.io/component: gateway

workers:
  demise:
    concurrency: 2
    resources:
      requests: {cpu: "2", memory: 2Gi}
    autoscaling:
      keda:
        enabled: true
        minReplicaCount: 1
        maxReplicaCount: 16
        listLength: 4
        pollingInterval: 10
        cooldownPeriod: 300
  survivability:
    concurrency: 2
    resources:
      requests: {cpu: "2", memory: 2Gi}
    autoscaling:
      keda:
        enabled: true
        minReplicaCount: 1
        maxReplicaCount: 16
        listLength: 4
        pollingInterval: 10
        cooldownPeriod: 300
  # two, on two nodes: a step never waits for a node to come back
  orchestrator:
    replicas: 2
    affinity:
      podAntiAffinity:
        preferredDuringSchedulingIgnoredDuringExecution:
          - weight: 100
            podAffinityTerm:
              topologyKey: kubernetes.io/hostname
              labelSelector:
                matchLabels:
                  app.kubernetes.io/component: worker-orchestrator

# KEDA's operator reads the list lengths from your Redis: its address as KEDA reaches it, and
# the Secret with its password (in the release's namespace)
keda:
  redis:
    address: redis.internal:6379
    databaseIndex: 0
    enableTLS: false
    passwordSecret:
      name: demisurv-redis-password
      key: password

postgresql:
  enabled: false
redis:
  enabled: false
