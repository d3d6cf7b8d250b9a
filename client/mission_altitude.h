#pragma once

// Which altitude a mission item states: MAV_FRAME and QGroundControl's AltitudeMode.
// AltitudeMode (QGroundControl's QGroundControlQmlGlobal::AltMode): 0 mixed (a plan's global mode
// only), 1 relative to home, 2 AMSL, 3 calculated above terrain, 4 terrain frame, 5 none.
// MAV_FRAME: 0 GLOBAL and 5 GLOBAL_INT AMSL, 3 GLOBAL_RELATIVE_ALT and 6 GLOBAL_RELATIVE_ALT_INT
// above home, 10 and 11 above terrain.

#include "absl/status/statusor.h"
#include "client/mission_items.h"

namespace mspddp::client {

// Whether the item's altitude is AMSL (true) or above home (false): its AltitudeMode where it has
// one (as QGroundControl reads it), else the plan's globalPlanAltitudeMode unless Mixed, else its
// frame. Terrain-relative altitudes are refused: the planner has no terrain model.
absl::StatusOr<bool> AltitudeIsAmsl(const MissionItem& item, const MissionHeader& header);

}  // namespace mspddp::client
