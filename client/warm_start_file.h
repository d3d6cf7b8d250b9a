#pragma once

// --warm-start RESULT.json: the warm start of an earlier plan, read from the PlanResult JSON that
// --output wrote (which asks the server for PlanResult.warm_start).

#include <string>

#include "absl/status/statusor.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

// The file's PlanResult.warm_start; errors name the file and say what is wrong with it.
absl::StatusOr<planner::v1::WarmStart> ReadWarmStart(const std::string& path);

}  // namespace mspddp::client
