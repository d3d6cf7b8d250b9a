#include "client/geojson.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "client/export_plan.h"
#include "client/geo_frame.h"
#include "nlohmann/json.hpp"

namespace mspddp::client {
namespace {

using nlohmann::json;
using planner::v1::GeoPose;
using planner::v1::PlanRequest;
using planner::v1::PlanResult;

json Position(double latitude_deg, double longitude_deg) { return {longitude_deg, latitude_deg}; }

json Feature(json geometry, json properties) {
  return {{"type", "Feature"}, {"geometry", std::move(geometry)}, {"properties", properties}};
}

json PointFeature(const GeoPose& pose, bool heading_free, double acceptance_radius_m,
                  json properties) {
  properties["heading_deg"] = heading_free ? json(nullptr) : json(pose.heading_deg());
  properties["altitude_m"] = pose.altitude_m();
  properties["acceptance_radius_m"] = acceptance_radius_m;
  return Feature(
      {{"type", "Point"}, {"coordinates", Position(pose.latitude_deg(), pose.longitude_deg())}},
      std::move(properties));
}

void AddVerdict(const PlanResult& result, int index, json* properties) {
  if (index >= result.waypoint_results_size()) return;
  const auto& r = result.waypoint_results(index);
  (*properties)["met"] = r.met();
  (*properties)["miss_distance_m"] = r.miss_distance_m();
  (*properties)["heading_error_deg"] = r.heading_error_deg();
  (*properties)["arrival_time_s"] = r.arrival_time_s();
}

// Twice the signed area in degrees^2 (> 0: counter-clockwise with longitude as x).
double SignedArea(const std::vector<GeoPoint>& ring) {
  double area = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const GeoPoint& a = ring[i];
    const GeoPoint& b = ring[(i + 1) % ring.size()];
    area += a.longitude_deg * b.latitude_deg - b.longitude_deg * a.latitude_deg;
  }
  return area;
}

json ZoneFeature(const PlanRequest& request, const PlanResult& result, const GeoFrame& frame,
                 int index) {
  const auto& zone = request.zones(index);
  std::vector<GeoPoint> ring = ZoneRingGeo(zone, frame, kGeoJsonCircleVertices);
  if (SignedArea(ring) < 0) std::reverse(ring.begin(), ring.end());
  json coordinates = json::array();
  for (const GeoPoint& p : ring) coordinates.push_back(Position(p.latitude_deg, p.longitude_deg));
  if (!ring.empty()) coordinates.push_back(coordinates.front());  // closed
  json properties = {{"kind", "zone"},
                     {"index", index},
                     {"name", zone.name()},
                     {"inclusion", zone.inclusion()},
                     {"margin_m", zone.margin_m()},
                     {"shape", zone.has_circle() ? "circle" : "polygon"}};
  if (zone.has_circle()) properties["radius_m"] = zone.circle().radius_m();
  if (index < result.zone_results_size()) {
    properties["kept"] = result.zone_results(index).kept();
    properties["min_clearance_m"] = result.zone_results(index).min_clearance_m();
  }
  return Feature({{"type", "Polygon"}, {"coordinates", json::array({coordinates})}},
                 std::move(properties));
}

}  // namespace

absl::StatusOr<std::string> PlanGeoJson(const PlanRequest& request, const PlanResult& result) {
  if (absl::Status s = CheckPlanExportable(request); !s.ok()) return s;
  json features = json::array();
  json line = json::array(), times = json::array(), altitudes = json::array();
  for (const auto& p : result.trajectory()) {
    line.push_back(Position(p.latitude_deg(), p.longitude_deg()));
    times.push_back(p.t_s());
    altitudes.push_back(p.altitude_m());
  }
  double duration_s = 0;
  for (const auto& segment : result.segments()) duration_s += segment.duration_s();
  const bool amsl = request.altitude_reference() == planner::v1::ALTITUDE_REFERENCE_AMSL;
  features.push_back(Feature({{"type", "LineString"}, {"coordinates", line}},
                             {{"kind", "trajectory"},
                              {"status", planner::v1::PlanStatus_Name(result.status())},
                              {"message", result.message()},
                              {"duration_s", duration_s},
                              {"cost", result.cost()},
                              {"t_s", times},
                              {"altitude_m", altitudes},
                              {"altitude_reference", amsl ? "amsl" : "home"}}));
  features.push_back(
      PointFeature(request.start_geo(), false, 0.0, {{"kind", "start"}, {"arrival_time_s", 0.0}}));
  for (int i = 0; i < request.waypoints_size(); ++i) {
    const auto& w = request.waypoints(i);
    json properties = {{"kind", "waypoint"}, {"index", i}};
    AddVerdict(result, i, &properties);
    features.push_back(
        PointFeature(w.geo_pose(), w.heading_free(), w.acceptance_radius_m(), properties));
  }
  json goal = {{"kind", "goal"}};
  AddVerdict(result, request.waypoints_size(), &goal);
  features.push_back(PointFeature(request.goal_geo(), request.goal_heading_free(),
                                  request.goal_acceptance_radius_m(), goal));
  const GeoFrame frame(request.home());
  for (int i = 0; i < request.zones_size(); ++i) {
    features.push_back(ZoneFeature(request, result, frame, i));
  }
  json collection = {{"type", "FeatureCollection"}, {"features", features}};
  if (!request.request_id().empty()) collection["name"] = request.request_id();
  return collection.dump(1) + "\n";
}

}  // namespace mspddp::client
