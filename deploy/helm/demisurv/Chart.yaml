apiVersion: v2
name: demisurv
description: >-
  demisurv on Kubernetes: the gateway, one worker Deployment per queue (demise, survivability,
  orchestrator), the database migration as a hook Job, and queue-length autoscaling with KEDA;
  PostgreSQL and Redis either your own (URLs in a Secret) or the optional Bitnami charts below.
type: application
version: 0.1.0
# the image's version (pyproject.toml's project.version)
appVersion: "0.1.0"
keywords: [spacecraft, demise, survivability, celery]
# Optional: each is rendered only with its condition true (values.yaml: postgresql.enabled,
# redis.enabled). With either on, run `helm dependency build deploy/helm/demisurv` before
# `helm install` (it downloads the chart into charts/); with both off nothing is downloaded,
# but Helm still asks for charts/ to hold them, so build the dependencies once either way.
dependencies:
  - name: postgresql
    version: "16.x.x"
    repository: oci://registry-1.docker.io/bitnamicharts
    condition: postgresql.enabled
  - name: redis
    version: "20.x.x"
    repository: oci://registry-1.docker.io/bitnamicharts
    condition: redis.enabled
