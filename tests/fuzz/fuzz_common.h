#pragma once

// What both fuzz targets do with a request once they have one: validate it as the server does
// and, when it passes, convert it for the core (and solve it, for the plan target, with small
// caps so that one input takes milliseconds). A property failure aborts, which libFuzzer reports.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/mission.h"
#include "mspddp/planner/v1/planner.pb.h"
#include "server/convert.h"
#include "server/validate.h"

namespace mspddp::fuzz {

// A validated request made small before it reaches the core: the fuzzer explores shapes, not
// sizes (the limits themselves are validation's, checked with the server's defaults).
inline planner::v1::PlanRequest Capped(const planner::v1::PlanRequest& request) {
  planner::v1::PlanRequest capped = request;
  constexpr int kMaxWaypoints = 6;
  if (capped.waypoints_size() > kMaxWaypoints) {
    capped.mutable_waypoints()->DeleteSubrange(kMaxWaypoints,
                                               capped.waypoints_size() - kMaxWaypoints);
  }
  planner::v1::SolverOptions* options = capped.mutable_options();
  if (!options->has_steps_per_segment() || options->steps_per_segment() > 20) {
    options->set_steps_per_segment(20);
  }
  return capped;
}

inline void Require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "fuzz property failed: %s\n", what);
  std::abort();
}

// Validation with the server's default limits, and the INVALID_ARGUMENT status it turns into;
// true when the request passed.
inline bool Validate(const planner::v1::PlanRequest& request) {
  const google::rpc::BadRequest bad = server::ValidateRequest(request, server::RequestLimits());
  if (bad.field_violations_size() == 0) return true;
  const grpc::Status status = server::InvalidArgumentStatus(bad);
  Require(status.error_code() == grpc::StatusCode::INVALID_ARGUMENT, "validation status code");
  for (const auto& v : bad.field_violations())
    Require(!v.field().empty(), "violation names a field");
  return false;
}

}  // namespace mspddp::fuzz
