#pragma once

// The client's geodesy (GeographicLib), as the server's (server/geo.h): a geographic request's
// local plane is the one tangent at home (LocalCartesian at home: x east, y north, metres), and
// zones turned into rings of points in that plane or in latitude/longitude, for the plot and the
// exports.

#include <memory>
#include <vector>

#include "mspddp/planner/v1/planner.pb.h"

namespace GeographicLib {
class LocalCartesian;
}

namespace mspddp::client {

// The server's rule: home set, or every pose geographic and none local.
bool IsGeographicRequest(const planner::v1::PlanRequest& request);

struct PlanePoint {
  double x_m = 0;
  double y_m = 0;
};

struct GeoPoint {
  double latitude_deg = 0;
  double longitude_deg = 0;
};

// Home's tangent plane. Points are taken at home's height (zones and the plot are planar; the
// difference over a mission's extent is far below a pixel).
class GeoFrame {
 public:
  explicit GeoFrame(const planner::v1::GeoPose& home);
  ~GeoFrame();
  GeoFrame(const GeoFrame&) = delete;
  GeoFrame& operator=(const GeoFrame&) = delete;

  PlanePoint ToPlane(double latitude_deg, double longitude_deg) const;
  GeoPoint ToGeo(double x_m, double y_m) const;

 private:
  std::unique_ptr<GeographicLib::LocalCartesian> cartesian_;
};

// The request's start, waypoints and goal in the local plane (geographic ones converted, their
// compass headings as the local frame's), in that order.
std::vector<planner::v1::Pose2D> TargetsInPlane(const planner::v1::PlanRequest& request);

// A zone's boundary in the local plane: a polygon's vertices, or a circle as circle_vertices
// points (counter-clockwise from east). Not closed (the first point is not repeated). Geographic
// forms are converted with frame (required for them; an empty ring if it is null).
std::vector<PlanePoint> ZoneRingInPlane(const planner::v1::Zone& zone, const GeoFrame* frame,
                                        int circle_vertices);

// A zone's centre and radius in the plane, for a circle (false for a polygon).
bool ZoneCircleInPlane(const planner::v1::Zone& zone, const GeoFrame* frame, PlanePoint* center,
                       double* radius_m);

// A zone's boundary in latitude/longitude: a polygon's vertices (local ones converted with
// frame), or a circle as circle_vertices points of the geodesic circle (WGS84, GeographicLib's
// Geodesic: each at radius_m from the centre along the ellipsoid), counter-clockwise seen from
// above. Not closed.
std::vector<GeoPoint> ZoneRingGeo(const planner::v1::Zone& zone, const GeoFrame& frame,
                                  int circle_vertices);

// The ring offset by offset_m (> 0 outwards, < 0 inwards) whatever its winding: each edge moved
// along its normal, neighbours joined at their intersection (a miter, limited to 4 offsets), an
// approximation for the plot's margin outline.
std::vector<PlanePoint> OffsetRing(const std::vector<PlanePoint>& ring, double offset_m);

}  // namespace mspddp::client
