#pragma once

// QGroundControl's .plan (JSON, fileType "Plan"): the mission's items in the current layout
// (params[7]) and the legacy ones (a coordinate array), plannedHomePosition as the origin,
// cruiseSpeed, and the geoFence's polygons and circles as zones. See docs/mission_files.md.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "mspddp/planner/v1/planner.pb.h"
#include "nlohmann/json_fwd.hpp"

namespace mspddp::client {

// plan: the parsed file, its fileType already "Plan". Refusals name the field
// ("mission.items[3].params[4]: latitude 95 out of range"); what is skipped is in warnings.
absl::StatusOr<planner::v1::PlanRequest> ReadQgcPlan(const nlohmann::json& plan,
                                                     const std::string& request_id,
                                                     std::vector<std::string>* warnings);

// The geoFence's polygons and circles as zones (geographic form) and a warning for rally points.
absl::Status ReadQgcFence(const nlohmann::json& plan, planner::v1::PlanRequest* request,
                          std::vector<std::string>* warnings);

}  // namespace mspddp::client
