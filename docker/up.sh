#!/usr/bin/env bash
# `make compose-up`: start the stack detached and return once every service is healthy and the
# migration step has exited 0. Compose v2 does this itself (`docker compose up -d --wait`);
# docker-compose 1.29 has no --wait, so its containers' states are polled here.
# Usage: docker/up.sh (env: COMPOSE, the compose command, default as the Makefile's;
# UP_TIMEOUT_S, 1.29 only)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${COMPOSE:-}" ]; then
  COMPOSE=$(docker compose version >/dev/null 2>&1 && echo "docker compose" || echo docker-compose)
fi
read -r -a compose <<<"$COMPOSE"
timeout_s="${UP_TIMEOUT_S:-300}"

# The stack's admin API key: DEMISURV_ADMIN_KEY if set, else the one in .demisurv-admin-key,
# else a new one written there (readable by this user only); the migrate service stores it.
key_file=.demisurv-admin-key
if [ -z "${DEMISURV_ADMIN_KEY:-}" ]; then
  if [ ! -s "$key_file" ]; then
    (umask 077; printf 'dsv_%s\n' "$(head -c 32 /dev/urandom | base64 | tr '+/' '-_' | tr -d '=\n')" >"$key_file")
  fi
  DEMISURV_ADMIN_KEY=$(cat "$key_file")
fi
export DEMISURV_ADMIN_KEY

if [ "${compose[*]}" = "docker compose" ]; then
  exec docker compose up -d --wait
fi

"${compose[@]}" up -d
deadline=$((SECONDS + timeout_s))
while :; do
  pending=0 failed=""
  for id in $("${compose[@]}" ps -q); do
    read -r name status health code < <(docker inspect --format \
      '{{.Name}} {{.State.Status}} {{if .State.Health}}{{.State.Health.Status}}{{else}}-{{end}} {{.State.ExitCode}}' "$id")
    case "$status/$health" in
      running/healthy|running/-) ;;  # running, and healthy where it has a check
      exited/-) [ "$code" = 0 ] || failed+=" ${name#/} (exit $code)" ;;
      running/unhealthy) failed+=" ${name#/} (unhealthy)" ;;
      */starting|created/*|restarting/*) pending=$((pending + 1)) ;;
      *) failed+=" ${name#/} ($status)" ;;
    esac
  done
  if [ -n "$failed" ]; then
    echo "compose-up: failed:$failed" >&2
    "${compose[@]}" ps >&2
    "${compose[@]}" logs --tail 40 >&2
    exit 1
  fi
  [ "$pending" -eq 0 ] && break
  if [ "$SECONDS" -ge "$deadline" ]; then
    echo "compose-up: $pending service(s) not healthy after ${timeout_s} s" >&2
    "${compose[@]}" ps >&2
    exit 1
  fi
  sleep 1
done
"${compose[@]}" ps
