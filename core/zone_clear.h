#pragma once

// The zone rule (PX4's: outside every exclusion zone, inside at least one inclusion zone where
// there are any) for points and straight segments, each zone taken by its margin_m plus a further
// inflate_m: exclusion shapes grow by it, inclusion shapes shrink. Exact for circles and for
// polygons of either winding, convex or not (distances to the edges, no polygonisation), to a
// tolerance of kZoneTolerance_m. Independent of core/zone.cc: the path planner's own geometry.

#include <Eigen/Core>
#include <vector>

#include "core/zone.h"

namespace mspddp {

inline constexpr double kZoneTolerance_m = 1e-9;

// The distance from p to the segment ab.
double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b);

// The signed distance from p to the zone's (un-inflated) boundary, positive outside the shape.
double ShapeSignedDistance(const Zone& zone, const Eigen::Vector2d& p);

// Whether p keeps the rule with every zone inflated by its margin_m + inflate_m.
bool PointClear(const std::vector<Zone>& zones, const Eigen::Vector2d& p, double inflate_m);

// Whether every point of the segment ab keeps the rule (a chord may pass from one inclusion zone
// into an overlapping one).
bool SegmentClear(const std::vector<Zone>& zones, const Eigen::Vector2d& a,
                  const Eigen::Vector2d& b, double inflate_m);

// Every point of the polyline `points` and every chord between them clear, as PointClear and
// SegmentClear would say, with the chords of exclusion zones wholly apart from the polyline's
// bounding box not checked one by one (a rollout's hundreds of chords pass most zones far off).
bool PolylineClear(const std::vector<Zone>& zones, const std::vector<Eigen::Vector2d>& points,
                   double inflate_m);

}  // namespace mspddp
