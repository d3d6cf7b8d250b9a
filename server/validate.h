#pragma once

// Request validation before queueing: every bad field becomes one google.rpc.BadRequest
// violation named by its path in the request (e.g. "waypoints[2].pose.x_m").

#include <string>

#include "google/rpc/error_details.pb.h"
#include "grpcpp/support/status.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::server {

struct RequestLimits {
  int max_waypoints = 1000;
  int max_steps_per_segment = 100000;
  int max_total_steps = 2000000;  // steps_per_segment x (waypoints + 1)
  int max_request_id_chars = 128;
};

// No violations means the request can be queued.
google::rpc::BadRequest ValidateRequest(const ::mspddp::planner::v1::PlanRequest& request,
                                        const RequestLimits& limits);

// INVALID_ARGUMENT carrying `bad` as a google.rpc.Status detail; the message lists the fields.
grpc::Status InvalidArgumentStatus(const google::rpc::BadRequest& bad);

}  // namespace mspddp::server
