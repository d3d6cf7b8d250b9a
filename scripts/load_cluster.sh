#!/usr/bin/env bash
# Three servers behind round robin (issue 19, "Distributed"): starts three mspddp-server processes
# on 127.0.0.1 (ports the kernel picks, read back from their logs) and runs bench_load
#   single    against one of them (the others idle),
#   single-w2 against a fourth server with 2 workers (one server using both cores; only with
#             WORKERS=1),
#   rr        across all three with the client's round_robin policy (ipv4:A,B,C static list),
#   kill      round robin while this script SIGKILLs one server partway through the measured phase,
#   kill+retry the same with the client retry policy for UNAVAILABLE (--retry_unavailable),
#   kill+retry, throttled  the same with retryThrottling maxTokens THROTTLE_TOKENS (10),
# and, unless LONG_MISSION is empty, the kill with the retry policy on a longer solve (results
# without their trajectory points) with progress off and then every iteration (what a retry can
# and cannot save once a call has had its first message). Each kill run gets three fresh servers.
# Prints plans/s, p50/p99, failed calls by status and the cost of the kill: the first and the last
# failure after the kill, and when throughput was back. Measures; asserts nothing. Every run is
# bounded in calls and in time, every wait in count and time; only loopback addresses; every
# server is stopped on exit.
#
# Usage: scripts/load_cluster.sh [build_dir] [repeats] [kill_repeats]
#   env: MISSION (default examples/missions/scenario2_mspddp.json), CONCURRENCY ("1 8": single and
#        rr runs), KILL_C (concurrency of the kill runs, 8), CALLS (bound of a single/rr run,
#        15000), DURATION_S (6), KILL_DURATION_S (8), KILL_AFTER_S (3, into the measured phase),
#        WARMUP (300), WORKERS (per server, 1), LONG_MISSION (examples/missions/zigzag_100.json;
#        empty: skip), THROTTLE_TOKENS (10; empty: skip that case), OMIT_TRAJECTORY (1: every run's results without their trajectory points),
#        JOBS (build jobs, 1; the build runs under nice -n 19), OUT (results file,
#        default <build_dir>/load_cluster/results.jsonl)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/server_port.sh
source "${root}/scripts/server_port.sh"
build="${1:-${root}/build}"
repeats="${2:-3}"
kill_repeats="${3:-2}"
mission="${MISSION:-${root}/examples/missions/scenario2_mspddp.json}"
concurrency="${CONCURRENCY:-1 8}"
kill_c="${KILL_C:-8}"
calls="${CALLS:-15000}"
duration_s="${DURATION_S:-6}"
kill_duration_s="${KILL_DURATION_S:-8}"
kill_after_s="${KILL_AFTER_S:-3}"
warmup="${WARMUP:-300}"
workers="${WORKERS:-1}"
long_mission="${LONG_MISSION-${root}/examples/missions/zigzag_100.json}"
jobs="${JOBS:-1}"
work="${build}/load_cluster"
out="${OUT:-${work}/results.jsonl}"
kill_calls=1000000  # the kill runs are bounded by KILL_DURATION_S; this only caps them

cmake -S "${root}" -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
nice -n 19 cmake --build "${build}" -j "${jobs}" --target mspddp-server bench_load
mkdir -p "${work}"
: >"${out}"
: >"${work}/bench_load.log"
echo "== $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; load before: \
$(cut -d' ' -f1-3 /proc/loadavg); $(date -u '+%Y-%m-%d %H:%M:%S UTC')"

pids=()
ports=()
stop_servers() {
  local pid
  for pid in "${pids[@]}"; do
    kill -TERM "${pid}" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    # Bounded: a server that has not stopped 5 s after SIGTERM is killed.
    for _ in $(seq 50); do
      kill -0 "${pid}" 2>/dev/null || break
      sleep 0.1
    done
    kill -KILL "${pid}" 2>/dev/null || true
    wait "${pid}" 2>/dev/null || true
  done
  pids=()
  ports=()
}
trap stop_servers EXIT

# Starts three servers on ports the kernel picks and reads each port back from its log.
start_servers() {
  local tag="$1" i log port
  for i in 0 1 2; do
    log="${work}/server-${tag}-${i}.log"
    "${build}/bin/mspddp-server" --listen 127.0.0.1:0 --workers "${workers}" --max_queue 64 \
      --instance_id "node-${i}" >"${log}" 2>&1 &
    pids+=("$!")
  done
  for i in 0 1 2; do
    log="${work}/server-${tag}-${i}.log"
    port="$(wait_for_port "${log}" "${pids[i]}")"
    ports+=("${port}")
  done
  echo "== servers (${tag}): 127.0.0.1:${ports[0]} 127.0.0.1:${ports[1]} 127.0.0.1:${ports[2]}" \
    "(pids ${pids[*]}), ${workers} worker(s) each"
}

# A fourth server with 2 workers (pids[3], ports[3]) for the single-w2 runs.
start_w2_server() {
  local log="${work}/server-w2.log" port=""
  "${build}/bin/mspddp-server" --listen 127.0.0.1:0 --workers 2 --max_queue 64 \
    --instance_id node-w2 >"${log}" 2>&1 &
  pids+=("$!")
  port="$(wait_for_port "${log}" "${pids[3]}")"
  ports+=("${port}")
  echo "== server (2 workers): 127.0.0.1:${port} (pid ${pids[3]})"
}

cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat" 2>/dev/null || echo -1; }
now_ms() { echo $((${EPOCHREALTIME/./} / 1000)); }

# One bench_load run. Args: case label, concurrency, mission, progress_every, mode (single|w2|rr),
# retry (0: none, 1: the policy, N > 1: the policy with retryThrottling maxTokens N), kill (index of the server to SIGKILL, or -1), duration_s, calls.
run() {
  local label="$1" c="$2" run_mission="$3" progress="$4" mode="$5" retry="$6" victim="$7"
  local run_duration="$8" run_calls="$9"
  local json="${work}/run.json" log="${work}/run.log" target bench status=0 kill_ms=0 i
  local -a extra=() before=() after=()
  if [[ "${mode}" == single ]]; then
    target="127.0.0.1:${ports[0]}"
  elif [[ "${mode}" == w2 ]]; then
    target="127.0.0.1:${ports[3]}"
  else
    target="ipv4:127.0.0.1:${ports[0]},127.0.0.1:${ports[1]},127.0.0.1:${ports[2]}"
    extra+=(--lb_policy round_robin)
  fi
  ((retry >= 1)) && extra+=(--retry_unavailable)
  ((retry > 1)) && extra+=(--retry_max_tokens "${retry}")
  # The long mission's results without their trajectory points (as in docs/load.md's scaling runs).
  if [[ "${run_mission}" == "${long_mission}" || "${OMIT_TRAJECTORY:-0}" == 1 ]]; then
    extra+=(--omit_trajectory)
  fi
  for i in "${!pids[@]}"; do before+=("$(cpu_ticks "${pids[i]}")"); done
  rm -f "${json}"
  # timeout: a last bound on top of bench_load's own (calls, duration, 10 s call deadlines).
  timeout "$((run_duration * 2 + 60))" "${build}/bin/bench_load" --target "${target}" \
    --mission "${run_mission}" --concurrency "${c}" --calls "${run_calls}" \
    --duration_s "${run_duration}" --warmup "${warmup}" --progress_every "${progress}" \
    --label "${label}" --json="${json}" "${extra[@]}" >"${log}" 2>&1 &
  bench=$!
  if ((victim >= 0)); then
    # Wait (at most 30 s) for the measured phase, then kill one server KILL_AFTER_S into it.
    for _ in $(seq 300); do
      grep -q 'measured phase started' "${log}" && break
      kill -0 "${bench}" 2>/dev/null || break
      sleep 0.1
    done
    if grep -q 'measured phase started' "${log}"; then
      sleep "${kill_after_s}"
      kill_ms="$(now_ms)"
      kill -KILL "${pids[victim]}" 2>/dev/null || true
      wait "${pids[victim]}" 2>/dev/null || true
    else
      echo "load_cluster.sh: bench_load never reached its measured phase" >&2
    fi
  fi
  wait "${bench}" || status=$?
  for i in "${!pids[@]}"; do after+=("$(cpu_ticks "${pids[i]}")"); done
  cat "${log}" >>"${work}/bench_load.log"
  [[ -s "${json}" ]] || { cat "${log}" >&2; echo "load_cluster.sh: bench_load failed (exit \
${status})" >&2; exit 1; }
  printf '{"case": "%s", "kill_unix_ms": %s, "server_cpu_s": [%s], "run": %s}\n' "${label}" \
    "${kill_ms}" "$(awk -v hz="$(getconf CLK_TCK)" -v b="${before[*]}" -v a="${after[*]}" \
    'BEGIN{n = split(b, x); split(a, y); for (i = 1; i <= n; ++i) printf "%s%.3f", (i > 1 ? ", " : ""),
    (y[i] >= 0 ? (y[i] - x[i]) / hz : -1)}')" "$(cat "${json}")" >>"${out}"
  echo "${label} C=${c}: $(grep -o '"plans_per_s": *[0-9.]*' "${json}"), \
$(grep -o '"ok": *[0-9]*' "${json}") of $(grep -o '"calls": *[0-9]*' "${json}" | head -1)"
}

start_servers steady
[[ "${workers}" == 1 ]] && start_w2_server
for _ in $(seq "${repeats}"); do
  for c in ${concurrency}; do
    # Interleaved, so that the other load on these cores hits both alike.
    run single "${c}" "${mission}" 0 single 0 -1 "${duration_s}" "${calls}"
    if [[ "${workers}" == 1 ]]; then
      run single-w2 "${c}" "${mission}" 0 w2 0 -1 "${duration_s}" "${calls}"
    fi
    run rr "${c}" "${mission}" 0 rr 0 -1 "${duration_s}" "${calls}"
  done
done
stop_servers

kill_run() {
  local label="$1" run_mission="$2" progress="$3" retry="$4"
  start_servers "${label// /_}"
  run "${label}" "${kill_c}" "${run_mission}" "${progress}" rr "${retry}" 1 "${kill_duration_s}" \
    "${kill_calls}"
  stop_servers
}
for _ in $(seq "${kill_repeats}"); do
  kill_run "kill" "${mission}" 0 0
  kill_run "kill+retry" "${mission}" 0 1
  if [[ -n "${THROTTLE_TOKENS-10}" ]]; then
    kill_run "kill+retry, throttled" "${mission}" 0 "${THROTTLE_TOKENS-10}"
  fi
  if [[ -n "${long_mission}" ]]; then
    kill_run "long kill+retry, progress off" "${long_mission}" 0 1
    kill_run "long kill+retry, progress every 1" "${long_mission}" 1 1
  fi
done

echo "== load after: $(cut -d' ' -f1-3 /proc/loadavg) (other processes share these cores)"
echo
echo "== summary (medians; results in ${out})"
python3 - "${out}" <<'EOF'
import json, statistics, sys
from collections import defaultdict

rows = [json.loads(line) for line in open(sys.argv[1])]
groups = defaultdict(list)
for row in rows:
    groups[(row["case"], row["run"]["concurrency"])].append(row)

def med(rs, field):
    return statistics.median(r["run"][field] for r in rs)

print(f"{'case':<36} {'C':>2} {'runs':>4} {'plans/s':>8} {'p50_ms':>7} {'p99_ms':>7} "
      f"{'max_ms':>7} {'failed':>6}  server CPU s (median per server)")
for (case, c), rs in groups.items():
    failed = sum(r["run"]["calls"] - r["run"]["ok"] for r in rs)
    cpu = [statistics.median(r["server_cpu_s"][i] for r in rs)
           for i in range(len(rs[0]["server_cpu_s"]))]
    print(f"{case:<36} {c:>2} {len(rs):>4} {med(rs, 'plans_per_s'):>8.0f} "
          f"{med(rs, 'p50_ms'):>7.3f} {med(rs, 'p99_ms'):>7.3f} {med(rs, 'max_ms'):>7.1f} "
          f"{failed:>6}  {' / '.join(f'{x:.2f}' for x in cpu)}")

def kill_cost(row):
    r = row["run"]
    width = r["bucket_ms"]
    kill_ms = row["kill_unix_ms"] - r["start_unix_ms"]
    ok, bad = r["series_ok"], r["series_failed"]
    k = int(kill_ms // width)
    # Throughput before the kill: median of the whole buckets before the kill's bucket.
    base = statistics.median(ok[1:k]) if k > 1 else (ok[0] if ok else 0)
    # After: the median of the whole buckets from 500 ms after the kill's bucket (two servers left).
    last = len(ok) - 1
    after = statistics.median(ok[k + 5:last]) if last > k + 5 else base
    goal = 0.9 * min(base, after)
    # Throughput back: the first bucket from the kill's on with at least 90 % of the lower of the
    # two (the last, partial bucket not counted); reported as its end, so to within a bucket.
    rec = None
    for b in range(k, last):
        if ok[b] >= goal:
            rec = b
            break
    lost = (sum(max(0, min(base, after) - ok[b]) for b in range(k, rec + 1))
            if rec is not None else None)
    return dict(kill_ms=kill_ms, base=base * 1000 / width, after=after * 1000 / width,
                first=r["first_failure_ms"] - kill_ms if r["first_failure_ms"] >= 0 else None,
                last=r["last_failure_ms"] - kill_ms if r["last_failure_ms"] >= 0 else None,
                recovered=(rec + 1) * width - kill_ms if rec is not None else None,
                lost=lost, failed=r["calls"] - r["ok"],
                codes={k: v for k, v in r["by_rpc_code"].items() if k != "OK"},
                after_message=r["failed_after_message"],
                failed_latency=r["failed_latency_ms"],
                errors=r["by_error"],
                around=[f"{ok[b]}/{bad[b]}" for b in range(max(0, k - 1), min(last, k + 4))])

def fmt(x, unit=" ms"):
    return "-" if x is None else f"{x:.0f}{unit}"

print()
print("== the kill (times from the SIGKILL; first/last: the failed calls' ends; throughput back: "
      "end of the first bucket with >= 90 % of the throughput before or after, whichever is "
      "lower; then ok/failed per bucket from one before the "
      f"kill's; buckets of {rows[-1]['run']['bucket_ms']} ms; server CPU -1 = killed)")
for row in rows:
    if row["kill_unix_ms"] == 0:
        continue
    k = kill_cost(row)
    print(f"{row['case']:<36} kill at {k['kill_ms']:.0f} ms: failed {k['failed']} "
          f"{k['codes'] or ''} first {fmt(k['first'])} last {fmt(k['last'])} "
          f"throughput back <= {fmt(k['recovered'])} ({k['base']:.0f} plans/s before, "
          f"{k['after']:.0f} after; "
          f"lost in the dip ~{fmt(k['lost'], ' plans')})  {' '.join(k['around'])}")
    for message, count in k["errors"].items():
        print(f"{'':<38}{count} x {message}")
    if k["failed"]:
        print(f"{'':<38}{k['after_message']} of them after a first PlanEvent; their latencies: "
              f"{' '.join(f'{x:.1f}' for x in k['failed_latency'])} ms")
EOF
