#!/usr/bin/python3
"""Ground-station style client test: plans the paper's scenario 2 against a running mspddp-server.

Generates Python stubs from the proto with protoc + grpc_python_plugin (Debian's
protobuf-compiler-grpc) into --out, starts the built server on a free loopback port (the server
picks it: --listen=127.0.0.1:0, and logs it), checks health, plans the mission file (a PlanRequest
in protobuf JSON), checks a bad request's BadRequest detail, then stops the server with SIGTERM.
Runs with Debian's /usr/bin/python3 (python3-grpcio, python3-protobuf).
"""

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

PAPER_DURATIONS_S = (15.503, 16.634, 16.659)  # REPRODUCTION.md, scenario 2 (MSPDDP)


def generate_stubs(proto_root, third_party, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    # grpc/health/v1 would generate a Python package "grpc.health" that the installed grpcio
    # package hides; like grpcio-health-checking, compile it as grpc_health/v1 (same proto package).
    health_dir = os.path.join(out_dir, "src", "grpc_health", "v1")
    os.makedirs(health_dir, exist_ok=True)
    shutil.copy(os.path.join(third_party, "grpc", "health", "v1", "health.proto"), health_dir)
    protos = ["mspddp/planner/v1/planner.proto", "google/rpc/status.proto",
              "google/rpc/error_details.proto", "grpc_health/v1/health.proto"]
    subprocess.run(
        ["protoc", "-I", proto_root, "-I", third_party, "-I", os.path.join(out_dir, "src"),
         "-I", "/usr/include", "--python_out=" + out_dir, "--grpc_python_out=" + out_dir,
         "--plugin=protoc-gen-grpc_python=/usr/bin/grpc_python_plugin"] + protos,
        check=True)
    sys.path.insert(0, out_dir)


class Server:
    """The built mspddp-server on 127.0.0.1 with a port of the kernel's choosing."""

    def __init__(self, binary):
        self.proc = subprocess.Popen(
            # Both flag spellings: --max-queue (dashes) and --progress_every (absl's own).
            [binary, "--listen=127.0.0.1:0", "--workers=1", "--grace=5", "--max-queue=3",
             "--progress_every=1", "--max-waypoints=50"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.port = None
        self.lines = []
        found = threading.Event()

        def drain():  # keep reading so that the server's log never blocks it
            for line in self.proc.stdout:
                self.lines.append(line.rstrip())
                match = re.search(r"listening on \S+ port (\d+)", line)
                if match and self.port is None:
                    self.port = int(match.group(1))
                    found.set()
            found.set()

        self.reader = threading.Thread(target=drain, daemon=True)
        self.reader.start()
        if not found.wait(timeout=60) or self.port is None:
            self.proc.kill()
            raise RuntimeError("server did not report its port:\n" + "\n".join(self.lines))

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        code = self.proc.wait(timeout=60)
        self.reader.join(timeout=10)
        return code


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def plan(stub, request, pb):
    events = list(stub.PlanTrajectory(request, timeout=120))
    check(events, "no events")
    check(events[-1].WhichOneof("event") == "result", "the last event is not the result")
    iterations = [e.progress.iteration for e in events[:-1]]
    check(all(e.WhichOneof("event") == "progress" for e in events[:-1]), "non-progress event")
    check(iterations == sorted(set(iterations)), "progress iterations not increasing: %s"
          % iterations)
    return events[-1].result, len(iterations)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True)
    parser.add_argument("--proto-root", required=True)
    parser.add_argument("--third-party", required=True)
    parser.add_argument("--mission", required=True, help="scenario 2 as PlanRequest JSON")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()

    generate_stubs(args.proto_root, args.third_party, args.out)
    import grpc
    from google.protobuf import json_format
    from google.rpc import error_details_pb2, status_pb2
    from grpc_health.v1 import health_pb2, health_pb2_grpc
    from mspddp.planner.v1 import planner_pb2 as pb
    from mspddp.planner.v1 import planner_pb2_grpc

    server = Server(args.server)
    try:
        channel = grpc.insecure_channel("127.0.0.1:%d" % server.port,
                                        options=[("grpc.max_receive_message_length", -1)])
        grpc.channel_ready_future(channel).result(timeout=30)
        health = health_pb2_grpc.HealthStub(channel)
        reply = health.Check(health_pb2.HealthCheckRequest(service=""), timeout=10)
        check(reply.status == health_pb2.HealthCheckResponse.SERVING, "not SERVING")

        stub = planner_pb2_grpc.TrajectoryPlannerStub(channel)
        info = stub.GetServerInfo(pb.GetServerInfoRequest(), timeout=10)
        check(info.workers == 1 and info.version, "server info: %s" % info)
        check(info.limits.max_queue == 3 and info.limits.max_waypoints == 50,
              "flags not applied: %s" % info)

        with open(args.mission) as f:
            request = json_format.Parse(f.read(), pb.PlanRequest())
        request.progress_every = 1
        result, progress_events = plan(stub, request, pb)
        check(result.status == pb.PLAN_STATUS_CONVERGED, "status %d" % result.status)
        durations = [s.duration_s for s in result.segments]
        check(len(durations) == 3, "segments: %s" % durations)
        for got, want in zip(durations, PAPER_DURATIONS_S):
            check(abs(got - want) <= 1e-3, "durations %s, want %s" % (durations, PAPER_DURATIONS_S))
        check(len(result.trajectory) > 0, "empty trajectory")
        # What a ground station checks before upload: every waypoint and the goal met.
        check(len(result.waypoint_results) == 3 and all(w.met for w in result.waypoint_results),
              "waypoint_results: %s" % list(result.waypoint_results))
        print("scenario 2 via RPC: durations_s=%s cost=%.6f iterations=%d progress_events=%d"
              % (["%.4f" % d for d in durations], result.cost, result.iterations,
                 progress_events))

        # What a ground station uploads: every 30th point of each segment, or none at all.
        request.progress_every = 0
        request.trajectory_stride = 30
        thinned, _ = plan(stub, request, pb)
        check(len(thinned.trajectory) == 3 * 6 + 1, "stride 30: %d points" % len(thinned.trajectory))
        first = thinned.trajectory[6]
        check(abs(first.x_m - 8) < 1e-9 and abs(first.heading_deg - 60) < 1e-9,
              "segment 1 does not start at waypoint 1: %s" % first)
        request.omit_trajectory = True
        bare, _ = plan(stub, request, pb)
        check(len(bare.trajectory) == 0 and len(bare.segments) == 3, "omit_trajectory: %s" % bare)
        print("trajectory_stride 30: %d points; omit_trajectory: %d points"
              % (len(thinned.trajectory), len(bare.trajectory)))

        # A bad request: INVALID_ARGUMENT, with the field path in a google.rpc.BadRequest.
        request.waypoints[1].pose.x_m = float("nan")
        try:
            list(stub.PlanTrajectory(request, timeout=30))
            check(False, "a NaN waypoint was accepted")
        except grpc.RpcError as error:
            check(error.code() == grpc.StatusCode.INVALID_ARGUMENT, "code %s" % error.code())
            details = dict(error.trailing_metadata()).get("grpc-status-details-bin")
            check(details is not None, "no error details")
            status = status_pb2.Status.FromString(details)
            bad = error_details_pb2.BadRequest()
            check(status.details[0].Unpack(bad), "detail is not a BadRequest")
            fields = [v.field for v in bad.field_violations]
            check(fields == ["waypoints[1].pose.x_m"], "fields %s" % fields)
        channel.close()
    finally:
        code = server.stop()
    check(code == 0, "server exited with %d:\n%s" % (code, "\n".join(server.lines)))
    print("server stopped with SIGTERM, exit code 0")
    return 0


if __name__ == "__main__":
    sys.exit(main())
