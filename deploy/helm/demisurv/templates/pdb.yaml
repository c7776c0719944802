{{- if .Values.podDisruptionBudget.enabled }}
{{- range $component := list "gateway" "worker-demise" "worker-survivability" "worker-orchestrator" }}
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: {{ include "demisurv.fullname" $ }}-{{ $component }}
  labels:
    {{- include "demisurv.labels" (list $ $component) | nindent 4 }}
spec:
  maxUnavailable: {{ $.Values.podDisruptionBudget.maxUnavailable }}
  selector:
    matchLabels:
      {{- include "demisurv.selectorLabels" (list $ $component) | nindent 6 }}
{{- end }}
{{- end }}
