"""The typed layer over the generated stubs: Planner, PlanError, load_request."""
from __future__ import annotations

import dataclasses
import math
import os
from typing import Callable, Iterable, List, Optional, Sequence, Tuple, Union

import grpc
from google.protobuf import json_format
from google.protobuf.message import DecodeError

from mspddp_planner._gen.google.rpc import error_details_pb2, status_pb2
from mspddp_planner._gen.grpc_health.v1 import health_pb2, health_pb2_grpc
from mspddp_planner._gen.mspddp.planner.v1 import planner_pb2 as pb
from mspddp_planner._gen.mspddp.planner.v1 import planner_pb2_grpc

# The trailer carrying a serialized google.rpc.Status (what grpcio-status reads; Debian does not
# ship grpcio-status, so it is decoded here with the vendored google/rpc protos).
STATUS_DETAILS_KEY = "grpc-status-details-bin"

Pem = Union[bytes, str]
ProgressCallback = Callable[[pb.Progress], None]


@dataclasses.dataclass(frozen=True)
class FieldViolation:
    """One google.rpc.BadRequest.FieldViolation: the request field's path and what is wrong."""

    field: str
    description: str


class PlanError(Exception):
    """An RPC of the planner ended with an error status.

    code: the grpc.StatusCode; message: the status message; field_violations: the
    google.rpc.BadRequest field violations of an INVALID_ARGUMENT (empty otherwise); status: the
    decoded google.rpc.Status of the grpc-status-details-bin trailer, or None when there was none.
    """

    def __init__(self, code: grpc.StatusCode, message: str,
                 field_violations: Sequence[FieldViolation] = (),
                 status: Optional[status_pb2.Status] = None):
        self.code = code
        self.message = message
        self.field_violations: Tuple[FieldViolation, ...] = tuple(field_violations)
        self.status = status
        super().__init__(f"{code.name}: {message}")

    @property
    def fields(self) -> List[str]:
        """The paths of the violated fields, e.g. ["start.x_m"]."""
        return [v.field for v in self.field_violations]


def decode_status_details(
        trailing_metadata: Optional[Iterable[Tuple[str, Union[str, bytes]]]]
) -> Optional[status_pb2.Status]:
    """The google.rpc.Status in a call's trailing metadata; None when absent or unreadable."""
    for key, value in trailing_metadata or ():
        if key == STATUS_DETAILS_KEY and isinstance(value, bytes):
            try:
                return status_pb2.Status.FromString(value)
            except DecodeError:
                return None
    return None


def bad_request_violations(status: Optional[status_pb2.Status]) -> List[FieldViolation]:
    """The field violations of every google.rpc.BadRequest detail of a status."""
    violations: List[FieldViolation] = []
    for detail in status.details if status is not None else ():
        if detail.Is(error_details_pb2.BadRequest.DESCRIPTOR):
            bad = error_details_pb2.BadRequest()
            detail.Unpack(bad)
            violations.extend(FieldViolation(v.field, v.description) for v in bad.field_violations)
    return violations


def plan_error_from_rpc(error: grpc.RpcError) -> PlanError:
    """A PlanError from the grpc.RpcError a call raised (it is also the grpc.Call)."""
    code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
    message = (error.details() if hasattr(error, "details") else None) or ""
    trailers = error.trailing_metadata() if hasattr(error, "trailing_metadata") else None
    status = decode_status_details(trailers)
    return PlanError(code, message, bad_request_violations(status), status)


def _pem(name: str, value: Optional[Pem]) -> Optional[bytes]:
    if value is None:
        return None
    if isinstance(value, str):
        value = value.encode("ascii")
    if not isinstance(value, bytes):
        raise TypeError(f"{name} must be PEM bytes (the file's contents), got "
                        f"{type(value).__name__}")
    if b"-----BEGIN " not in value:
        raise ValueError(f"{name} is not PEM (no '-----BEGIN'): pass the file's contents, "
                         "not its path")
    return value


def _timeout(name: str, value: Optional[float]) -> Optional[float]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number of seconds > 0, got {value!r}")
    return float(value)


class Planner:
    """A channel to an mspddp-server and its TrajectoryPlanner, health and info calls.

    target: a gRPC target ("127.0.0.1:50051", "dns:///mspddp-planner.mspddp.svc:50051"; a dns:///
    target balances calls over every address with round_robin, as the headless Service needs).
    TLS when root_certificates, or a client certificate, is given: root_certificates is the PEM CA
    the server's certificate chains to (None with a client certificate: the system roots);
    private_key and certificate_chain are the client's PEM key and certificate for mutual TLS
    (both or neither); server_name overrides the name checked against the server's certificate.
    """

    def __init__(self, target: str, *, root_certificates: Optional[Pem] = None,
                 private_key: Optional[Pem] = None, certificate_chain: Optional[Pem] = None,
                 server_name: Optional[str] = None,
                 options: Sequence[Tuple[str, Union[str, int]]] = ()):
        if not isinstance(target, str) or not target:
            raise ValueError(f"target must be a non-empty gRPC target string, got {target!r}")
        root = _pem("root_certificates", root_certificates)
        key = _pem("private_key", private_key)
        chain = _pem("certificate_chain", certificate_chain)
        if (key is None) != (chain is None):
            raise ValueError("private_key and certificate_chain go together (mutual TLS): "
                             "give both or neither")
        channel_options = [("grpc.max_receive_message_length", -1)]  # large trajectories
        if target.startswith("dns:///"):
            channel_options.append(("grpc.service_config",
                                    '{"loadBalancingPolicy":"round_robin"}'))
        self.tls = root is not None or key is not None
        if server_name is not None:
            if not self.tls:
                raise ValueError("server_name needs TLS (root_certificates or a client "
                                 "certificate)")
            channel_options.append(("grpc.ssl_target_name_override", server_name))
        channel_options.extend(options)
        if self.tls:
            credentials = grpc.ssl_channel_credentials(
                root_certificates=root, private_key=key, certificate_chain=chain)
            self._channel = grpc.secure_channel(target, credentials, options=channel_options)
        else:
            self._channel = grpc.insecure_channel(target, options=channel_options)
        self.target = target
        self._stub = planner_pb2_grpc.TrajectoryPlannerStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)

    def plan(self, request: pb.PlanRequest, on_progress: Optional[ProgressCallback] = None,
             timeout_s: Optional[float] = None) -> pb.PlanResult:
        """Plans request; on_progress gets each Progress event as it arrives.

        Returns the PlanResult (a solve that did not converge is a result too: see its status).
        Raises PlanError when the call ends with an error status (INVALID_ARGUMENT with the
        field violations, RESOURCE_EXHAUSTED when the server is full, DEADLINE_EXCEEDED after
        timeout_s, UNAVAILABLE, ...). An exception raised by on_progress cancels the call and
        propagates.
        """
        if not isinstance(request, pb.PlanRequest):
            raise TypeError("request must be a mspddp_planner.PlanRequest, got "
                            f"{type(request).__name__}")
        if on_progress is not None and not callable(on_progress):
            raise TypeError("on_progress must be callable")
        call = self._stub.PlanTrajectory(request, timeout=_timeout("timeout_s", timeout_s))
        result: Optional[pb.PlanResult] = None
        try:
            events = iter(call)
            while True:
                try:
                    event = next(events)
                except StopIteration:
                    break
                except grpc.RpcError as error:
                    raise plan_error_from_rpc(error) from error
                kind = event.WhichOneof("event")
                if kind == "progress" and on_progress is not None:
                    on_progress(event.progress)
                elif kind == "result":
                    result = event.result
        except BaseException:
            call.cancel()  # no-op when the call has ended
            raise
        if result is None:
            raise PlanError(grpc.StatusCode.INTERNAL, "the call ended OK without a PlanResult")
        return result

    def server_info(self, timeout_s: float = 10.0) -> pb.ServerInfo:
        """GetServerInfo: version, algorithms, limits, workers, instance id, load."""
        try:
            return self._stub.GetServerInfo(pb.GetServerInfoRequest(),
                                            timeout=_timeout("timeout_s", timeout_s))
        except grpc.RpcError as error:
            raise plan_error_from_rpc(error) from error

    def health(self, service: str = "", timeout_s: float = 10.0) -> str:
        """grpc.health.v1 Check: "SERVING", "NOT_SERVING", ... ("" is the server as a whole)."""
        try:
            reply = self._health.Check(health_pb2.HealthCheckRequest(service=service),
                                       timeout=_timeout("timeout_s", timeout_s))
        except grpc.RpcError as error:
            raise plan_error_from_rpc(error) from error
        return health_pb2.HealthCheckResponse.ServingStatus.Name(reply.status)

    def wait_ready(self, timeout_s: float = 10.0) -> None:
        """Blocks until the channel is connected; PlanError UNAVAILABLE after timeout_s."""
        try:
            grpc.channel_ready_future(self._channel).result(timeout=_timeout("timeout_s",
                                                                             timeout_s))
        except grpc.FutureTimeoutError:
            raise PlanError(grpc.StatusCode.UNAVAILABLE,
                            f"no connection to {self.target} within {timeout_s:g} s") from None

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Planner":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def load_request(path: Union[str, os.PathLike]) -> pb.PlanRequest:
    """A mission file (a PlanRequest in protobuf JSON, as examples/missions/*.json) as a request.

    Raises ValueError naming the file and the problem (unknown field, bad value, not JSON).
    """
    with open(path, encoding="utf-8") as f:
        text = f.read()
    try:
        return json_format.Parse(text, pb.PlanRequest())
    except json_format.ParseError as error:
        raise ValueError(f"{os.fspath(path)}: not a PlanRequest: {error}") from None
