#!/usr/bin/env bash
# Builds and runs the benchmarks (not part of the tests): bench_solver (core solver: scenario 2,
# scaling in steps per segment and waypoints, allocations) and bench_peer (core vs Ipopt, medians
# side by side) and bench_convert (the service's per-call message work). Usage:
#   scripts/bench.sh [build_dir] [solver|peer|convert|all] [extra benchmark flags...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-${root}/build}"
which="${2:-all}"
shift $(( $# > 2 ? 2 : $# ))
cmake -S "${root}" -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=()
[[ "${which}" == solver || "${which}" == all ]] && targets+=(bench_solver)
[[ "${which}" == convert || "${which}" == all ]] && targets+=(bench_convert)
if [[ "${which}" == peer || "${which}" == all ]]; then
  if pkg-config --exists ipopt; then
    targets+=(bench_peer)
  else
    echo "bench.sh: Ipopt not found (scripts/setup.sh installs it); bench_peer not built" >&2
  fi
fi
((${#targets[@]})) || { echo "bench.sh: nothing to run for '${which}'" >&2; exit 2; }
cmake --build "${build}" -j 2 --target "${targets[@]}"
# Reference BLAS and sequential MUMPS are single-threaded; keep any other BLAS so too.
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
for target in "${targets[@]}"; do
  echo "== ${target}"
  "${build}/bin/${target}" "$@"
done
