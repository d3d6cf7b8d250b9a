#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan+UBSan) and runs each for SECONDS (default 30),
# seeded from examples/missions. Replays tests/fuzz/regressions/<target>/* first: a fixed crash
# stays fixed. Exits non-zero when a target finds a crash (reproducer under
# $BUILD_DIR/fuzz/artifacts/<target>/).
# Usage: scripts/fuzz.sh [SECONDS] [target...]   env: BUILD_DIR (default build-fuzz), JOBS (2),
#   FUZZ_CONFIGURE=0: use BUILD_DIR as already configured (e.g. scripts/test.sh's clang ASan build,
#   which links the targets with edge coverage only) instead of the full fuzzing build.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-30}
shift || true
TARGETS=("$@")
((${#TARGETS[@]})) || TARGETS=(fuzz_plan_request fuzz_mission_json)
BUILD_DIR=${BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-2}

if [ "${FUZZ_CONFIGURE:-1}" != 0 ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++-14 -DMSPDDP_FUZZ=ON -DMSPDDP_BUILD_TESTS=OFF \
    -DMSPDDP_BUILD_BENCH=OFF -DMSPDDP_WERROR=ON >/dev/null
fi
cmake --build "$BUILD_DIR" -j"$JOBS" --target "${TARGETS[@]}" fuzz_make_seeds

work="$BUILD_DIR/fuzz"
mkdir -p "$work"
# Seeds: the example missions as they are (JSON) and as binary PlanRequests.
mkdir -p "$work/seeds/fuzz_mission_json" "$work/seeds/fuzz_plan_request"
cp examples/missions/*.json "$work/seeds/fuzz_mission_json/"
"$BUILD_DIR/bin/fuzz_make_seeds" "$work/seeds/fuzz_plan_request" examples/missions/*.json

# Protobuf/gRPC are not instrumented: their allocations are fine, their leaks at exit are not ours.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for target in "${TARGETS[@]}"; do
  bin="$BUILD_DIR/bin/$target"
  regressions="tests/fuzz/regressions/$target"
  if compgen -G "$regressions/*" >/dev/null; then
    echo "fuzz: $target: replaying $regressions"
    "$bin" -runs=0 "$regressions"/* || status=1
  fi
  corpus="$work/corpus/$target"
  artifacts="$work/artifacts/$target/"
  mkdir -p "$corpus" "$artifacts"
  dict=()
  [ -f "tests/fuzz/$target.dict" ] && dict=(-dict="tests/fuzz/$target.dict")
  echo "fuzz: $target for ${SECONDS_PER_TARGET} s"
  if ! "$bin" "$corpus" "$work/seeds/$target" "${dict[@]}" -max_total_time="$SECONDS_PER_TARGET" \
      -timeout=30 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
      -artifact_prefix="$artifacts" 2>"$work/$target.log"; then
    echo "fuzz: $target FOUND A CRASH (see $work/$target.log and $artifacts)"
    tail -40 "$work/$target.log"
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/$target.log" | sed "s/^/fuzz: $target: /"
done
exit $status
