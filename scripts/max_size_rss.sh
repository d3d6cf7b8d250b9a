#!/usr/bin/env bash
# The server's resident memory around two max-size plans at once (docs/security.md, item 8): 19
# waypoints of examples/missions/zigzag_30.json x 100 000 steps = 2 000 000 steps each with their
# whole trajectories, 3 iterations, both read normally by mspddp-client, against a 2-worker
# mspddp-server on 127.0.0.1. Prints RSS before, the peak (VmHWM) and RSS after, from /proc.
# Usage: scripts/max_size_rss.sh [SERVER_BINARY] [PORT]   (defaults: build/bin/mspddp-server 47311)
set -euo pipefail
cd "$(dirname "$0")/.."
server=${1:-build/bin/mspddp-server}
port=${2:-47311}
client=build/bin/mspddp-client
mission=$(mktemp --suffix=.json)
python3 - "$mission" <<'PY'
import json, sys
m = json.load(open("examples/missions/zigzag_30.json"))
m["waypoints"] = m["waypoints"][:19]
m["options"]["steps_per_segment"] = 100000
m["options"]["max_iterations"] = 3
json.dump(m, open(sys.argv[1], "w"))
PY
"$server" --listen=127.0.0.1:"$port" --workers=2 --log_level=warn &
pid=$!
trap 'kill -TERM $pid 2>/dev/null || true; rm -f "$mission"' EXIT
sleep 1.5
field() { awk -v key="$1:" '$1 == key { print int($2 / 1024) }' /proc/$pid/status; }
echo "RSS before: $(field VmRSS) MiB"
for _ in 1 2; do
  timeout 600 "$client" plan --server 127.0.0.1:"$port" --mission "$mission" --output /dev/null \
    --progress none >/dev/null 2>&1 &
done
wait %2 %3 || true  # exit 1: not converged in 3 iterations, the result is read all the same
echo "peak RSS: $(field VmHWM) MiB; RSS after both results were read: $(field VmRSS) MiB"
