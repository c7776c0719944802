{{/* Names, labels and the values every pod shares. */}}

{{- define "demisurv.name" -}}
{{- default .Chart.Name .Values.nameOverride | trunc 63 | trimSuffix "-" -}}
{{- end -}}

{{- define "demisurv.fullname" -}}
{{- if .Values.fullnameOverride -}}
{{- .Values.fullnameOverride | trunc 63 | trimSuffix "-" -}}
{{- else -}}
{{- $name := default .Chart.Name .Values.nameOverride -}}
{{- if contains $name .Release.Name -}}
{{- .Release.Name | trunc 63 | trimSuffix "-" -}}
{{- else -}}
{{- printf "%s-%s" .Release.Name $name | trunc 63 | trimSuffix "-" -}}
{{- end -}}
{{- end -}}
{{- end -}}

{{/* A subchart's full name as Bitnami's charts make it (common.names.fullname): the release
name, or release-chart unless the release name already contains the chart's. */}}
{{- define "demisurv.subchartFullname" -}}
{{- $ctx := index . 0 -}}
{{- $chart := index . 1 -}}
{{- if contains $chart $ctx.Release.Name -}}
{{- $ctx.Release.Name | trunc 63 | trimSuffix "-" -}}
{{- else -}}
{{- printf "%s-%s" $ctx.Release.Name $chart | trunc 63 | trimSuffix "-" -}}
{{- end -}}
{{- end -}}

{{- define "demisurv.labels" -}}
{{- $ctx := index . 0 -}}
helm.sh/chart: {{ printf "%s-%s" $ctx.Chart.Name $ctx.Chart.Version | replace "+" "_" | trunc 63 | trimSuffix "-" }}
app.kubernetes.io/managed-by: {{ $ctx.Release.Service }}
app.kubernetes.io/version: {{ $ctx.Chart.AppVersion | quote }}
{{ include "demisurv.selectorLabels" . }}
{{- end -}}

{{- define "demisurv.selectorLabels" -}}
{{- $ctx := index . 0 -}}
app.kubernetes.io/name: {{ include "demisurv.name" $ctx }}
app.kubernetes.io/instance: {{ $ctx.Release.Name }}
app.kubernetes.io/component: {{ index . 1 }}
{{- end -}}

{{- define "demisurv.secretName" -}}
{{- default (printf "%s-secrets" (include "demisurv.fullname" .)) .Values.secrets.existingSecret -}}
{{- end -}}

{{- define "demisurv.image" -}}
{{- printf "%s:%s" .Values.image.repository (.Values.image.tag | toString) -}}
{{- end -}}

{{/* The longest a task may run: the largest soft limit plus the hard limit's grace
(workers/limits.py: time_limit = soft + hard_time_limit_grace_s). */}}
{{- define "demisurv.longestTaskS" -}}
{{- $c := .Values.config -}}
{{- add (max (int $c.analysisTimeLimitS) (int $c.evaluationTimeLimitS) (int $c.stepTimeLimitS)) (int $c.hardTimeLimitGraceS) -}}
{{- end -}}

{{- define "demisurv.terminationGraceS" -}}
{{- add (include "demisurv.longestTaskS" . | int) (int .Values.shutdownGraceMarginS) -}}
{{- end -}}

{{/* The refusals the schema cannot express (they compare values with each other). */}}
{{- define "demisurv.checks" -}}
{{- $longest := include "demisurv.longestTaskS" . | int -}}
{{- if le (int .Values.config.visibilityTimeoutS) $longest -}}
{{- fail (printf "config.visibilityTimeoutS (%d) must exceed the longest task (%d s: the largest time limit plus config.hardTimeLimitGraceS), or Redis redelivers a task still running" (int .Values.config.visibilityTimeoutS) $longest) -}}
{{- end -}}
{{- if .Values.secrets.existingSecret -}}
{{- if or .Values.postgresql.enabled .Values.redis.enabled -}}
{{- fail "secrets.existingSecret holds the database and broker URLs: set postgresql.enabled and redis.enabled to false (or leave existingSecret empty to use the bundled charts)" -}}
{{- end -}}
{{- if or .Values.secrets.databaseUrl .Values.secrets.brokerUrl .Values.secrets.adminKey -}}
{{- fail "secrets.existingSecret is set: its keys hold the URLs and the admin key, so secrets.databaseUrl, secrets.brokerUrl and secrets.adminKey must be empty" -}}
{{- end -}}
{{- else -}}
{{- if and .Values.postgresql.enabled .Values.secrets.databaseUrl -}}
{{- fail "secrets.databaseUrl is your own database: set postgresql.enabled to false to use it" -}}
{{- end -}}
{{- if and (not .Values.postgresql.enabled) (not .Values.secrets.databaseUrl) -}}
{{- fail "no database: set secrets.databaseUrl (or secrets.existingSecret), or postgresql.enabled to true" -}}
{{- end -}}
{{- if and .Values.redis.enabled .Values.secrets.brokerUrl -}}
{{- fail "secrets.brokerUrl is your own Redis: set redis.enabled to false to use it" -}}
{{- end -}}
{{- if and (not .Values.redis.enabled) (not .Values.secrets.brokerUrl) -}}
{{- fail "no broker: set secrets.brokerUrl (or secrets.existingSecret), or redis.enabled to true" -}}
{{- end -}}
{{- end -}}
{{- range $queue := list "demise" "survivability" -}}
{{- $scaling := (index $.Values.workers $queue).autoscaling -}}
{{- if and $scaling.keda.enabled $scaling.hpa.enabled -}}
{{- fail (printf "workers.%s.autoscaling: keda and hpa are both enabled; one autoscaler per Deployment (two would fight over its replicas)" $queue) -}}
{{- end -}}
{{- if and (or $scaling.keda.enabled $scaling.hpa.enabled) (ne (int (index $.Values.workers $queue).replicas) 1) -}}
{{- fail (printf "workers.%s.replicas is not used with an autoscaler (its minReplicaCount or minReplicas is the floor): leave it at 1" $queue) -}}
{{- end -}}
{{- if and $scaling.keda.enabled (not $.Values.redis.enabled) (not $.Values.keda.redis.address) -}}
{{- fail (printf "workers.%s.autoscaling.keda needs keda.redis.address (host:port of your Redis, as KEDA's operator reaches it)" $queue) -}}
{{- end -}}
{{- end -}}
{{- $k := .Values.keda.redis -}}
{{- $kedaSet := or $k.address $k.passwordSecret.name $k.passwordSecret.key $k.enableTLS (ne (int $k.databaseIndex) 0) -}}
{{- if and $kedaSet .Values.redis.enabled -}}
{{- fail "keda.redis is for your own Redis: with the bundled one (redis.enabled) KEDA reads its master service and Secret, so leave keda.redis at its defaults" -}}
{{- end -}}
{{- if and $kedaSet (not .Values.workers.demise.autoscaling.keda.enabled) (not .Values.workers.survivability.autoscaling.keda.enabled) -}}
{{- fail "keda.redis is read by the ScaledObjects only: enable workers.demise.autoscaling.keda or workers.survivability.autoscaling.keda, or leave keda.redis at its defaults" -}}
{{- end -}}
{{- if ne (not $k.passwordSecret.name) (not $k.passwordSecret.key) -}}
{{- fail "keda.redis.passwordSecret needs both name and key (or neither, for a Redis without a password)" -}}
{{- end -}}
{{- end -}}

{{/* The environment of every demisurv container: compose's x-demisurv environment, the URLs
from the Secret (or composed from the bundled charts' Secrets), the limits the chart computes
with, and config.env. */}}
{{- define "demisurv.env" -}}
{{- $secret := include "demisurv.secretName" . -}}
{{- if .Values.postgresql.enabled }}
- name: DB_PASSWORD
  valueFrom:
    secretKeyRef:
      name: {{ include "demisurv.subchartFullname" (list . "postgresql") }}
      key: password
- name: DEMISURV_DATABASE_URL
  value: {{ printf "postgresql+psycopg://%s:$(DB_PASSWORD)@%s:5432/%s" .Values.postgresql.auth.username (include "demisurv.subchartFullname" (list . "postgresql")) .Values.postgresql.auth.database | quote }}
{{- else }}
- name: DEMISURV_DATABASE_URL
  valueFrom:
    secretKeyRef:
      name: {{ $secret }}
      key: {{ .Values.secrets.keys.databaseUrl }}
{{- end }}
{{- if .Values.redis.enabled }}
{{- if .Values.redis.auth.enabled }}
- name: BROKER_PASSWORD
  valueFrom:
    secretKeyRef:
      name: {{ include "demisurv.subchartFullname" (list . "redis") }}
      key: redis-password
- name: DEMISURV_BROKER_URL
  value: {{ printf "redis://:$(BROKER_PASSWORD)@%s-master:6379/0" (include "demisurv.subchartFullname" (list . "redis")) | quote }}
{{- else }}
- name: DEMISURV_BROKER_URL
  value: {{ printf "redis://%s-master:6379/0" (include "demisurv.subchartFullname" (list . "redis")) | quote }}
{{- end }}
{{- else }}
- name: DEMISURV_BROKER_URL
  valueFrom:
    secretKeyRef:
      name: {{ $secret }}
      key: {{ .Values.secrets.keys.brokerUrl }}
{{- end }}
- name: DEMISURV_VISIBILITY_TIMEOUT_S
  value: {{ .Values.config.visibilityTimeoutS | int | quote }}
- name: DEMISURV_DATA_DIR
  value: {{ .Values.config.dataDir | quote }}
- name: DEMISURV_AUTH
  value: {{ .Values.config.auth | quote }}
- name: DEMISURV_ANALYSIS_TIME_LIMIT_S
  value: {{ .Values.config.analysisTimeLimitS | int | quote }}
- name: DEMISURV_EVALUATION_TIME_LIMIT_S
  value: {{ .Values.config.evaluationTimeLimitS | int | quote }}
- name: DEMISURV_STEP_TIME_LIMIT_S
  value: {{ .Values.config.stepTimeLimitS | int | quote }}
- name: DEMISURV_HARD_TIME_LIMIT_GRACE_S
  value: {{ .Values.config.hardTimeLimitGraceS | int | quote }}
- name: DEMISURV_WORKER_MEMORY_LIMIT_MB
  value: {{ .Values.config.workerMemoryLimitMb | int | quote }}
- name: DEMISURV_EVALUATION_TASKS_PER_QUEUE
  value: {{ .Values.config.evaluationTasksPerQueue | int | quote }}
{{- range $name, $value := .Values.config.env }}
- name: {{ $name }}
  value: {{ $value | toString | quote }}
{{- end }}
{{- end -}}

{{/* The pod parts every demisurv pod has: security, the /tmp volume. */}}
{{- define "demisurv.podCommon" -}}
automountServiceAccountToken: false
{{- with .Values.imagePullSecrets }}
imagePullSecrets:
  {{- toYaml . | nindent 2 }}
{{- end }}
securityContext:
  {{- toYaml .Values.podSecurityContext | nindent 2 }}
volumes:
  - name: tmp
    emptyDir:
      {{- if .Values.tmpVolume.medium }}
      medium: {{ .Values.tmpVolume.medium }}
      {{- end }}
      sizeLimit: {{ printf "%dMi" (int .Values.tmpVolume.sizeLimitMb) }}
{{- end -}}

{{- define "demisurv.containerCommon" -}}
image: {{ include "demisurv.image" . | quote }}
imagePullPolicy: {{ .Values.image.pullPolicy }}
securityContext:
  {{- toYaml .Values.securityContext | nindent 2 }}
volumeMounts:
  - name: tmp
    mountPath: /tmp
{{- end -}}
