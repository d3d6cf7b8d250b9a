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

// Small limits: the fuzzer explores shapes, not sizes.
inline server::RequestLimits FuzzLimits() {
  server::RequestLimits limits;
  limits.max_waypoints = 6;
  limits.max_steps_per_segment = 40;
  limits.max_total_steps = 200;
  return limits;
}

inline void Require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "fuzz property failed: %s\n", what);
  std::abort();
}

// Validation, and the INVALID_ARGUMENT status it turns into; true when the request passed.
inline bool Validate(const planner::v1::PlanRequest& request) {
  const google::rpc::BadRequest bad = server::ValidateRequest(request, FuzzLimits());
  if (bad.field_violations_size() == 0) return true;
  const grpc::Status status = server::InvalidArgumentStatus(bad);
  Require(status.error_code() == grpc::StatusCode::INVALID_ARGUMENT, "validation status code");
  for (const auto& v : bad.field_violations())
    Require(!v.field().empty(), "violation names a field");
  return false;
}

}  // namespace mspddp::fuzz
