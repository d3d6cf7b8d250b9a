#pragma once

// The MAVLink mission items both ground-station formats carry (QGroundControl's .plan and Mission
// Planner's .waypoints), and the rules that turn them into a geographic PlanRequest: which
// commands are flown, skipped or refused, each item's altitude by its frame and AltitudeMode, and
// the start, waypoints and goal. See docs/mission_files.md.

#include <array>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/optional.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

// MAV_CMD numbers the importer reads.
inline constexpr int kCmdNavWaypoint = 16;
inline constexpr int kCmdNavReturnToLaunch = 20;
inline constexpr int kCmdNavLand = 21;
inline constexpr int kCmdNavTakeoff = 22;
inline constexpr int kCmdNavSplineWaypoint = 82;
inline constexpr int kCmdNavVtolTakeoff = 84;
inline constexpr int kCmdNavVtolLand = 85;
inline constexpr int kCmdNavDelay = 93;
// MAV_CMD_NAV_LAST: commands above it (CONDITION_, DO_, camera, gimbal ...) have no position.
inline constexpr int kCmdNavLast = 95;

// One mission item as the file states it, with the names of its parts in the file's own terms.
struct MissionItem {
  std::string name;  // "mission.items[3]", "line 5 (item 4)"
  // params[0..6] = MAVLink param1..param7 (param5..7 = latitude, longitude, altitude); NaN where
  // the file has null or nan.
  std::array<double, 7> params{};
  std::array<std::string, 7> param_fields;  // "mission.items[3].params[4]", ...
  int command = 0;
  int frame = 0;
  absl::optional<int> altitude_mode;  // QGroundControl's per-item AltitudeMode
};

// The mission's origin and settings.
struct MissionHeader {
  std::string request_id;
  double home_latitude_deg = 0;
  double home_longitude_deg = 0;
  double home_altitude_amsl_m = 0;
  absl::optional<int> global_altitude_mode;  // QGroundControl's mission.globalPlanAltitudeMode
  std::string global_altitude_mode_field;
  absl::optional<double> cruise_speed_m_s;
  std::string items_field;  // where the items are: "mission.items", "the waypoint lines"
};

// The geographic request the items describe (see docs/mission_files.md); refusals name the item
// and field. Skipped items are counted in one warning line.
absl::StatusOr<planner::v1::PlanRequest> BuildGeoRequest(const MissionHeader& header,
                                                         const std::vector<MissionItem>& items,
                                                         std::vector<std::string>* warnings);

}  // namespace mspddp::client
