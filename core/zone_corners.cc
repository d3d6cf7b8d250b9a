#include "core/zone_corners.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include "core/zone_clear.h"
#include "core/zone_path.h"

namespace mspddp {
namespace {

using Eigen::Vector2d;

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

std::vector<Vector2d> CounterClockwise(std::vector<Vector2d> v) {
  double twice_area = 0.0;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) twice_area += Cross(v[j], v[i]);
  if (twice_area < 0.0) std::reverse(v.begin(), v.end());
  return v;
}

void AddCorners(const Zone& zone, int index, double offset_m, std::vector<PathNode>* nodes) {
  const double d = offset_m + kPush_m;
  if (zone.shape == Zone::Shape::kCircle) {
    if (zone.inclusion) return;  // a disk has no corner to bend at inside
    const double rho = (zone.radius_m + d) / std::cos(std::numbers::pi / kCircleSides);
    for (int k = 0; k < kCircleSides; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / kCircleSides;
      nodes->push_back({zone.center_m + rho * Vector2d(std::cos(angle), std::sin(angle)), index});
    }
    return;
  }
  const std::vector<Vector2d> v = CounterClockwise(zone.vertices_m);
  const double side = zone.inclusion ? -1.0 : 1.0;  // the path's side: outside or inside
  const size_t n = v.size();
  for (size_t i = 0; i < n; ++i) {
    const Vector2d e1 = (v[i] - v[(i + n - 1) % n]).normalized();
    const Vector2d e2 = (v[(i + 1) % n] - v[i]).normalized();
    if (side * Cross(e1, e2) <= 1e-12) continue;  // not convex towards the path
    const Vector2d n1 = side * Vector2d(e1.y(), -e1.x()), n2 = side * Vector2d(e2.y(), -e2.x());
    const double c = n1.dot(n2);
    if (1.0 + c >= 0.5) {
      nodes->push_back({v[i] + d * (n1 + n2) / (1.0 + c), index});
      continue;
    }
    const Vector2d bisector = (n1 + n2).normalized();
    const double k = d * std::tan(0.25 * std::acos(std::clamp(c, -1.0, 1.0)));
    for (const auto& [normal, edge] : {std::pair{n1, e1}, std::pair{n2, e2}}) {
      const Vector2d plus = v[i] + d * normal + k * edge, minus = v[i] + d * normal - k * edge;
      nodes->push_back({plus.dot(bisector) > minus.dot(bisector) ? plus : minus, index});
    }
  }
}

// A fence's shrunk boundary as segments (offset edges) or one circle.
struct Boundary {
  std::vector<std::pair<Vector2d, Vector2d>> segments;
  std::optional<std::pair<Vector2d, double>> circle;
};

Boundary ShrunkBoundary(const Zone& zone, double offset_m) {
  Boundary out;
  const double d = offset_m + kPush_m;
  if (zone.shape == Zone::Shape::kCircle) {
    if (zone.radius_m > d) out.circle = {zone.center_m, zone.radius_m - d};
    return out;
  }
  const std::vector<Vector2d> v = CounterClockwise(zone.vertices_m);
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const Vector2d e = (v[i] - v[j]).normalized(), inward(-e.y(), e.x());
    out.segments.push_back({v[j] + d * inward, v[i] + d * inward});
  }
  return out;
}

void Crossings(const Boundary& a, const Boundary& b, std::vector<PathNode>* nodes) {
  for (const auto& [p, q] : a.segments) {
    for (const auto& [r, s] : b.segments) {
      const double denom = Cross(q - p, s - r);
      if (denom == 0.0) continue;
      const double t = Cross(r - p, s - r) / denom, u = Cross(r - p, q - p) / denom;
      if (t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0) nodes->push_back({p + t * (q - p), -2});
    }
    if (b.circle) {  // segment against circle
      const Vector2d dd = q - p, f = p - b.circle->first;
      const double qa = dd.squaredNorm(), qb = 2.0 * f.dot(dd);
      const double disc = qb * qb - 4.0 * qa * (f.squaredNorm() - std::pow(b.circle->second, 2));
      for (double sign : {-1.0, 1.0}) {
        const double t = disc >= 0.0 ? (-qb + sign * std::sqrt(disc)) / (2.0 * qa) : -1.0;
        if (t >= 0.0 && t <= 1.0) nodes->push_back({p + t * dd, -2});
      }
    }
  }
  if (a.circle && b.circle) {
    const auto& [c1, r1] = *a.circle;
    const auto& [c2, r2] = *b.circle;
    const double dist = (c2 - c1).norm();
    if (dist <= 0.0 || dist > r1 + r2 || dist < std::abs(r1 - r2)) return;
    const double along = (dist * dist + r1 * r1 - r2 * r2) / (2.0 * dist);
    const double h = std::sqrt(std::max(0.0, r1 * r1 - along * along));
    const Vector2d u = (c2 - c1) / dist, mid = c1 + along * u;
    for (double sign : {-1.0, 1.0})
      nodes->push_back({mid + sign * h * Vector2d(-u.y(), u.x()), -2});
  }
}

}  // namespace

std::vector<PathNode> PathCandidates(const std::vector<Zone>& zones, const Vector2d& from,
                                     const Vector2d& to, double inflate_m) {
  std::vector<PathNode> all = {{from, -1}, {to, -1}};
  for (size_t i = 0; i < zones.size(); ++i) {
    AddCorners(zones[i], static_cast<int>(i), zones[i].margin_m + inflate_m, &all);
  }
  for (size_t i = 0; i < zones.size(); ++i) {
    for (size_t j = i + 1; j < zones.size(); ++j) {
      if (!zones[i].inclusion || !zones[j].inclusion) continue;
      Crossings(ShrunkBoundary(zones[i], zones[i].margin_m + inflate_m),
                ShrunkBoundary(zones[j], zones[j].margin_m + inflate_m), &all);
    }
  }
  std::vector<PathNode> clear(all.begin(), all.begin() + 2);
  for (size_t k = 2; k < all.size(); ++k) {
    if (PointClear(zones, all[k].p, inflate_m)) clear.push_back(all[k]);
  }
  return clear;
}

}  // namespace mspddp
