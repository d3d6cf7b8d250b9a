#include "server/planner_service.h"

#include <algorithm>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/plan_call.h"
#include "server/request_parse.h"
#include "server/result_size.h"

namespace mspddp::server {
namespace {

namespace pb = ::mspddp::planner::v1;

}  // namespace

PlannerService::PlannerService(ServiceOptions options, WorkerPool* pool, Metrics* metrics)
    : options_(std::move(options)),
      pool_(pool),
      metrics_(metrics),
      drain_(std::chrono::duration_cast<std::chrono::milliseconds>(
                 std::chrono::duration<double>(options_.config.drain_linger_s)),
             options_.config.max_connection_age_s, options_.config.max_connection_age_grace_s),
      memory_(std::max<int64_t>(0, options_.config.memory_budget_mb) * 1024 * 1024) {
  // In place of the generated handler (method 0, as the generated service numbers it): one that
  // hands calls whose bytes do not parse to PlanTrajectory as well (server/request_parse.h).
  MarkMethodCallback(0, new PlanRequestHandler([this](grpc::CallbackServerContext* context,
                                                      const pb::PlanRequest* request) {
                       return PlanTrajectory(context, request);
                     }));
}

std::string PlannerService::NextRequestId() {
  return absl::StrCat(options_.config.instance_id, "-", next_call_.fetch_add(1));
}

grpc::ServerWriteReactor<pb::PlanEvent>* PlannerService::PlanTrajectory(
    grpc::CallbackServerContext* context, const pb::PlanRequest* request) {
  std::string request_id = request->request_id().empty() ? NextRequestId() : request->request_id();
  const char* unparsed = UnparsedRequestReason();  // then the request is empty
  // Deletes itself in its OnDone.
  return new PlanCall({&options_, pool_, &calls_, &drain_, metrics_, &memory_}, context, *request,
                      std::move(request_id),
                      unparsed == nullptr
                          ? grpc::Status::OK
                          : grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, unparsed));
}

grpc::ServerUnaryReactor* PlannerService::GetServerInfo(grpc::CallbackServerContext* context,
                                                        const pb::GetServerInfoRequest* /*request*/,
                                                        pb::ServerInfo* info) {
  info->set_version(options_.version);
  info->add_algorithms(pb::ALGORITHM_MSPDDP);
  info->add_algorithms(pb::ALGORITHM_MSDDP);
  info->mutable_limits()->set_max_waypoints(options_.config.limits.max_waypoints);
  info->mutable_limits()->set_max_steps_per_segment(options_.config.limits.max_steps_per_segment);
  info->mutable_limits()->set_max_queue(pool_->max_queue());
  info->mutable_limits()->set_max_total_steps(options_.config.limits.max_total_steps);
  info->mutable_limits()->set_max_request_bytes(options_.config.max_request_bytes);
  info->mutable_limits()->set_memory_budget_mb(
      static_cast<uint64_t>(std::max<int64_t>(0, options_.config.memory_budget_mb)));
  info->mutable_limits()->set_max_solve_s(options_.config.limits.max_solve_s);
  info->mutable_limits()->set_max_trajectory_point_bytes(
      static_cast<uint32_t>(BoundResultSize(options_.config.limits).point_bytes));
  info->mutable_limits()->set_max_result_bytes(
      static_cast<uint64_t>(MaxResultBytes(options_.config.limits)));
  info->mutable_limits()->set_trajectory_points_within_default_receive_limit(static_cast<uint32_t>(
      TrajectoryPointsWithin(options_.config.limits, kDefaultClientReceiveBytes)));
  info->mutable_limits()->set_max_send_s(options_.config.max_send_s);
  info->set_workers(pool_->workers());
  info->set_instance_id(options_.config.instance_id);
  info->set_default_progress_every(options_.config.default_progress_every);
  info->set_queued_calls(pool_->queued());
  info->set_running_calls(pool_->running());
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

}  // namespace mspddp::server
