#!/bin/sh
# Maps MSPDDP_* environment variables to mspddp-server flags. exec keeps the server as PID 1 so it gets
# SIGTERM directly and can drain (NOT_SERVING, finish in-flight solves within --grace, exit 0).
# Extra arguments given to the container are appended and win over the environment.
set -eu
exec /usr/local/bin/mspddp-server \
  --listen="${MSPDDP_LISTEN:-0.0.0.0:50051}" \
  --workers="${MSPDDP_WORKERS:-0}" \
  --max_queue="${MSPDDP_MAX_QUEUE:-64}" \
  --max_waypoints="${MSPDDP_MAX_WAYPOINTS:-1000}" \
  --max_steps="${MSPDDP_MAX_STEPS:-100000}" \
  --grace="${MSPDDP_GRACE_S:-30}" \
  --drain_linger="${MSPDDP_DRAIN_LINGER_S:-1}" \
  --max_connection_age="${MSPDDP_MAX_CONNECTION_AGE_S:-300}" \
  --log_level="${MSPDDP_LOG_LEVEL:-info}" \
  "$@"
