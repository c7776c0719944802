{{- $grace := include "demisurv.terminationGraceS" . | int -}}
{{- $longest := include "demisurv.longestTaskS" . | int -}}
{{- $p := .Values.workerProbe -}}
{{- range $queue := list "demise" "survivability" "orchestrator" }}
{{- $w := index $.Values.workers $queue -}}
{{- $concurrency := int $w.concurrency -}}
{{/* Processes that run tasks and so hold RLIMIT_AS each: the solo pool's one, or the prefork
pool's children and its main process (which caps its own too: workers/limits.py). */}}
{{- $processes := ternary 1 (add1 $concurrency) (eq $concurrency 1) -}}
{{- $tmpMb := ternary (int $.Values.tmpVolume.sizeLimitMb) 0 (eq $.Values.tmpVolume.medium "Memory") -}}
{{- $memoryMb := add (mul $processes (int $.Values.config.workerMemoryLimitMb)) (int $p.memoryMb) $tmpMb -}}
{{- $autoscaled := false -}}
{{- with $w.autoscaling -}}
{{- $autoscaled = or .keda.enabled .hpa.enabled -}}
{{- end }}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: {{ include "demisurv.fullname" $ }}-worker-{{ $queue }}
  labels:
    {{- include "demisurv.labels" (list $ (printf "worker-%s" $queue)) | nindent 4 }}
spec:
  {{- if not $autoscaled }}
  replicas: {{ $w.replicas }}
  {{- end }}
  selector:
    matchLabels:
      {{- include "demisurv.selectorLabels" (list $ (printf "worker-%s" $queue)) | nindent 6 }}
  # a new pod starts before an old one stops: the queue keeps a consumer (the gateway's
  # /readyz wants one on every queue)
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        {{- include "demisurv.selectorLabels" (list $ (printf "worker-%s" $queue)) | nindent 8 }}
    spec:
      {{- include "demisurv.podCommon" $ | nindent 6 }}
      # the longest task ({{ $longest }} s: the largest time limit plus the hard limit's grace)
      # plus shutdownGraceMarginS: SIGTERM's warm shutdown lets it finish
      terminationGracePeriodSeconds: {{ $grace }}
      containers:
        - name: worker
          {{- include "demisurv.containerCommon" $ | nindent 10 }}
          args: ["demisurv", "worker", "--queues", {{ $queue | quote }}, "--name", {{ $queue | quote }}, "--concurrency", {{ $concurrency | toString | quote }}]
          env:
            {{- include "demisurv.env" $ | trim | nindent 12 }}
          readinessProbe:
            exec:
              command: ["sh", "-c", {{ printf "celery -A workers.celery_app inspect active_queues -d %s@$HOSTNAME -t 5 -j | grep -q '\"name\": \"%s\"'" $queue $queue | quote }}]
            initialDelaySeconds: {{ $p.initialDelaySeconds }}
            periodSeconds: {{ $p.periodSeconds }}
            timeoutSeconds: {{ $p.timeoutSeconds }}
            failureThreshold: {{ $p.failureThreshold }}
          livenessProbe:
            exec:
              command: ["sh", "-c", {{ printf "celery -A workers.celery_app inspect active_queues -d %s@$HOSTNAME -t 5 -j | grep -q '\"name\": \"%s\"'" $queue $queue | quote }}]
            initialDelaySeconds: {{ $p.initialDelaySeconds }}
            periodSeconds: {{ $p.livenessPeriodSeconds }}
            timeoutSeconds: {{ $p.timeoutSeconds }}
            # enough failures to outlast the longest task, which a solo worker runs unanswering
            failureThreshold: {{ add1 (div (add $longest (int $p.livenessPeriodSeconds) -1) (int $p.livenessPeriodSeconds)) }}
          resources:
            requests:
              {{- toYaml $w.resources.requests | nindent 14 }}
            limits:
              # {{ $processes }} task process(es) x config.workerMemoryLimitMb, the probe's
              # process and the memory-backed /tmp
              memory: {{ printf "%dMi" $memoryMb }}
              # a core per task process and one for the main process and the probe
              cpu: {{ add1 $concurrency | toString | quote }}
      {{- with $w.nodeSelector }}
      nodeSelector:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $w.tolerations }}
      tolerations:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $w.affinity }}
      affinity:
        {{- toYaml . | nindent 8 }}
      {{- end }}
{{- end }}
