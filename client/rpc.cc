#include "client/rpc.h"

#include <chrono>
#include <optional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"

namespace mspddp::client {
namespace {

using planner::v1::PlanEvent;
using planner::v1::PlanRequest;
using planner::v1::TrajectoryPlanner;

void SetDeadline(grpc::ClientContext* context, double deadline_s) {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::microseconds(static_cast<int64_t>(deadline_s * 1e6)));
}

absl::Status ToAbsl(const grpc::Status& status) {
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), DescribeRpcError(status));
}

std::vector<std::string> FieldViolations(const grpc::Status& status) {
  std::vector<std::string> lines;
  google::rpc::Status details;
  if (status.error_details().empty() || !details.ParseFromString(status.error_details())) {
    return lines;
  }
  for (const google::protobuf::Any& any : details.details()) {
    google::rpc::BadRequest bad_request;
    if (!any.UnpackTo(&bad_request)) continue;
    for (const auto& v : bad_request.field_violations()) {
      lines.push_back(absl::StrCat(v.field(), ": ", v.description()));
    }
  }
  return lines;
}

}  // namespace

namespace {

// Every call balanced over the target's addresses, and results of any size (a long trajectory
// exceeds gRPC's default 4 MiB receive limit).
grpc::ChannelArguments BaseChannelArgs() {
  grpc::ChannelArguments args;
  args.SetServiceConfigJSON(R"({"loadBalancingPolicy":"round_robin"})");
  args.SetMaxReceiveMessageSize(-1);
  return args;
}

}  // namespace

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& target) {
  return grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), BaseChannelArgs());
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const ClientTls& tls) {
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      MakeChannelCredentials(tls);
  if (!credentials.ok()) return credentials.status();
  grpc::ChannelArguments args = BaseChannelArgs();
  ApplyTlsChannelArgs(tls, &args);
  return grpc::CreateCustomChannel(target, *credentials, args);
}

std::string DescribeRpcError(const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::INVALID_ARGUMENT: {
      const std::vector<std::string> violations = FieldViolations(status);
      if (violations.empty()) return "invalid request: " + status.error_message();
      return absl::StrCat("invalid request: ", absl::StrJoin(violations, "; "));
    }
    case grpc::StatusCode::UNAVAILABLE:
      return "server unreachable: " + status.error_message();
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "deadline exceeded: " + status.error_message();
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      // gRPC also uses this code for a message over a size limit: say which it is.
      if (absl::StrContains(status.error_message(), "larger than max")) {
        return "message too large: " + status.error_message();
      }
      return "server busy (queue full): " + status.error_message();
    default:
      return absl::StrCat("RPC failed (code ", static_cast<int>(status.error_code()),
                          "): ", status.error_message());
  }
}

absl::StatusOr<PlanRun> RunPlan(const std::shared_ptr<grpc::Channel>& channel,
                                const PlanRequest& request, std::optional<double> deadline_s,
                                const ProgressCallback& on_progress) {
  auto stub = TrajectoryPlanner::NewStub(channel);
  grpc::ClientContext context;
  if (deadline_s.has_value()) SetDeadline(&context, *deadline_s);
  std::unique_ptr<grpc::ClientReader<PlanEvent>> reader = stub->PlanTrajectory(&context, request);
  PlanRun run;
  bool have_result = false;
  PlanEvent event;
  while (reader->Read(&event)) {
    if (event.has_progress()) {
      run.progress.push_back(event.progress());
      if (on_progress) on_progress(event.progress());
    } else if (event.has_result()) {
      run.result = std::move(*event.mutable_result());
      have_result = true;
    }
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return ToAbsl(status);
  if (!have_result) return absl::InternalError("the server ended the stream without a result");
  return run;
}

absl::StatusOr<planner::v1::ServerInfo> FetchServerInfo(
    const std::shared_ptr<grpc::Channel>& channel, double deadline_s) {
  auto stub = TrajectoryPlanner::NewStub(channel);
  grpc::ClientContext context;
  SetDeadline(&context, deadline_s);
  planner::v1::ServerInfo info;
  const grpc::Status status =
      stub->GetServerInfo(&context, planner::v1::GetServerInfoRequest(), &info);
  if (!status.ok()) return ToAbsl(status);
  return info;
}

absl::StatusOr<std::string> CheckHealth(const std::shared_ptr<grpc::Channel>& channel,
                                        const std::string& service, double deadline_s) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  SetDeadline(&context, deadline_s);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) return ToAbsl(status);
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
}

}  // namespace mspddp::client
