#!/bin/sh
# Maps MSPDDP_* environment variables to mspddp-server flags. exec keeps the server as PID 1 so it gets
# SIGTERM directly and can drain (NOT_SERVING, finish in-flight solves within --grace, exit 0).
# A flag is passed when its variable is set and not empty; otherwise the server's default applies.
# Extra arguments given to the container come last and win over the environment.
# scripts/check_deploy.py requires a line here for every ABSL_FLAG of server/main.cc.
set -eu
# Container defaults: bind every interface (Kubernetes probes dial the pod IP), and a plaintext
# grpc.health.v1-only port, so that health checks work when the main port requires (mutual) TLS.
# Set MSPDDP_HEALTH_LISTEN= (empty) to turn the health port off.
: "${MSPDDP_LISTEN:=0.0.0.0:50051}"
: "${MSPDDP_HEALTH_LISTEN=0.0.0.0:8081}"
# The memory budget from the container's limit (MSPDDP_MEMORY_LIMIT_MB: the Downward API's
# limits.memory in MiB) unless MSPDDP_MEMORY_BUDGET_MB is set: half of it, the other half for the
# process itself and the solver workspaces the workers keep between calls (docs/security.md).
if [ -z "${MSPDDP_MEMORY_BUDGET_MB-}" ] && [ -n "${MSPDDP_MEMORY_LIMIT_MB-}" ]; then
  MSPDDP_MEMORY_BUDGET_MB=$((MSPDDP_MEMORY_LIMIT_MB / 2))
fi
user_args=$#
for pair in \
  listen=MSPDDP_LISTEN \
  workers=MSPDDP_WORKERS \
  max_queue=MSPDDP_MAX_QUEUE \
  max_waypoints=MSPDDP_MAX_WAYPOINTS \
  max_steps=MSPDDP_MAX_STEPS \
  max_total_steps=MSPDDP_MAX_TOTAL_STEPS \
  max_request_bytes=MSPDDP_MAX_REQUEST_BYTES \
  max_solve_s=MSPDDP_MAX_SOLVE_S \
  max_send_s=MSPDDP_MAX_SEND_S \
  memory_budget_mb=MSPDDP_MEMORY_BUDGET_MB \
  tls_cert=MSPDDP_TLS_CERT \
  tls_key=MSPDDP_TLS_KEY \
  tls_client_ca=MSPDDP_TLS_CLIENT_CA \
  grace=MSPDDP_GRACE_S \
  drain_linger=MSPDDP_DRAIN_LINGER_S \
  progress_every=MSPDDP_PROGRESS_EVERY \
  instance_id=MSPDDP_INSTANCE_ID \
  log_level=MSPDDP_LOG_LEVEL \
  log_format=MSPDDP_LOG_FORMAT \
  max_connection_age=MSPDDP_MAX_CONNECTION_AGE_S \
  max_connection_age_grace=MSPDDP_MAX_CONNECTION_AGE_GRACE_S \
  metrics_listen=MSPDDP_METRICS_LISTEN \
  health_listen=MSPDDP_HEALTH_LISTEN \
  max_concurrent_streams=MSPDDP_MAX_CONCURRENT_STREAMS \
  reflection=MSPDDP_REFLECTION \
  accept_check_s=MSPDDP_ACCEPT_CHECK_S \
  ; do
  flag=${pair%%=*}
  var=${pair#*=}
  eval "value=\${$var-}"
  if [ -n "$value" ]; then
    set -- "$@" "--$flag=$value"
  fi
done
# Move the container's own arguments behind the environment's flags (the last occurrence wins).
i=0
while [ "$i" -lt "$user_args" ]; do
  set -- "$@" "$1"
  shift
  i=$((i + 1))
done
exec /usr/local/bin/mspddp-server "$@"
