{{- /* Renders nothing: fails the install on values the schema cannot refuse (_helpers.tpl). */ -}}
{{- include "demisurv.checks" . -}}
