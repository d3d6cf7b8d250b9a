#!/usr/bin/env python3
"""Scenario 2 from outside, one call at a time, with the Python client (issue 19).

Starts mspddp-server on 127.0.0.1 (a port the kernel picks, read from its log), makes --calls
PlanTrajectory calls one after another with mspddp_planner (the installed package), and prints
the medians of the server's own PlanResult.solve_time_ms, of the call as the client sees it, and
of the difference, plus the server's CPU per call (from /proc). Measures; asserts nothing.
Bounded: --calls calls, each with a 10 s deadline, and --duration_s in all.

  python3 bench/python/solve_time.py --server build/bin/mspddp-server \
      --mission examples/missions/scenario2_mspddp.json [--calls 2000] [--workers 1]
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import threading
import time

from mspddp_planner import Planner, load_request


def cpu_s(pid):
    """User + system CPU seconds of a process, from /proc/PID/stat."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def start_server(binary, workers):
    proc = subprocess.Popen([binary, "--listen=127.0.0.1:0", f"--workers={workers}"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    port = []
    found = threading.Event()

    def drain():  # keeps reading, so that the server never blocks on its log
        for line in proc.stdout:
            match = re.search(r"listening on \S+ port (\d+)", line)
            if match and not port:
                port.append(int(match.group(1)))
                found.set()

    threading.Thread(target=drain, daemon=True).start()
    if not found.wait(timeout=30):
        proc.kill()
        sys.exit("solve_time: mspddp-server did not report its port")
    return proc, port[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", required=True)
    parser.add_argument("--mission", required=True)
    parser.add_argument("--calls", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=200)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--duration_s", type=float, default=120.0)
    args = parser.parse_args()

    request = load_request(args.mission)
    request.progress_every = 2**32 - 1  # progress off (0 is the server's default: every one)
    proc, port = start_server(args.server, args.workers)
    solve_ms, call_ms = [], []
    try:
        with Planner(f"127.0.0.1:{port}") as planner:
            planner.wait_ready()
            for _ in range(args.warmup):
                planner.plan(request, timeout_s=10)
            cpu_before = cpu_s(proc.pid)
            ended_by = time.monotonic() + args.duration_s
            for _ in range(args.calls):
                if time.monotonic() > ended_by:
                    break
                started = time.perf_counter()
                result = planner.plan(request, timeout_s=10)
                call_ms.append((time.perf_counter() - started) * 1e3)
                solve_ms.append(result.solve_time_ms)
            server_cpu_ms = (cpu_s(proc.pid) - cpu_before) * 1e3
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    calls = len(call_ms)
    outside = [c - s for c, s in zip(call_ms, solve_ms)]
    print(f"calls {calls}, workers {args.workers}, mission {os.path.basename(args.mission)}")
    print(f"solve_time_ms median {statistics.median(solve_ms):.4f} "
          f"(p10 {statistics.quantiles(solve_ms, n=10)[0]:.4f}, "
          f"p90 {statistics.quantiles(solve_ms, n=10)[-1]:.4f})")
    print(f"call, client side, median {statistics.median(call_ms):.4f} ms; "
          f"call - solve median {statistics.median(outside):.4f} ms")
    print(f"server CPU per call {server_cpu_ms / calls:.4f} ms")


if __name__ == "__main__":
    main()
