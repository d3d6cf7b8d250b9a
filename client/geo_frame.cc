#include "client/geo_frame.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "GeographicLib/Geodesic.hpp"
#include "GeographicLib/LocalCartesian.hpp"

namespace mspddp::client {
namespace {

using planner::v1::GeoPose;
using planner::v1::PlanRequest;
using planner::v1::Pose2D;
using planner::v1::Zone;

Pose2D GeoToPose(const GeoFrame& frame, const GeoPose& geo) {
  const PlanePoint p = frame.ToPlane(geo.latitude_deg(), geo.longitude_deg());
  Pose2D pose;
  pose.set_x_m(p.x_m);
  pose.set_y_m(p.y_m);
  double heading_deg = std::remainder(90.0 - geo.heading_deg(), 360.0);
  if (heading_deg <= -180.0) heading_deg += 360.0;
  pose.set_heading_deg(heading_deg);
  return pose;
}

double SignedArea(const std::vector<PlanePoint>& ring) {
  double area = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const PlanePoint& a = ring[i];
    const PlanePoint& b = ring[(i + 1) % ring.size()];
    area += a.x_m * b.y_m - b.x_m * a.y_m;
  }
  return area / 2;
}

}  // namespace

bool IsGeographicRequest(const PlanRequest& request) {
  if (request.has_home()) return true;
  bool geographic = request.has_start_geo() || request.has_goal_geo();
  bool local = request.has_start() || request.has_goal();
  for (const auto& waypoint : request.waypoints()) {
    geographic = geographic || waypoint.has_geo_pose();
    local = local || waypoint.has_pose();
  }
  return geographic && !local;
}

GeoFrame::GeoFrame(const GeoPose& home)
    : cartesian_(std::make_unique<GeographicLib::LocalCartesian>(
          home.latitude_deg(), home.longitude_deg(), home.altitude_m())) {}

GeoFrame::~GeoFrame() = default;

PlanePoint GeoFrame::ToPlane(double latitude_deg, double longitude_deg) const {
  PlanePoint p;
  double up_m = 0;
  cartesian_->Forward(latitude_deg, longitude_deg, cartesian_->HeightOrigin(), p.x_m, p.y_m, up_m);
  return p;
}

GeoPoint GeoFrame::ToGeo(double x_m, double y_m) const {
  // The point at home's height with these east/north: Newton on LocalCartesian's z (as
  // server/geo.cc), each step gaining ~8 digits.
  const double height_m = cartesian_->HeightOrigin();
  double up_m = 0;
  GeoPoint out;
  for (int step = 0; step < 8; ++step) {
    double h = 0;
    cartesian_->Reverse(x_m, y_m, up_m, out.latitude_deg, out.longitude_deg, h);
    const double error_m = height_m - h;
    if (!(std::abs(error_m) > 1e-9)) break;
    up_m += error_m;
  }
  return out;
}

std::vector<Pose2D> TargetsInPlane(const PlanRequest& request) {
  std::vector<Pose2D> targets;
  if (!IsGeographicRequest(request)) {
    targets.push_back(request.start());
    for (const auto& w : request.waypoints()) targets.push_back(w.pose());
    targets.push_back(request.goal());
    return targets;
  }
  const GeoFrame frame(request.home());
  targets.push_back(GeoToPose(frame, request.start_geo()));
  for (const auto& w : request.waypoints()) targets.push_back(GeoToPose(frame, w.geo_pose()));
  targets.push_back(GeoToPose(frame, request.goal_geo()));
  return targets;
}

bool ZoneCircleInPlane(const Zone& zone, const GeoFrame* frame, PlanePoint* center,
                       double* radius_m) {
  if (!zone.has_circle()) return false;
  const planner::v1::Circle& c = zone.circle();
  if (c.has_center_geo()) {
    if (frame == nullptr) return false;
    *center = frame->ToPlane(c.center_geo().latitude_deg(), c.center_geo().longitude_deg());
  } else {
    *center = {c.center().x_m(), c.center().y_m()};
  }
  *radius_m = c.radius_m();
  return true;
}

std::vector<PlanePoint> ZoneRingInPlane(const Zone& zone, const GeoFrame* frame,
                                        int circle_vertices) {
  std::vector<PlanePoint> ring;
  PlanePoint center;
  double radius_m = 0;
  if (ZoneCircleInPlane(zone, frame, &center, &radius_m)) {
    for (int i = 0; i < circle_vertices; ++i) {
      const double angle = 2 * std::numbers::pi * i / circle_vertices;
      ring.push_back(
          {center.x_m + radius_m * std::cos(angle), center.y_m + radius_m * std::sin(angle)});
    }
    return ring;
  }
  if (!zone.has_polygon()) return ring;
  for (const auto& v : zone.polygon().vertices()) ring.push_back({v.x_m(), v.y_m()});
  if (frame != nullptr) {
    for (const auto& v : zone.polygon().vertices_geo()) {
      ring.push_back(frame->ToPlane(v.latitude_deg(), v.longitude_deg()));
    }
  }
  return ring;
}

std::vector<GeoPoint> ZoneRingGeo(const Zone& zone, const GeoFrame& frame, int circle_vertices) {
  std::vector<GeoPoint> ring;
  if (zone.has_circle()) {
    const planner::v1::Circle& c = zone.circle();
    GeoPoint center;
    if (c.has_center_geo()) {
      center = {c.center_geo().latitude_deg(), c.center_geo().longitude_deg()};
    } else {
      center = frame.ToGeo(c.center().x_m(), c.center().y_m());
    }
    const GeographicLib::Geodesic& wgs84 = GeographicLib::Geodesic::WGS84();
    for (int i = 0; i < circle_vertices; ++i) {
      // Azimuths clockwise from north, taken in decreasing order: counter-clockwise from above.
      const double azimuth_deg = std::fmod(90.0 - 360.0 * i / circle_vertices + 360.0, 360.0);
      GeoPoint p;
      wgs84.Direct(center.latitude_deg, center.longitude_deg, azimuth_deg, c.radius_m(),
                   p.latitude_deg, p.longitude_deg);
      ring.push_back(p);
    }
    return ring;
  }
  if (!zone.has_polygon()) return ring;
  for (const auto& v : zone.polygon().vertices_geo()) {
    ring.push_back({v.latitude_deg(), v.longitude_deg()});
  }
  for (const auto& v : zone.polygon().vertices()) ring.push_back(frame.ToGeo(v.x_m(), v.y_m()));
  return ring;
}

std::vector<PlanePoint> OffsetRing(const std::vector<PlanePoint>& ring, double offset_m) {
  const size_t n = ring.size();
  if (n < 3 || offset_m == 0) return ring;
  // Outward normal of an edge: to the right of a counter-clockwise ring's edges.
  const double outward = SignedArea(ring) >= 0 ? 1.0 : -1.0;
  std::vector<PlanePoint> out;
  for (size_t i = 0; i < n; ++i) {
    const PlanePoint& prev = ring[(i + n - 1) % n];
    const PlanePoint& p = ring[i];
    const PlanePoint& next = ring[(i + 1) % n];
    auto normal = [&](const PlanePoint& a, const PlanePoint& b) {
      const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
      const double length = std::max(std::hypot(dx, dy), 1e-12);
      return PlanePoint{outward * dy / length, -outward * dx / length};
    };
    const PlanePoint n1 = normal(prev, p), n2 = normal(p, next);
    // The miter: along the normals' bisector, offset / cos(half the turn).
    PlanePoint bisector{n1.x_m + n2.x_m, n1.y_m + n2.y_m};
    const double length = std::hypot(bisector.x_m, bisector.y_m);
    if (length < 1e-9) {
      bisector = n1;
    } else {
      bisector = {bisector.x_m / length, bisector.y_m / length};
    }
    const double cos_half = bisector.x_m * n1.x_m + bisector.y_m * n1.y_m;
    const double miter_m = offset_m / std::max(cos_half, 0.25);
    out.push_back({p.x_m + miter_m * bisector.x_m, p.y_m + miter_m * bisector.y_m});
  }
  return out;
}

}  // namespace mspddp::client
