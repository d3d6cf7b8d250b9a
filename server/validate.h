#pragma once

// Request validation before queueing: every bad field becomes one google.rpc.BadRequest
// violation named by its path in the request (e.g. "waypoints[2].pose.x_m"). The mission's rules
// are the core's (MissionViolations, core/validation.h); here are only what the wire adds (a
// required pose, an unknown enum value) and this server's limits.

#include <string>

#include "absl/status/status.h"
#include "google/rpc/error_details.pb.h"
#include "grpcpp/support/status.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::server {

// Zones are evaluated at every node of a plan: 64 zones of 4096 vertices in all cost a 10-waypoint
// plan about as much as its dynamics.
inline constexpr int kMaxZones = 64;

// What one request may ask of this server; the defaults of ServerConfig and of mspddp-server's
// flags.
struct RequestLimits {
  int max_waypoints = 1000;
  int max_steps_per_segment = 100000;
  int max_total_steps = 2000000;  // steps_per_segment x (waypoints + 1)
  int max_request_id_chars = 128;
  int max_iterations = 100000;
  // The longest one solve may run on a worker (mspddp-server --max_solve_s), counted from the
  // moment a worker takes the call, whatever the client's deadline (a call without one would hold
  // its worker for hours at tolerance 0): past it the call ends with the plan reached so far,
  // PLAN_STATUS_TIME_LIMIT. In (0, 86400].
  double max_solve_s = 60;
};

// InvalidArgument naming the first limit that would refuse every request (e.g. a
// max_total_steps below 1).
absl::Status ValidateLimits(const RequestLimits& limits);

// No violations means the request can be queued.
google::rpc::BadRequest ValidateRequest(const ::mspddp::planner::v1::PlanRequest& request,
                                        const RequestLimits& limits);

// INVALID_ARGUMENT carrying `bad` as a google.rpc.Status detail; the message lists the fields.
grpc::Status InvalidArgumentStatus(const google::rpc::BadRequest& bad);

}  // namespace mspddp::server
