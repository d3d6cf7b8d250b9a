#pragma once

// No-fly zones and geofences in the local plane, and the geometry the planner needs of them: the
// signed clearance of a point (positive on the side the path must keep) with its gradient, the
// least clearance along a chord, and whether a polygon is simple.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace mspddp {

struct Zone {
  enum class Shape { kCircle, kPolygon };
  Shape shape = Shape::kCircle;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  // kCircle
  double radius_m = 0.0;                               // kCircle, > 0
  // kPolygon: a simple polygon, either winding, the last vertex not repeating the first.
  std::vector<Eigen::Vector2d> vertices_m;
  bool inclusion = false;  // false: keep out; true: stay inside (a geofence)
  double margin_m = 0.0;   // the clearance the path keeps from the boundary, >= 0
  std::string name;
};

// The signed distance from p to the zone's boundary, positive outside the shape, with its
// gradient in p (a unit vector, away from the shape; at a circle's centre any unit vector) and
// its Hessian (piecewise exact: zero where the closest boundary point lies inside a polygon's
// edge, a point's curvature where it is a vertex or on a circle).
double SignedDistance(const Zone& zone, const Eigen::Vector2d& p,
                      Eigen::Vector2d* gradient = nullptr, Eigen::Matrix2d* hessian = nullptr);

// The distance from p to the boundary on the side the path keeps: SignedDistance for an
// exclusion zone, its negative for an inclusion zone; negative on the wrong side.
double Clearance(const Zone& zone, const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr,
                 Eigen::Matrix2d* hessian = nullptr);

// The least Clearance over the chord from a to b (exact; on the wrong side, at most the least of
// sampled points and never positive).
double ChordClearance(const Zone& zone, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

// Whether the polygon's edges meet only at shared vertices of neighbouring edges (and it has at
// least 3 vertices and a non-zero area).
bool IsSimplePolygon(const std::vector<Eigen::Vector2d>& vertices_m);

// Whether p is inside the zone's shape (on the boundary counts as inside).
inline bool Inside(const Zone& zone, const Eigen::Vector2d& p) {
  return SignedDistance(zone, p) <= 0.0;
}

// A cheap lower bound on an inclusion zone's Clearance: exact for a circle and, inside it, for a
// convex polygon (the least distance to its edges' lines); -infinity where there is none (outside
// a convex polygon, or a non-convex one). The solver's fast path for nodes deep inside a fence.
class FenceBound {
 public:
  explicit FenceBound(const Zone& zone);
  double operator()(const Eigen::Vector2d& p) const;
  // The least of operator() over the box [lo, hi] (the same -infinity where not inside).
  double OverBox(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;

 private:
  const Zone* zone_;
  bool convex_ = false;
  std::vector<Eigen::Vector2d> inward_normals_;  // unit, one per edge (from vertex i)
};

// PX4's rule for a point: outside every exclusion zone and inside at least one inclusion zone
// where there are any, each by its margin. The point's clearance from the rule's boundary beyond
// the margins: the least over exclusion zones of Clearance - margin, and the largest over
// inclusion zones of the same (none: +infinity).
double MissionClearance(const std::vector<Zone>& zones, const Eigen::Vector2d& p);

}  // namespace mspddp
