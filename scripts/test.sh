#!/usr/bin/env bash
# Runs every test: installs what is missing (apt), builds, runs ctest. Idempotent; quick when
# nothing changed. Usage: scripts/test.sh [ctest args...] (the ctest args apply to the normal run).
# MSPDDP_SANITIZERS=1 adds the same tests under ASan+UBSan, the server and reliability tests under
# TSan, and a short fuzz run of each libFuzzer target. These stages are not yet green (the TSan
# stage reports races inside Debian's uninstrumented gRPC/Abseil; one server test times out under
# ASan) and together take longer than CI allows, so CI runs the normal stage only.
# Env: BUILD_DIR, ASAN_BUILD_DIR, TSAN_BUILD_DIR, FUZZ_BUILD_DIR; MSPDDP_FUZZ_SECONDS (per
# target, default 20).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
ASAN_BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
TSAN_BUILD_DIR=${TSAN_BUILD_DIR:-build-tsan}
FUZZ_BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=$(nproc)
started=$(date +%s)
stage_started=$started
# CPU seconds of this shell's finished children (cutime + cstime in /proc/PID/stat).
cpu_s() { awk -v hz="$(getconf CLK_TCK)" '{ sub(/.*\) /, ""); print int(($14 + $15) / hz) }' /proc/$$/stat; }
stage_cpu=$(cpu_s)
# Wall time, and CPU time (builds and tests' children): on a shared machine the CPU time over the
# core count estimates an idle CI machine's wall time.
stage_done() {
  local now cpu
  now=$(date +%s)
  cpu=$(cpu_s)
  echo "test.sh: stage '$1' took $((now - stage_started)) s wall, $((cpu - stage_cpu)) s CPU" \
    "(total $((now - started)) s)"
  stage_started=$now
  stage_cpu=$cpu
}

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMSPDDP_WERROR=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$JOBS"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 --timeout 300 "$@"
stage_done normal
[ "${MSPDDP_SANITIZERS:-0}" = 1 ] || exit 0

# ASan+UBSan: every test (no benchmarks, hence no Ipopt peer tests). Leaks are errors; the
# suppressions name third-party frames only.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export LSAN_OPTIONS=suppressions=$PWD/tests/reliability/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cmake -S . -B "$ASAN_BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMSPDDP_WERROR=ON \
  -DMSPDDP_SANITIZE=address -DMSPDDP_BUILD_BENCH=OFF >/dev/null
cmake --build "$ASAN_BUILD_DIR" -j"$JOBS"
ctest --test-dir "$ASAN_BUILD_DIR" --output-on-failure -j2 --timeout 900
stage_done asan

# TSan: the service's tests only (threads live there), built alone to save time.
# ignore_noninstrumented_modules: memcpy/free called from Debian's uninstrumented gRPC and abseil
# are not checked (their other accesses are invisible to TSan anyway).
export TSAN_OPTIONS="suppressions=$PWD/tests/reliability/tsan.supp:halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1"
cmake -S . -B "$TSAN_BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMSPDDP_WERROR=ON \
  -DMSPDDP_SANITIZE=thread -DMSPDDP_BUILD_BENCH=OFF >/dev/null
tsan_targets=(mspddp-server mspddp-client server_plan_test server_control_test
  server_validate_test)
for t in tests/reliability/*_test.cc; do tsan_targets+=("reliability_$(basename "$t" .cc)"); done
cmake --build "$TSAN_BUILD_DIR" -j"$JOBS" --target "${tsan_targets[@]}"
ctest --test-dir "$TSAN_BUILD_DIR" --output-on-failure -j2 --timeout 900 -R '^(server|reliability)\.'
stage_done tsan

BUILD_DIR=$FUZZ_BUILD_DIR JOBS=$JOBS ./scripts/fuzz.sh "${MSPDDP_FUZZ_SECONDS:-20}"
stage_done fuzz
