#pragma once

// --export-plan: the optimised path as a QGroundControl plan file (JSON, `fileType` "Plan",
// version 1; mission version 2, geoFence version 2, rallyPoints version 2), the layout
// QGroundControl's PlanMasterController, MissionController, SimpleMissionItem and
// GeoFenceController write and read.
//
// The mission's items are NAV_WAYPOINT (16) SimpleItems at the trajectory points client/densify.h
// keeps after the start (the start is where the vehicle is when the mission begins, often home at
// 0 m: not an item; every waypoint and the goal are among them): params [hold 0, acceptance
// radius (m, <= 255), pass-through 0, yaw null (free), latitude, longitude, altitude], the
// altitude in the request's reference: frame 3 (GLOBAL_RELATIVE_ALT) and AltitudeMode 1 (relative)
// for relative-to-home, frame 0 (GLOBAL) and AltitudeMode 2 (absolute) for AMSL. Coordinates are
// written as exact doubles (17 significant digits), so that reading the file back gives them
// bit for bit. plannedHomePosition is home [lat, lon, AMSL]; vehicleType 1 (fixed wing);
// firmwareType 12 (PX4; QGroundControl loads it for ArduPilot vehicles too); cruiseSpeed the
// request's airspeed (or the trajectory's mean speed where the request sets none). The request's
// zones become the geoFence's polygons and circles (a circle's radius in metres, as the zone's),
// with their inclusion flag; margins are the planner's and are not written.

#include <string>

#include "absl/status/statusor.h"
#include "client/densify.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

// QGroundControl's hoverSpeed default (m/s; unused by a fixed-wing plan).
constexpr double kPlanHoverSpeed_m_s = 5.0;
// MAV_AUTOPILOT_PX4.
constexpr int kPlanFirmwareType = 12;
// MAV_TYPE_FIXED_WING.
constexpr int kPlanVehicleType = 1;

// FailedPrecondition for a local request (no latitude/longitude to write) or a result without
// trajectory points.
absl::Status CheckPlanExportable(const planner::v1::PlanRequest& request);

// The plan file's text (pretty JSON, a final newline). FailedPrecondition for an INFEASIBLE
// result (a path that does not keep its zones is not a mission to upload).
absl::StatusOr<std::string> QgcPlanJson(const planner::v1::PlanRequest& request,
                                        const planner::v1::PlanResult& result,
                                        const DensifyOptions& options = {});

}  // namespace mspddp::client
