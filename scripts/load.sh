#!/usr/bin/env bash
# Server under load (issue 5, "Server"): builds mspddp-server and bench_load, starts the server on
# 127.0.0.1 (a free port) with 1 and then 2 workers, runs bench_load at several concurrencies with
# progress off, then progress every iteration against off, and prints the tables and the ratios
# against the targets. Measures; asserts nothing. Every run is bounded in calls and in time.
#
# Usage: scripts/load.sh [build_dir] [calls_per_run] [repeats]
#   env: MISSION (default examples/missions/scenario2_mspddp.json), CONCURRENCY ("1 2 4 8"),
#        PROGRESS_C (concurrency of the progress comparison, default 4), DURATION_S (20),
#        WARMUP (200), OUT (results file, default <build_dir>/load/results.jsonl),
#        OMIT_TRAJECTORY (1: results without trajectory points, PlanRequest.omit_trajectory)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/server_port.sh
source "${root}/scripts/server_port.sh"
build="${1:-${root}/build}"
calls="${2:-3000}"
repeats="${3:-3}"
mission="${MISSION:-${root}/examples/missions/scenario2_mspddp.json}"
concurrency="${CONCURRENCY:-1 2 4 8}"
progress_c="${PROGRESS_C:-4}"
duration_s="${DURATION_S:-20}"
warmup="${WARMUP:-200}"
omit="$([[ "${OMIT_TRAJECTORY:-0}" == 1 ]] && echo true || echo false)"
work="${build}/load"
out="${OUT:-${work}/results.jsonl}"

cmake -S "${root}" -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "${build}" -j 2 --target mspddp-server bench_load
mkdir -p "${work}"
: >"${out}"
: >"${work}/bench_load.log"
echo "== $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; load before: \
$(cut -d' ' -f1-3 /proc/loadavg)"

server_pid=""
stop_server() {
  if [[ -n "${server_pid}" ]]; then
    kill -TERM "${server_pid}" 2>/dev/null || true
    wait "${server_pid}" 2>/dev/null || true
    server_pid=""
  fi
}
trap stop_server EXIT

# Starts the server on a port the kernel picks and reads the port back from its log.
start_server() {
  local workers="$1" log="${work}/server-w$1.log"
  "${build}/bin/mspddp-server" --listen 127.0.0.1:0 --workers "${workers}" --max_queue 64 \
    >"${log}" 2>&1 &
  server_pid=$!
  port="$(wait_for_port "${log}" "${server_pid}")"
  echo "== server: ${workers} workers on 127.0.0.1:${port} (pid ${server_pid})"
}

cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

# One bench_load run; appends a JSON line with the server's CPU time over the run (warmup included).
run() {
  local workers="$1" c="$2" progress="$3" rep="$4" json="${work}/run.json"
  local before after status=0
  before="$(cpu_ticks "${server_pid}")"
  "${build}/bin/bench_load" --target "127.0.0.1:${port}" --mission "${mission}" \
    --concurrency "${c}" --calls "${calls}" --duration_s "${duration_s}" --warmup "${warmup}" \
    --progress_every "${progress}" --omit_trajectory="${omit}" --json="${json}" \
    >>"${work}/bench_load.log" || status=$?
  after="$(cpu_ticks "${server_pid}")"
  [[ -s "${json}" ]] || { echo "load.sh: bench_load failed (exit ${status})" >&2; exit 1; }
  printf '{"workers": %d, "rep": %d, "server_cpu_s": %s, "warmup": %d, "run": %s}\n' \
    "${workers}" "${rep}" "$(awk -v t=$((after - before)) -v hz="$(getconf CLK_TCK)" \
    'BEGIN{print t / hz}')" "${warmup}" "$(cat "${json}")" >>"${out}"
  echo "workers=${workers} C=${c} progress_every=${progress} rep=${rep}: $(grep -o \
    '"plans_per_s": *[0-9.]*' "${json}")"
}

for workers in 1 2; do
  start_server "${workers}"
  for rep in $(seq "${repeats}"); do
    for c in ${concurrency}; do run "${workers}" "${c}" 0 "${rep}"; done
    # Progress every iteration against off, interleaved so that drift hits both alike.
    run "${workers}" "${progress_c}" 1 "${rep}"
    run "${workers}" "${progress_c}" 0 "${rep}"
  done
  stop_server
done

echo "== load after: $(cut -d' ' -f1-3 /proc/loadavg) (other processes share these cores)"
echo
echo "== summary (medians over ${repeats} repeats; ${calls} calls per run; results in ${out})"
python3 - "${out}" "${progress_c}" <<'EOF'
import json, statistics, sys
from collections import defaultdict

path, progress_c = sys.argv[1], int(sys.argv[2])
runs = defaultdict(list)
for line in open(path):
    row = json.loads(line)
    r = row["run"]
    key = (row["workers"], r["concurrency"], "every 1" if r["progress_every"] == 1 else "off")
    total_calls = r["calls"] + row["warmup"]
    runs[key].append(dict(r, server_cpu_ms_per_call=1e3 * row["server_cpu_s"] / total_calls))

def med(key, field):
    return statistics.median(x[field] for x in runs[key])

print(f"{'workers':>7} {'C':>3} {'progress':>8} {'plans/s':>9} {'p50_ms':>7} {'p90_ms':>7} "
      f"{'p99_ms':>7} {'solve_ms':>8} {'queue_ms':>8} {'p50-solve':>9} {'srv_cpu_ms':>10} "
      f"{'cli_cpu%':>8} {'errors':>6}")
for key in sorted(runs, key=lambda k: (k[0], k[2] != "off", k[1])):
    errors = sum(x["calls"] - x["ok"] for x in runs[key])
    print(f"{key[0]:>7} {key[1]:>3} {key[2]:>8} {med(key, 'plans_per_s'):>9.1f} "
          f"{med(key, 'p50_ms'):>7.3f} {med(key, 'p90_ms'):>7.3f} {med(key, 'p99_ms'):>7.3f} "
          f"{med(key, 'solve_p50_ms'):>8.3f} {med(key, 'queue_p50_ms'):>8.3f} "
          f"{med(key, 'p50_ms') - med(key, 'solve_p50_ms'):>9.3f} "
          f"{med(key, 'server_cpu_ms_per_call'):>10.3f} {med(key, 'client_cpu_pct'):>8.1f} "
          f"{errors:>6}")

def best(workers):
    return max((med(k, "plans_per_s"), k[1]) for k in runs if k[0] == workers and k[2] == "off")

print()
(t1, c1), (t2, c2) = best(1), best(2)
print(f"best throughput: 1 worker {t1:.0f} plans/s (C={c1}), 2 workers {t2:.0f} plans/s (C={c2})"
      f"   target >= 1500: {'met' if t2 >= 1500 else 'MISSED'}")
print(f"2 workers / 1 worker: {t2 / t1:.2f}x   target >= 1.8x: {'met' if t2 / t1 >= 1.8 else 'MISSED'}")
if (1, 1, "off") in runs:
    p50_gap = med((1, 1, "off"), "p50_ms") - med((1, 1, "off"), "solve_p50_ms")
    print(f"p50 - solve (1 worker, C=1): {p50_gap:.3f} ms   target <= 0.5 ms: "
          f"{'met' if p50_gap <= 0.5 else 'MISSED'}")
# What the 2 cores could give if nothing else ran: server + client CPU per plan (2 workers).
k2 = (2, c2, "off")
srv_ms = med(k2, "server_cpu_ms_per_call")
cli_ms = statistics.median(10 * x["client_cpu_pct"] / x["plans_per_s"] for x in runs[k2])
print(f"CPU per plan (2 workers, C={c2}): server {srv_ms:.3f} ms + load generator {cli_ms:.3f} ms"
      f" -> ceiling on 2 otherwise idle cores {2000 / (srv_ms + cli_ms):.0f} plans/s "
      f"(server alone: {2000 / srv_ms:.0f})")
for workers in (1, 2):
    on, off = (workers, progress_c, "every 1"), (workers, progress_c, "off")
    loss = 1 - med(on, "plans_per_s") / med(off, "plans_per_s")
    print(f"progress every 1 vs off ({workers} worker(s), C={progress_c}): {100 * loss:.1f} % "
          f"throughput loss   target <= 10 %: {'met' if loss <= 0.10 else 'MISSED'}")
EOF
