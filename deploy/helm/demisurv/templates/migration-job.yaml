{{- $w := .Values.migration -}}
# compose's migrate service: the schema to head, then the admin key if one is set (stored
# once: a later run finds it active). A hook: with your own database before install and each
# upgrade; with the bundled PostgreSQL (part of the release) after install, before upgrades.
apiVersion: batch/v1
kind: Job
metadata:
  name: {{ include "demisurv.fullname" . }}-migrate
  labels:
    {{- include "demisurv.labels" (list . "migrate") | nindent 4 }}
  annotations:
    "helm.sh/hook": {{ ternary "post-install,pre-upgrade" "pre-install,pre-upgrade" .Values.postgresql.enabled }}
    "helm.sh/hook-weight": "0"
    "helm.sh/hook-delete-policy": before-hook-creation,hook-succeeded
spec:
  backoffLimit: {{ $w.backoffLimit }}
  activeDeadlineSeconds: {{ $w.activeDeadlineSeconds }}
  template:
    metadata:
      labels:
        {{- include "demisurv.selectorLabels" (list . "migrate") | nindent 8 }}
    spec:
      {{- include "demisurv.podCommon" . | nindent 6 }}
      restartPolicy: Never
      containers:
        - name: migrate
          {{- include "demisurv.containerCommon" . | nindent 10 }}
          args: ["sh", "-c", "demisurv migrate && if [ -n \"$DEMISURV_ADMIN_KEY\" ]; then demisurv keys create admin --admin --from-env DEMISURV_ADMIN_KEY; fi"]
          env:
            {{- include "demisurv.env" . | trim | nindent 12 }}
            - name: DEMISURV_ADMIN_KEY
              valueFrom:
                secretKeyRef:
                  name: {{ include "demisurv.secretName" . }}
                  key: {{ .Values.secrets.keys.adminKey }}
                  optional: true
          resources:
            {{- toYaml $w.resources | nindent 12 }}
