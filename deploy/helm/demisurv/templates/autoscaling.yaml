{{/* Per worker queue: a KEDA ScaledObject on its Redis list, or a CPU HPA, never both
(demisurv.checks and values.schema.json refuse it). */}}
{{- $redisName := include "demisurv.subchartFullname" (list . "redis") -}}
{{- $address := .Values.keda.redis.address -}}
{{- $passwordSecret := .Values.keda.redis.passwordSecret -}}
{{- $databaseIndex := .Values.keda.redis.databaseIndex -}}
{{- $tls := .Values.keda.redis.enableTLS -}}
{{- if .Values.redis.enabled -}}
{{- $address = printf "%s-master.%s.svc:6379" $redisName .Release.Namespace -}}
{{- $databaseIndex = 0 -}}
{{- $tls = false -}}
{{- if .Values.redis.auth.enabled -}}
{{- $passwordSecret = dict "name" $redisName "key" "redis-password" -}}
{{- else -}}
{{- $passwordSecret = dict "name" "" "key" "" -}}
{{- end -}}
{{- end -}}
{{- $anyKeda := false -}}
{{- range $queue := list "demise" "survivability" }}
{{- $w := index $.Values.workers $queue -}}
{{- $target := printf "%s-worker-%s" (include "demisurv.fullname" $) $queue -}}
{{- with $w.autoscaling.keda }}
{{- if .enabled }}
{{- $anyKeda = true }}
---
apiVersion: keda.sh/v1alpha1
kind: ScaledObject
metadata:
  name: {{ $target }}
  labels:
    {{- include "demisurv.labels" (list $ (printf "worker-%s" $queue)) | nindent 4 }}
spec:
  scaleTargetRef:
    name: {{ $target }}
  minReplicaCount: {{ .minReplicaCount }}
  maxReplicaCount: {{ .maxReplicaCount }}
  pollingInterval: {{ .pollingInterval }}
  cooldownPeriod: {{ .cooldownPeriod }}
  triggers:
    # the queue's waiting tasks: Celery's Redis transport keeps them in a list named after the
    # queue (a task being run is in the unacked hash, not the list)
    - type: redis
      metadata:
        address: {{ $address | quote }}
        listName: {{ $queue | quote }}
        listLength: {{ .listLength | int | toString | quote }}
        databaseIndex: {{ $databaseIndex | int | toString | quote }}
        enableTLS: {{ $tls | toString | quote }}
      {{- if $passwordSecret.name }}
      authenticationRef:
        name: {{ include "demisurv.fullname" $ }}-redis
      {{- end }}
{{- end }}
{{- end }}
{{- with $w.autoscaling.hpa }}
{{- if .enabled }}
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: {{ $target }}
  labels:
    {{- include "demisurv.labels" (list $ (printf "worker-%s" $queue)) | nindent 4 }}
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: {{ $target }}
  minReplicas: {{ .minReplicas }}
  maxReplicas: {{ .maxReplicas }}
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: {{ .targetCPUUtilizationPercentage }}
{{- end }}
{{- end }}
{{- end }}
{{- if and $anyKeda $passwordSecret.name }}
---
apiVersion: keda.sh/v1alpha1
kind: TriggerAuthentication
metadata:
  name: {{ include "demisurv.fullname" . }}-redis
  labels:
    {{- include "demisurv.labels" (list . "autoscaling") | nindent 4 }}
spec:
  secretTargetRef:
    - parameter: password
      name: {{ $passwordSecret.name }}
      key: {{ $passwordSecret.key }}
{{- end }}
