#pragma once

// A mission file of any kind the client reads, told apart by its content (not its name): the
// project's PlanRequest in protobuf JSON, a QGroundControl .plan (JSON with fileType "Plan") or a
// Mission Planner .waypoints file ("QGC WPL 110"). See docs/mission_files.md.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

// Reads path; errors name the file and the item and field in the file's own terms
// ("mission m.plan: mission.items[3].params[4]: latitude 95 out of range"). What is read but not
// used (DO_ commands, rally points ...) is appended to warnings, one line each.
absl::StatusOr<planner::v1::PlanRequest> ReadMissionFile(const std::string& path,
                                                         std::vector<std::string>* warnings);

// The same for a file's content; path names it in messages and gives the request_id of a ground
// station's file (its name without the extension).
absl::StatusOr<planner::v1::PlanRequest> ReadMissionText(absl::string_view text,
                                                         const std::string& path,
                                                         std::vector<std::string>* warnings);

}  // namespace mspddp::client
