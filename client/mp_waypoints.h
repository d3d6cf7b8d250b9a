#pragma once

// Mission Planner's .waypoints text ("QGC WPL 110"): one item a line, 12 tab- or space-separated
// fields `index current frame command p1 p2 p3 p4 lat lon alt autocontinue`, line 0 (item 0) the
// home position (AMSL). See docs/mission_files.md.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

// Whether text starts like a .waypoints file (its first line "QGC WPL ...").
bool LooksLikeMpWaypoints(absl::string_view text);

// text: the file without a UTF-8 BOM; LF or CRLF line ends. Refusals name the line and item
// ("line 5 (item 4): frame 10 (terrain) is not supported ...").
absl::StatusOr<planner::v1::PlanRequest> ReadMpWaypoints(absl::string_view text,
                                                         const std::string& request_id,
                                                         std::vector<std::string>* warnings);

}  // namespace mspddp::client
