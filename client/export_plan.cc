#include "client/export_plan.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/geo_frame.h"
#include "nlohmann/json.hpp"

namespace mspddp::client {
namespace {

using nlohmann::json;
using planner::v1::PlanRequest;
using planner::v1::PlanResult;
using planner::v1::TrajectoryPoint;

constexpr int kNavWaypoint = 16;
constexpr int kFrameGlobal = 0, kFrameGlobalRelativeAlt = 3;
constexpr int kAltitudeModeRelative = 1, kAltitudeModeAbsolute = 2;
// QGroundControl's own geofence circles are polygons' peers: one circle item per zone.
constexpr int kGeoFenceItemVersion = 1;

// The request's airspeed, or the trajectory's mean speed (path length over duration).
double CruiseSpeed_m_s(const PlanRequest& request, const PlanResult& result) {
  if (request.vehicle().speed_m_s() > 0) return request.vehicle().speed_m_s();
  double length_m = 0;
  for (int i = 1; i < result.trajectory_size(); ++i) {
    length_m += std::hypot(result.trajectory(i).x_m() - result.trajectory(i - 1).x_m(),
                           result.trajectory(i).y_m() - result.trajectory(i - 1).y_m());
  }
  const double duration_s = result.trajectory_size() > 1
                                ? result.trajectory().rbegin()->t_s() - result.trajectory(0).t_s()
                                : 0.0;
  return duration_s > 0 ? length_m / duration_s : 15.0;
}

json GeoFence(const PlanRequest& request) {
  json polygons = json::array(), circles = json::array();
  const GeoFrame frame(request.home());
  for (const auto& zone : request.zones()) {
    if (zone.has_circle()) {
      const auto& c = zone.circle();
      GeoPoint center = c.has_center_geo() ? GeoPoint{c.center_geo().latitude_deg(),
                                                      c.center_geo().longitude_deg()}
                                           : frame.ToGeo(c.center().x_m(), c.center().y_m());
      circles.push_back(
          {{"circle",
            {{"center", {center.latitude_deg, center.longitude_deg}}, {"radius", c.radius_m()}}},
           {"inclusion", zone.inclusion()},
           {"version", kGeoFenceItemVersion}});
    } else if (zone.has_polygon()) {
      json vertices = json::array();
      for (const GeoPoint& p : ZoneRingGeo(zone, frame, 0)) {
        vertices.push_back({p.latitude_deg, p.longitude_deg});
      }
      polygons.push_back({{"inclusion", zone.inclusion()},
                          {"polygon", vertices},
                          {"version", kGeoFenceItemVersion}});
    }
  }
  return {{"circles", circles}, {"polygons", polygons}, {"version", 2}};
}

}  // namespace

absl::Status CheckPlanExportable(const PlanRequest& request) {
  if (!IsGeographicRequest(request)) {
    return absl::FailedPreconditionError(
        "needs a geographic mission (home and latitude/longitude poses); this one is local (x/y "
        "metres, no place on Earth): use --csv, --svg or --output for it");
  }
  if (request.omit_trajectory()) {
    return absl::FailedPreconditionError("needs the trajectory, which omit_trajectory leaves out");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> QgcPlanJson(const PlanRequest& request, const PlanResult& result,
                                        const DensifyOptions& options) {
  if (absl::Status s = CheckPlanExportable(request); !s.ok()) return s;
  if (result.status() == planner::v1::PLAN_STATUS_INFEASIBLE) {
    // A vehicle would fly it: a path that does not keep its zones is never written as a mission.
    return absl::FailedPreconditionError(
        "not written: the plan does not keep its zones (PLAN_STATUS_INFEASIBLE)");
  }
  if (result.trajectory_size() == 0) {
    return absl::FailedPreconditionError("the result has no trajectory points");
  }
  const std::vector<TrajectoryPoint> trajectory(result.trajectory().begin(),
                                                result.trajectory().end());
  if (std::all_of(trajectory.begin(), trajectory.end(), [](const TrajectoryPoint& p) {
        return p.latitude_deg() == 0 && p.longitude_deg() == 0;
      })) {
    return absl::FailedPreconditionError(
        "the result's trajectory has no latitude/longitude (a server older than the geographic "
        "requests?)");
  }
  const bool amsl = request.altitude_reference() == planner::v1::ALTITUDE_REFERENCE_AMSL;
  json items = json::array();
  int jump_id = 1;
  const std::vector<DensePoint> dense = DensifyPath(trajectory, SegmentEndIndices(result), options);
  // The start is where the vehicle is when the mission begins (often at home, at 0 m relative
  // altitude): not an item to fly to.
  for (size_t k = dense.size() > 1 ? 1 : 0; k < dense.size(); ++k) {
    const DensePoint& d = dense[k];
    const TrajectoryPoint& p = trajectory[d.index];
    items.push_back({
        {"AMSLAltAboveTerrain", p.altitude_m()},
        {"Altitude", p.altitude_m()},
        {"AltitudeMode", amsl ? kAltitudeModeAbsolute : kAltitudeModeRelative},
        {"autoContinue", true},
        {"command", kNavWaypoint},
        {"doJumpId", jump_id++},
        {"frame", amsl ? kFrameGlobal : kFrameGlobalRelativeAlt},
        {"params",
         {0, d.acceptance_radius_m, 0, nullptr, p.latitude_deg(), p.longitude_deg(),
          p.altitude_m()}},
        {"type", "SimpleItem"},
    });
  }
  const auto& home = request.home();
  json mission = {
      {"cruiseSpeed", CruiseSpeed_m_s(request, result)},
      {"firmwareType", kPlanFirmwareType},
      {"globalPlanAltitudeMode", amsl ? kAltitudeModeAbsolute : kAltitudeModeRelative},
      {"hoverSpeed", kPlanHoverSpeed_m_s},
      {"items", items},
      {"plannedHomePosition", {home.latitude_deg(), home.longitude_deg(), home.altitude_m()}},
      {"vehicleType", kPlanVehicleType},
      {"version", 2},
  };
  json plan = {
      {"fileType", "Plan"},
      {"geoFence", GeoFence(request)},
      {"groundStation", "mspddp-planner"},
      {"mission", mission},
      {"rallyPoints", {{"points", json::array()}, {"version", 2}}},
      {"version", 1},
  };
  return plan.dump(4) + "\n";
}

}  // namespace mspddp::client
