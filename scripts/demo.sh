#!/usr/bin/env bash
# The main job: installs what is missing, builds, plans the paper's scenario 2 with the planner
# embedded (MSPDDP and MSDDP), prints durations and defects next to the paper's, writes a plot.
# Idempotent; quick when nothing changed.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target mspddp-client mspddp-server
mkdir -p out
"$BUILD_DIR"/bin/mspddp-client demo --embedded --mission examples/missions/scenario2_mspddp.json \
  --svg out/scenario2.svg --output out/scenario2_result.json
