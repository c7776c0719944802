{{- $name := printf "%s-gateway" (include "demisurv.fullname" .) -}}
{{- $g := .Values.gateway -}}
apiVersion: apps/v1
kind: Deployment
metadata:
  name: {{ $name }}
  labels:
    {{- include "demisurv.labels" (list . "gateway") | nindent 4 }}
spec:
  replicas: {{ $g.replicas }}
  selector:
    matchLabels:
      {{- include "demisurv.selectorLabels" (list . "gateway") | nindent 6 }}
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        {{- include "demisurv.selectorLabels" (list . "gateway") | nindent 8 }}
    spec:
      {{- include "demisurv.podCommon" . | nindent 6 }}
      terminationGracePeriodSeconds: {{ $g.terminationGracePeriodSeconds }}
      containers:
        - name: gateway
          {{- include "demisurv.containerCommon" . | nindent 10 }}
          # args, not command: the image's entrypoint fills the /tmp caches first
          args:
            {{- toYaml $g.args | nindent 12 }}
          ports:
            - name: http
              containerPort: {{ $g.port }}
              protocol: TCP
          env:
            {{- include "demisurv.env" . | trim | nindent 12 }}
          readinessProbe:
            httpGet:
              path: {{ $g.readinessProbe.path }}
              port: http
            initialDelaySeconds: {{ $g.readinessProbe.initialDelaySeconds }}
            periodSeconds: {{ $g.readinessProbe.periodSeconds }}
            timeoutSeconds: {{ $g.readinessProbe.timeoutSeconds }}
            failureThreshold: {{ $g.readinessProbe.failureThreshold }}
          livenessProbe:
            httpGet:
              path: {{ $g.livenessProbe.path }}
              port: http
            initialDelaySeconds: {{ $g.livenessProbe.initialDelaySeconds }}
            periodSeconds: {{ $g.livenessProbe.periodSeconds }}
            timeoutSeconds: {{ $g.livenessProbe.timeoutSeconds }}
            failureThreshold: {{ $g.livenessProbe.failureThreshold }}
          resources:
            {{- toYaml $g.resources | nindent 12 }}
      {{- with $g.nodeSelector }}
      nodeSelector:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $g.tolerations }}
      tolerations:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $g.affinity }}
      affinity:
        {{- toYaml . | nindent 8 }}
      {{- end }}
---
apiVersion: v1
kind: Service
metadata:
  name: {{ $name }}
  labels:
    {{- include "demisurv.labels" (list . "gateway") | nindent 4 }}
spec:
  type: {{ $g.service.type }}
  selector:
    {{- include "demisurv.selectorLabels" (list . "gateway") | nindent 4 }}
  ports:
    - name: http
      port: {{ $g.service.port }}
      targetPort: http
      protocol: TCP
