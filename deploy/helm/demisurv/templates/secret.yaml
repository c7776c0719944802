{{- if not .Values.secrets.existingSecret }}
{{- if or .Values.secrets.databaseUrl .Values.secrets.brokerUrl .Values.secrets.adminKey }}
# The URLs and the admin key given as values. A hook resource, made before the migration Job
# (which runs before the release's other resources on install), so `helm uninstall` leaves it:
# delete it with kubectl, or keep your own (secrets.existingSecret).
apiVersion: v1
kind: Secret
metadata:
  name: {{ include "demisurv.secretName" . }}
  labels:
    {{- include "demisurv.labels" (list . "secrets") | nindent 4 }}
  annotations:
    "helm.sh/hook": pre-install,pre-upgrade
    "helm.sh/hook-weight": "-10"
    "helm.sh/hook-delete-policy": before-hook-creation
type: Opaque
stringData:
  {{- with .Values.secrets.databaseUrl }}
  {{ $.Values.secrets.keys.databaseUrl }}: {{ . | quote }}
  {{- end }}
  {{- with .Values.secrets.brokerUrl }}
  {{ $.Values.secrets.keys.brokerUrl }}: {{ . | quote }}
  {{- end }}
  {{- with .Values.secrets.adminKey }}
  {{ $.Values.secrets.keys.adminKey }}: {{ . | quote }}
  {{- end }}
{{- end }}
{{- end }}
