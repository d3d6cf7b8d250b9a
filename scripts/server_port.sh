# shellcheck shell=bash
# Sourced by scripts/load.sh and scripts/load_cluster.sh: wait_for_port LOG PID prints the port a
# mspddp-server started with --listen 127.0.0.1:0 reports in LOG (bounded: 100 tries 0.1 s apart);
# fails, printing the log, if the server exits first or never reports one.
wait_for_port() {
  local log="$1" pid="$2" port=""
  for _ in $(seq 100); do
    port="$(grep -o 'listening on 127.0.0.1:0 port [0-9]*' "${log}" | awk '{print $NF}' || true)"
    [[ -n "${port}" ]] && break
    kill -0 "${pid}" 2>/dev/null || { cat "${log}" >&2; return 1; }
    sleep 0.1
  done
  [[ -n "${port}" ]] || { echo "mspddp-server (${log}) did not report its port" >&2; return 1; }
  echo "${port}"
}
