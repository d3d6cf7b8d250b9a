#pragma once

// --geojson: the plan as an RFC 7946 GeoJSON FeatureCollection (WGS84, positions
// [longitude, latitude]), for QGIS, geojson.io or any web map. Features, each with a "kind"
// property:
// - "trajectory": a LineString of the trajectory points, with properties t_s (seconds from the
//   start, one per point), altitude_m (one per point, in altitude_reference: "home" or "amsl"),
//   duration_s, status, message, cost. Positions are two-dimensional: GeoJSON's third
//   coordinate would be the height above the ellipsoid, which the plan does not carry.
// - "start", "waypoint" (with index, from 0) and "goal": Points at the request's poses, with
//   heading_deg (compass, or null where free), acceptance_radius_m, and for waypoints and the goal
//   the plan's verdict from PlanResult.waypoint_results: met, miss_distance_m, heading_error_deg,
//   arrival_time_s (the start: arrival_time_s 0).
// - "zone": a Polygon per zone (a circle as 64 points of the geodesic circle), its ring closed
//   and counter-clockwise (RFC 7946's right-hand rule), with name, inclusion, margin_m, shape
//   ("circle" with radius_m, or "polygon"), and the plan's kept and min_clearance_m where the
//   result has zone_results.
// Rings and lines are not split at the antimeridian (a mission crossing 180 deg shows wrongly on a
// web map). Only a geographic request can be written (a local one has no place on Earth): as
// --export-plan, CheckPlanExportable (client/export_plan.h) refuses the others.

#include <string>

#include "absl/status/statusor.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

constexpr int kGeoJsonCircleVertices = 64;

absl::StatusOr<std::string> PlanGeoJson(const planner::v1::PlanRequest& request,
                                        const planner::v1::PlanResult& result);

}  // namespace mspddp::client
