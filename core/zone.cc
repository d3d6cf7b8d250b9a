#include "core/zone.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace mspddp {
namespace {

using Vec = Eigen::Vector2d;

double Cross(const Vec& a, const Vec& b) { return a.x() * b.y() - a.y() * b.x(); }

// The point of segment [a, b] closest to p.
Vec ClosestOnSegment(const Vec& a, const Vec& b, const Vec& p) {
  const Vec ab = b - a;
  const double length2 = ab.squaredNorm();
  if (length2 == 0.0) return a;
  return a + std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) * ab;
}

// Whether the closed segments [a, b] and [c, d] share a point.
bool SegmentsMeet(const Vec& a, const Vec& b, const Vec& c, const Vec& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  const auto on = [](const Vec& p, const Vec& q, const Vec& r, double cross) {
    return cross == 0.0 && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4);
}

double SegmentDistance(const Vec& a, const Vec& b, const Vec& c, const Vec& d) {
  if (SegmentsMeet(a, b, c, d)) return 0.0;
  return std::min({(ClosestOnSegment(c, d, a) - a).norm(), (ClosestOnSegment(c, d, b) - b).norm(),
                   (ClosestOnSegment(a, b, c) - c).norm(), (ClosestOnSegment(a, b, d) - d).norm()});
}

// Even-odd rule (either winding).
bool InsidePolygon(const std::vector<Vec>& v, const Vec& p) {
  bool inside = false;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > p.y()) != (v[j].y() > p.y())) {
      const double x =
          v[j].x() + (p.y() - v[j].y()) * (v[i].x() - v[j].x()) / (v[i].y() - v[j].y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

// The curvature of |p - q| for a fixed point q at distance d: (I - n n^T) / d.
Eigen::Matrix2d PointDistanceHessian(const Vec& n, double d) {
  return (Eigen::Matrix2d::Identity() - n * n.transpose()) / d;
}

double PolygonSignedDistance(const std::vector<Vec>& v, const Vec& p, Vec* gradient,
                             Eigen::Matrix2d* hessian) {
  double best = std::numeric_limits<double>::infinity();
  Vec closest = v[0];
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const Vec q = ClosestOnSegment(v[j], v[i], p);
    const double d = (p - q).norm();
    if (d < best) best = d, closest = q;
  }
  const double sign = InsidePolygon(v, p) ? -1.0 : 1.0;
  // On the boundary itself any unit vector keeps |gradient| = 1.
  const Vec n = best > 0.0 ? Vec((p - closest) / best) : Vec(1.0, 0.0);
  if (gradient != nullptr) *gradient = sign * n;
  if (hessian != nullptr) {
    // Flat where the closest point is inside an edge; a point's curvature where it is a vertex.
    const bool at_vertex =
        std::any_of(v.begin(), v.end(), [&](const Vec& vertex) { return vertex == closest; });
    *hessian = at_vertex && best > 0.0 ? Eigen::Matrix2d(sign * PointDistanceHessian(n, best))
                                       : Eigen::Matrix2d::Zero();
  }
  return sign * best;
}

// The least signed clearance over the chord by sampling (where it crosses the boundary).
double SampledChordClearance(const Zone& zone, const Vec& a, const Vec& b) {
  constexpr int kSamples = 32;
  double least = std::min(Clearance(zone, a), Clearance(zone, b));
  for (int i = 1; i < kSamples; ++i) {
    least = std::min(least, Clearance(zone, a + (b - a) * (static_cast<double>(i) / kSamples)));
  }
  return std::min(least, 0.0);
}

}  // namespace

double SignedDistance(const Zone& zone, const Vec& p, Vec* gradient, Eigen::Matrix2d* hessian) {
  if (zone.shape == Zone::Shape::kCircle) {
    const Vec d = p - zone.center_m;
    const double r = d.norm();
    const Vec n = r > 0.0 ? Vec(d / r) : Vec(1.0, 0.0);
    if (gradient != nullptr) *gradient = n;
    if (hessian != nullptr) {
      *hessian = r > 0.0 ? PointDistanceHessian(n, r) : Eigen::Matrix2d::Zero();
    }
    return r - zone.radius_m;
  }
  return PolygonSignedDistance(zone.vertices_m, p, gradient, hessian);
}

double Clearance(const Zone& zone, const Vec& p, Vec* gradient, Eigen::Matrix2d* hessian) {
  const double sd = SignedDistance(zone, p, gradient, hessian);
  if (!zone.inclusion) return sd;
  if (gradient != nullptr) *gradient = -*gradient;
  if (hessian != nullptr) *hessian = -*hessian;
  return -sd;
}

double ChordClearance(const Zone& zone, const Vec& a, const Vec& b) {
  if (zone.shape == Zone::Shape::kCircle) {
    if (zone.inclusion) {
      // |p - centre| is convex: its largest value on the chord is at an end.
      return zone.radius_m - std::max((a - zone.center_m).norm(), (b - zone.center_m).norm());
    }
    return (ClosestOnSegment(a, b, zone.center_m) - zone.center_m).norm() - zone.radius_m;
  }
  const std::vector<Vec>& v = zone.vertices_m;
  double least = std::numeric_limits<double>::infinity();
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    least = std::min(least, SegmentDistance(a, b, v[j], v[i]));
  }
  // Touching no edge, the chord lies wholly on one side: a's.
  if (least > 0.0 && Clearance(zone, a) > 0.0) return least;
  return SampledChordClearance(zone, a, b);
}

bool IsSimplePolygon(const std::vector<Vec>& v) {
  const size_t n = v.size();
  if (n < 3) return false;
  double area2 = 0.0;
  for (size_t i = 0, j = n - 1; i < n; j = i++) area2 += Cross(v[j], v[i]);
  if (!(std::abs(area2) > 0.0)) return false;
  for (size_t i = 0; i < n; ++i) {
    const Vec &a = v[i], &b = v[(i + 1) % n];
    if (a == b) return false;
    for (size_t k = i + 1; k < n; ++k) {
      const Vec &c = v[k], &d = v[(k + 1) % n];
      const bool next = k == i + 1, wraps = (k + 1) % n == i;
      if (next || wraps) {
        // Neighbours share one vertex; they must not fold back onto each other.
        const Vec& shared = next ? b : a;
        const Vec& other_i = next ? a : b;
        const Vec& other_k = next ? d : c;
        const Vec u = other_i - shared, w = other_k - shared;
        if (Cross(u, w) == 0.0 && u.dot(w) > 0.0) return false;
        continue;
      }
      if (SegmentsMeet(a, b, c, d)) return false;
    }
  }
  return true;
}

FenceBound::FenceBound(const Zone& zone) : zone_(&zone) {
  if (zone.shape != Zone::Shape::kPolygon) return;
  const std::vector<Vec>& v = zone.vertices_m;
  const size_t n = v.size();
  double area2 = 0.0;
  for (size_t i = 0, j = n - 1; i < n; j = i++) area2 += Cross(v[j], v[i]);
  const double winding = area2 > 0.0 ? 1.0 : -1.0;  // counter-clockwise: +1
  convex_ = n >= 3;
  for (size_t i = 0; i < n && convex_; ++i) {
    const Vec e = v[(i + 1) % n] - v[i], f = v[(i + 2) % n] - v[(i + 1) % n];
    convex_ = winding * Cross(e, f) >= 0.0;
    // Inward: to the left of a counter-clockwise edge.
    inward_normals_.push_back(winding * Vec(-e.y(), e.x()).normalized());
  }
}

double FenceBound::operator()(const Vec& p) const {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (zone_->shape == Zone::Shape::kCircle) return zone_->radius_m - (p - zone_->center_m).norm();
  if (!convex_) return kNone;
  double least = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < inward_normals_.size(); ++i) {
    least = std::min(least, inward_normals_[i].dot(p - zone_->vertices_m[i]));
  }
  return least > 0.0 ? least : kNone;
}

double FenceBound::OverBox(const Vec& lo, const Vec& hi) const {
  // Both bounds are concave in p (a circle's r - |p - c|, a convex polygon's least edge
  // distance): their least over a box is at a corner.
  const std::array<Vec, 4> corners = {lo, Vec(hi.x(), lo.y()), hi, Vec(lo.x(), hi.y())};
  double least = std::numeric_limits<double>::infinity();
  for (const Vec& corner : corners) least = std::min(least, (*this)(corner));
  return least;
}

double MissionClearance(const std::vector<Zone>& zones, const Vec& p) {
  double exclusion = std::numeric_limits<double>::infinity();
  double inclusion = -std::numeric_limits<double>::infinity();
  bool any_inclusion = false;
  for (const Zone& zone : zones) {
    const double c = Clearance(zone, p) - zone.margin_m;
    if (zone.inclusion) {
      any_inclusion = true;
      inclusion = std::max(inclusion, c);
    } else {
      exclusion = std::min(exclusion, c);
    }
  }
  return any_inclusion ? std::min(exclusion, inclusion) : exclusion;
}

}  // namespace mspddp
