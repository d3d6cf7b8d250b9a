#!/usr/bin/env bash
# Runs every test: installs what is missing (apt), builds, runs ctest, in four stages:
#   normal  GCC Release build (warnings are errors), every test and the benchmarks' build
#   asan    clang ASan+UBSan build of every test (leaks are errors)
#   tsan    clang TSan build of the service's tests (server, client, deploy, reliability)
#   fuzz    a short run of each libFuzzer target (scripts/fuzz.sh, in the ASan build), regressions
#           replayed first
# Idempotent; quick when nothing changed. Usage: scripts/test.sh [ctest args...] (the ctest args
# apply to every stage, e.g. -R server). Env: MSPDDP_STAGES (default "normal asan tsan fuzz"),
# BUILD_DIR, ASAN_BUILD_DIR, TSAN_BUILD_DIR, MSPDDP_FUZZ_SECONDS (per target, default 20).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
ASAN_BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
TSAN_BUILD_DIR=${TSAN_BUILD_DIR:-build-tsan}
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

STAGES=" ${MSPDDP_STAGES:-normal asan tsan fuzz} "
want() { [[ "$STAGES" == *" $1 "* ]]; }

if want normal; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMSPDDP_WERROR=ON >/dev/null
  cmake --build "$BUILD_DIR" -j"$JOBS"
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 --timeout 300 "$@"
  stage_done normal
fi

# Sanitized builds: RelWithDebInfo, clang-14. Tests divide the steps of their deliberately slow
# solves by kSanitizerSlowdown (tests/support/server_util.h), so they last as long as in the
# normal build.
sanitized_build() {  # dir, sanitizer, targets...
  local dir=$1 sanitizer=$2
  shift 2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
    -DMSPDDP_WERROR=ON -DMSPDDP_SANITIZE="$sanitizer" -DMSPDDP_BUILD_BENCH=OFF >/dev/null
  if (($#)); then
    cmake --build "$dir" -j"$JOBS" --target "$@"
  else
    cmake --build "$dir" -j"$JOBS"
  fi
}

if want asan; then
  # Every test (no benchmarks, hence no Ipopt peer tests). The suppressions name third-party
  # frames only. A 64 MiB quarantine (256 by default) keeps the RSS checks of the load tests
  # meaningful while still catching use after free.
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:quarantine_size_mb=64
  export LSAN_OPTIONS=suppressions=$PWD/tests/reliability/lsan.supp:print_suppressions=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  sanitized_build "$ASAN_BUILD_DIR" address
  ctest --test-dir "$ASAN_BUILD_DIR" --output-on-failure -j2 --timeout 600 "$@"
  stage_done asan
fi

if want tsan; then
  # The service's tests (threads live there) and the core's one threaded test (the segment-parallel
  # solve, core/parallel_help.h), built alone.
  # ignore_noninstrumented_modules: memcpy/free called inside Debian's uninstrumented gRPC and
  # Abseil are not checked (their other accesses are invisible to TSan anyway); tsan.supp lists
  # the rest, third-party frames only.
  export TSAN_OPTIONS="suppressions=$PWD/tests/reliability/tsan.supp:halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1"
  tsan_targets=(mspddp-server mspddp-client core_parallel_solve_test)
  for area in server client deploy reliability; do
    for t in tests/"$area"/*_test.cc; do
      t=$(basename "$t" .cc)
      [[ "$t" == "${area}_"* ]] || t="${area}_$t"  # the targets are named <area>_<file>
      tsan_targets+=("$t")
    done
  done
  sanitized_build "$TSAN_BUILD_DIR" thread "${tsan_targets[@]}"
  ctest --test-dir "$TSAN_BUILD_DIR" --output-on-failure -j2 --timeout 600 \
    -R '^(server|client|deploy|reliability|core\.ParallelSolveTest)' -E '^deploy_check_manifests$' \
    "$@"
  stage_done tsan
fi

if want fuzz; then
  # In the ASan build (it links the fuzz targets with edge coverage): no third build. For long
  # runs with full coverage instrumentation, scripts/fuzz.sh SECONDS (its own build).
  sanitized_build "$ASAN_BUILD_DIR" address fuzz_plan_request fuzz_mission_json fuzz_make_seeds
  BUILD_DIR=$ASAN_BUILD_DIR FUZZ_CONFIGURE=0 JOBS=$JOBS ./scripts/fuzz.sh "${MSPDDP_FUZZ_SECONDS:-20}"
  stage_done fuzz
fi
