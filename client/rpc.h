#pragma once

// The client's gRPC calls: PlanTrajectory (streamed), GetServerInfo and grpc.health.v1 Check, with
// failures turned into one readable line (field violations from the google.rpc.BadRequest detail).

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/tls.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

// Every target gets the round_robin policy: with dns:/// or ipv4:a,b,c targets the calls spread
// over all addresses; with a single address it behaves like pick_first.
std::shared_ptr<grpc::Channel> MakeChannel(const std::string& target);
// The same over TLS when tls.enabled(); InvalidArgument naming the flag for bad TLS files.
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const ClientTls& tls);

struct PlanRun {
  planner::v1::PlanResult result;
  std::vector<planner::v1::Progress> progress;  // every progress event, in arrival order
};

using ProgressCallback = std::function<void(const planner::v1::Progress&)>;

// Streams one plan. An RPC failure is returned with the gRPC code and a one-line message.
absl::StatusOr<PlanRun> RunPlan(const std::shared_ptr<grpc::Channel>& channel,
                                const planner::v1::PlanRequest& request,
                                std::optional<double> deadline_s,
                                const ProgressCallback& on_progress);

absl::StatusOr<planner::v1::ServerInfo> FetchServerInfo(
    const std::shared_ptr<grpc::Channel>& channel, double deadline_s);

// Returns the serving status name ("SERVING", "NOT_SERVING", ...).
absl::StatusOr<std::string> CheckHealth(const std::shared_ptr<grpc::Channel>& channel,
                                        const std::string& service, double deadline_s);

// One line describing a failed call, listing BadRequest field violations when present.
std::string DescribeRpcError(const grpc::Status& status);

}  // namespace mspddp::client
