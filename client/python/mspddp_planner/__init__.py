"""Python client of mspddp-server (the mspddp.planner.v1.TrajectoryPlanner gRPC service).

    from mspddp_planner import Planner, PlanError, load_request

    with Planner("127.0.0.1:50051") as planner:
        result = planner.plan(load_request("examples/missions/scenario2_mspddp.json"),
                              on_progress=lambda p: print(p.iteration, p.cost), timeout_s=30)
        print([s.duration_s for s in result.segments])

The generated messages are in mspddp_planner.pb (planner.proto), and the most used are
re-exported here. Stubs are generated at build time (generate_stubs.py) into mspddp_planner._gen.
"""
try:
    from mspddp_planner._gen.mspddp.planner.v1 import planner_pb2 as pb
except ImportError as error:  # a source checkout without generated stubs
    raise ImportError("mspddp_planner's generated stubs are missing: install the package "
                      "(pip install client/python) or run client/python/generate_stubs.py "
                      f"({error})") from error

from mspddp_planner.client import (STATUS_DETAILS_KEY, FieldViolation, PlanError, Planner,
                                   bad_request_violations, decode_status_details, load_request,
                                   plan_error_from_rpc)

PlanRequest = pb.PlanRequest
PlanResult = pb.PlanResult
PlanEvent = pb.PlanEvent
Progress = pb.Progress
Pose2D = pb.Pose2D
Waypoint = pb.Waypoint
Vehicle = pb.Vehicle
SolverOptions = pb.SolverOptions
ServerInfo = pb.ServerInfo

__version__ = "0.1.0"

__all__ = [
    "Planner", "PlanError", "FieldViolation", "load_request", "decode_status_details",
    "bad_request_violations", "plan_error_from_rpc", "STATUS_DETAILS_KEY", "pb",
    "PlanRequest", "PlanResult", "PlanEvent", "Progress", "Pose2D", "Waypoint", "Vehicle",
    "SolverOptions", "ServerInfo",
]
