"""mspddp_planner against real mspddp-server processes on 127.0.0.1."""
import math
import os
import socket
import time

import grpc
import pytest

import mspddp_planner as mp
from mspddp_planner import PlanError, Planner, pb

# REPRODUCTION.md, scenario 2 (MSPDDP): the paper's segment durations.
PAPER_DURATIONS_S = (15.503, 16.634, 16.659)


def scenario2(missions_dir):
    return mp.load_request(os.path.join(missions_dir, "scenario2_mspddp.json"))


def long_request(missions_dir):
    """A solve that runs for seconds (about 8 s on the shared 2-core machine): a waypoint 1.4e6 m
    away, 90 000 steps per segment."""
    request = scenario2(missions_dir)
    request.request_id = "long"
    request.waypoints[1].pose.x_m = 1e6
    request.waypoints[1].pose.y_m = 1e6
    request.options.steps_per_segment = 90000
    request.options.max_iterations = 100000
    request.progress_every = 1
    return request


def free_loopback_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_plan_reports_progress_then_returns_the_result(plain_server, missions_dir):
    request = scenario2(missions_dir)
    request.progress_every = 1
    progress = []
    with Planner(plain_server.target) as planner:
        result = planner.plan(request, on_progress=progress.append, timeout_s=60)
    assert isinstance(result, pb.PlanResult)
    assert result.status == pb.PLAN_STATUS_CONVERGED, result.message
    durations = [s.duration_s for s in result.segments]
    assert len(durations) == len(PAPER_DURATIONS_S)
    for got, want in zip(durations, PAPER_DURATIONS_S):
        assert abs(got - want) <= 1e-3, (durations, PAPER_DURATIONS_S)
    assert result.request_id == "scenario2-mspddp"
    assert len(result.waypoint_results) == 3 and all(w.met for w in result.waypoint_results)
    # Progress: Progress messages, iterations increasing, none past the result's.
    assert progress, "on_progress was never called"
    assert all(isinstance(p, pb.Progress) for p in progress)
    iterations = [p.iteration for p in progress]
    assert iterations == sorted(set(iterations)), iterations
    assert iterations[-1] <= result.iterations
    assert all(len(p.segment_durations_s) == 3 for p in progress)


def test_nan_start_x_raises_plan_error_with_the_field_violation(plain_server, missions_dir):
    request = scenario2(missions_dir)
    request.start.x_m = float("nan")
    with Planner(plain_server.target) as planner:
        with pytest.raises(PlanError) as caught:
            planner.plan(request, timeout_s=30)
    error = caught.value
    assert error.code == grpc.StatusCode.INVALID_ARGUMENT
    assert error.fields == ["start.x_m"]
    assert error.field_violations[0].description, "the violation says nothing"
    assert error.status is not None and error.status.code == grpc.StatusCode.INVALID_ARGUMENT.value[0]
    assert "start.x_m" in str(error) and "INVALID_ARGUMENT" in str(error)


def test_every_violation_is_reported(plain_server, missions_dir):
    request = scenario2(missions_dir)
    request.waypoints[1].pose.heading_deg = float("inf")
    request.options.tolerance = -1
    with Planner(plain_server.target) as planner:
        with pytest.raises(PlanError) as caught:
            planner.plan(request, timeout_s=30)
    assert caught.value.code == grpc.StatusCode.INVALID_ARGUMENT
    assert set(caught.value.fields) == {"waypoints[1].pose.heading_deg", "options.tolerance"}


def test_a_limit_of_the_server_names_its_field(plain_server, missions_dir):
    request = scenario2(missions_dir)  # the server takes at most 50 waypoints (--max_waypoints)
    del request.waypoints[:]
    for i in range(51):
        request.waypoints.add().pose.CopyFrom(pb.Pose2D(x_m=10 * (i + 1), y_m=0, heading_deg=0))
    with Planner(plain_server.target) as planner:
        with pytest.raises(PlanError) as caught:
            planner.plan(request, timeout_s=30)
    assert caught.value.code == grpc.StatusCode.INVALID_ARGUMENT
    assert caught.value.fields == ["waypoints"]


def test_server_info_and_health(plain_server):
    with Planner(plain_server.target) as planner:
        planner.wait_ready(timeout_s=10)
        assert planner.health() == "SERVING"
        info = planner.server_info()
    assert isinstance(info, pb.ServerInfo)
    assert info.workers == 2 and info.limits.max_waypoints == 50, info
    assert pb.ALGORITHM_MSPDDP in info.algorithms


def test_an_exception_in_on_progress_cancels_the_call(plain_server, missions_dir):
    class Stop(Exception):
        pass

    def stop(_progress):
        raise Stop()

    with Planner(plain_server.target) as planner:
        with pytest.raises(Stop) as caught:
            planner.plan(long_request(missions_dir), on_progress=stop, timeout_s=60)
        # `caught` keeps the traceback, and with it the call, alive: only an explicit cancel,
        # not the call's garbage collection, can end the solve below.
        assert caught.value.__traceback__ is not None
        # The server saw the cancel: the solve stops within an iteration and frees its worker
        # (bounded wait, far shorter than the solve left to run without the cancel).
        running = None
        for _ in range(40):
            running = planner.server_info().running_calls
            if running == 0:
                break
            time.sleep(0.05)
        assert running == 0, "the cancelled solve is still running"
        assert planner.plan(scenario2(missions_dir), timeout_s=60).status == \
            pb.PLAN_STATUS_CONVERGED


def test_deadline_raises_deadline_exceeded(plain_server, missions_dir):
    with Planner(plain_server.target) as planner:
        with pytest.raises(PlanError) as caught:
            planner.plan(long_request(missions_dir), timeout_s=0.3)
    assert caught.value.code == grpc.StatusCode.DEADLINE_EXCEEDED
    assert caught.value.field_violations == ()


def test_no_server_raises_unavailable(missions_dir):
    with Planner(f"127.0.0.1:{free_loopback_port()}") as planner:
        with pytest.raises(PlanError) as caught:
            planner.plan(scenario2(missions_dir), timeout_s=5)
    assert caught.value.code == grpc.StatusCode.UNAVAILABLE
    assert caught.value.status is None and caught.value.fields == []


def test_tls_plan(tls_server, certs, missions_dir):
    with Planner(tls_server.target, root_certificates=certs.read("ca.pem")) as planner:
        assert planner.tls
        assert planner.health() == "SERVING"
        result = planner.plan(scenario2(missions_dir), timeout_s=60)
    assert result.status == pb.PLAN_STATUS_CONVERGED
    # The certificate names localhost: checked against that name instead of the address.
    with Planner(tls_server.target, root_certificates=certs.read("ca.pem"),
                 server_name="localhost") as planner:
        assert planner.health() == "SERVING"


@pytest.mark.parametrize("how", ["plaintext", "other CA", "wrong server name"])
def test_tls_refuses_what_it_must(tls_server, certs, how):
    kwargs = {"plaintext": {},
              "other CA": {"root_certificates": certs.read("rogue_ca.pem")},
              "wrong server name": {"root_certificates": certs.read("ca.pem"),
                                    "server_name": "not-the-server.example"}}[how]
    with Planner(tls_server.target, **kwargs) as planner:
        with pytest.raises(PlanError) as caught:
            planner.health(timeout_s=5)
    assert caught.value.code == grpc.StatusCode.UNAVAILABLE, how


def test_mutual_tls(mtls_server, certs, missions_dir):
    with Planner(mtls_server.target, root_certificates=certs.read("ca.pem"),
                 private_key=certs.read("client.key"),
                 certificate_chain=certs.read("client.pem")) as planner:
        result = planner.plan(scenario2(missions_dir), timeout_s=60)
    assert result.status == pb.PLAN_STATUS_CONVERGED
    for key, chain in ((None, None), ("rogue_client.key", "rogue_client.pem")):
        with Planner(mtls_server.target, root_certificates=certs.read("ca.pem"),
                     private_key=key and certs.read(key),
                     certificate_chain=chain and certs.read(chain)) as planner:
            with pytest.raises(PlanError) as caught:
                planner.health(timeout_s=5)
        assert caught.value.code == grpc.StatusCode.UNAVAILABLE, chain


def test_bad_arguments_name_the_argument(certs):
    with pytest.raises(ValueError, match="target"):
        Planner("")
    with pytest.raises(ValueError, match="private_key and certificate_chain"):
        Planner("127.0.0.1:1", private_key=certs.read("client.key"))
    with pytest.raises(ValueError, match="root_certificates is not PEM"):
        Planner("127.0.0.1:1", root_certificates=certs.path("ca.pem"))
    with pytest.raises(TypeError, match="certificate_chain"):
        Planner("127.0.0.1:1", private_key=certs.read("client.key"), certificate_chain=42)
    with pytest.raises(ValueError, match="server_name needs TLS"):
        Planner("127.0.0.1:1", server_name="localhost")
    with Planner("127.0.0.1:1") as planner:
        with pytest.raises(TypeError, match="PlanRequest"):
            planner.plan({"start": {}})
        for bad in (0, -1, math.nan, math.inf, "5"):
            with pytest.raises(ValueError, match="timeout_s"):
                planner.plan(pb.PlanRequest(), timeout_s=bad)


def test_decoding_the_status_trailer():
    bad = mp.client.error_details_pb2.BadRequest()
    bad.field_violations.add(field="goal.y_m", description="is NaN")
    status = mp.client.status_pb2.Status(code=3, message="invalid PlanRequest")
    status.details.add().Pack(bad)
    trailers = (("other-bin", b"\x00"), (mp.STATUS_DETAILS_KEY, status.SerializeToString()))
    decoded = mp.decode_status_details(trailers)
    assert decoded == status
    assert mp.bad_request_violations(decoded) == [mp.FieldViolation("goal.y_m", "is NaN")]
    assert mp.decode_status_details(()) is None
    assert mp.decode_status_details(None) is None
    assert mp.decode_status_details(((mp.STATUS_DETAILS_KEY, b"\xff\xff\xff"),)) is None
    assert mp.bad_request_violations(mp.client.status_pb2.Status(code=3)) == []


def test_load_request_names_the_file_and_the_problem(tmp_path, missions_dir):
    request = scenario2(missions_dir)
    assert len(request.waypoints) == 2 and request.goal.y_m == 33
    bad = tmp_path / "bad.json"
    bad.write_text('{"start": {"x_m": 0}, "no_such_field": 1}')
    with pytest.raises(ValueError, match=r"bad\.json.*no_such_field"):
        mp.load_request(bad)


def test_health_proto_is_not_under_the_grpc_package():
    import grpc as grpcio
    health = mp.client.health_pb2
    assert health.__name__ == "mspddp_planner._gen.grpc_health.v1.health_pb2"
    # The wire name is the standard one, so servers and probes agree.
    assert health.DESCRIPTOR.package == "grpc.health.v1"
    assert not hasattr(grpcio, "health") or grpcio.health is not health


def test_the_readme_example_runs_as_written(plain_server, capsys):
    """The Python example of the repository's README.md, against the test server."""
    readme = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                          "README.md")
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    section = text[text.index("### From Python: the `mspddp_planner` package"):]
    code = section[section.index("```python\n") + len("```python\n"):]
    code = code[:code.index("```")]
    assert '"localhost:50051"' in code, "the example no longer dials localhost:50051"
    exec(compile(code.replace('"localhost:50051"', repr(plain_server.target)), "README.md",
                 "exec"), {})
    printed = capsys.readouterr().out.strip().splitlines()
    durations = [float(x) for x in printed[-1].strip("[]").split(",")]
    assert len(durations) == 3
    for got, want in zip(durations, PAPER_DURATIONS_S):
        assert abs(got - want) <= 1e-3, printed[-1]
    assert len(printed) > 1, "on_progress printed nothing"


def test_replanning_from_the_warm_start_keeps_the_unchanged_legs(plain_server, missions_dir):
    """The ground station's edit loop: plan with return_warm_start, move a waypoint, send the
    result's warm_start back; the legs the edit did not touch come back unchanged."""
    request = scenario2(missions_dir)
    request.options.shooting = pb.SHOOTING_PINNED
    request.return_warm_start = True
    with Planner(plain_server.target) as planner:
        before = planner.plan(request, timeout_s=60)
        assert before.status == pb.PLAN_STATUS_CONVERGED, before.message
        assert len(before.warm_start.segments) == 3
        edited = pb.PlanRequest()
        edited.CopyFrom(request)
        edited.waypoints[1].pose.x_m += 1.0  # legs 2 and 3 change, leg 1 does not
        edited.warm_start.CopyFrom(before.warm_start)
        after = planner.plan(edited, timeout_s=60)
        assert after.status == pb.PLAN_STATUS_CONVERGED, after.message
        assert [s.kept for s in after.segments] == [True, False, False]
        assert after.segments[0].duration_s == before.segments[0].duration_s
        # A warm start that does not fit (180 steps a segment for 90) is refused naming the field.
        edited.options.steps_per_segment = 90
        with pytest.raises(PlanError) as refused:
            planner.plan(edited, timeout_s=60)
    assert refused.value.code == grpc.StatusCode.INVALID_ARGUMENT
    assert "warm_start.segments[0].lateral_accel_m_s2" in refused.value.fields, refused.value.fields
