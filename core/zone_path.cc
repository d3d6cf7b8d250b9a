#include "core/zone_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/zone_clear.h"

namespace mspddp {
namespace {

using Eigen::Vector2d;

// Candidates sit this much beyond the offset, so that chords between them pass the exact check.
constexpr double kPush_m = 1e-7;

struct Node {
  Vector2d p;
  int zone;  // the zone whose corner it is; -1 for from and to, -2 for a fence crossing
};

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

std::vector<Vector2d> CounterClockwise(std::vector<Vector2d> v) {
  double twice_area = 0.0;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) twice_area += Cross(v[j], v[i]);
  if (twice_area < 0.0) std::reverse(v.begin(), v.end());
  return v;
}

void AddCorners(const Zone& zone, int index, double offset_m, std::vector<Node>* nodes) {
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

void Crossings(const Boundary& a, const Boundary& b, std::vector<Node>* nodes) {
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

std::vector<Node> Candidates(const std::vector<Zone>& zones, const Vector2d& from,
                             const Vector2d& to, double inflate_m) {
  std::vector<Node> all = {{from, -1}, {to, -1}};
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
  std::vector<Node> clear(all.begin(), all.begin() + 2);
  for (size_t k = 2; k < all.size(); ++k) {
    if (PointClear(zones, all[k].p, inflate_m)) clear.push_back(all[k]);
  }
  return clear;
}

// Dijkstra from node 0 to node 1 over the visibility graph, chords checked lazily; the node
// indices of the path, or empty.
std::vector<int> Search(const std::vector<Zone>& zones, const std::vector<Node>& nodes,
                        const std::vector<bool>& banned, double inflate_m) {
  const size_t n = nodes.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<bool> done(n, false);
  dist[0] = 0.0;
  while (true) {
    int u = -1;
    for (size_t k = 0; k < n; ++k) {
      if (!done[k] && std::isfinite(dist[k]) && (u < 0 || dist[k] < dist[u])) u = k;
    }
    if (u < 0) return {};
    if (u == 1) break;
    done[u] = true;
    for (size_t k = 1; k < n; ++k) {
      if (done[k] || banned[k]) continue;
      const double through = dist[u] + (nodes[k].p - nodes[u].p).norm();
      if (through < dist[k] && SegmentClear(zones, nodes[u].p, nodes[k].p, inflate_m)) {
        dist[k] = through;
        parent[k] = u;
      }
    }
  }
  std::vector<int> path;
  for (int k = 1; k >= 0; k = parent[k]) path.push_back(k);
  std::reverse(path.begin(), path.end());
  return path;
}

std::string Point(const Vector2d& p) { return absl::StrFormat("(%g, %g)", p.x(), p.y()); }
std::string ZoneName(const std::vector<Zone>& zones, size_t i) {
  return absl::StrCat("zones[", i, "] '", zones[i].name, "'");
}

std::string Plus(double inflate_m) {
  return inflate_m > 0.0 ? absl::StrCat(" + ", inflate_m, " m") : "";
}

absl::Status CheckEndpoint(const std::vector<Zone>& zones, const Vector2d& p, const char* which,
                           double inflate_m) {
  bool fenced = false, inside = false;
  for (size_t i = 0; i < zones.size(); ++i) {
    const Zone& z = zones[i];
    const bool bad_circle = z.shape == Zone::Shape::kCircle && !(z.radius_m > 0.0);
    if (bad_circle || (z.shape == Zone::Shape::kPolygon && z.vertices_m.size() < 3) ||
        !std::isfinite(z.margin_m + z.radius_m + z.center_m.sum())) {
      return absl::InvalidArgumentError(absl::StrCat(ZoneName(zones, i), " is malformed"));
    }
    const double clearance_m = (z.inclusion ? -1.0 : 1.0) * ShapeSignedDistance(z, p);
    const bool ok = clearance_m >= z.margin_m + inflate_m - kZoneTolerance_m;
    fenced = fenced || z.inclusion;
    inside = inside || (z.inclusion && ok);
    if (!z.inclusion && !ok) {
      return absl::NotFoundError(absl::StrCat(which, " ", Point(p), " is inside ",
                                              ZoneName(zones, i), " inflated by its margin",
                                              Plus(inflate_m)));
    }
  }
  if (fenced && !inside) {
    return absl::NotFoundError(absl::StrCat(which, " ", Point(p),
                                            " is outside every inclusion zone shrunk by its margin",
                                            Plus(inflate_m)));
  }
  return absl::OkStatus();
}

// The path's node indices with `banned` nodes excluded, after the endpoints' checks.
absl::StatusOr<std::vector<int>> Shortest(const std::vector<Zone>& zones,
                                          const std::vector<Node>& nodes,
                                          const std::vector<bool>& banned, double inflate_m) {
  const Vector2d& from = nodes[0].p;
  const Vector2d& to = nodes[1].p;
  if (absl::Status s = CheckEndpoint(zones, from, "from", inflate_m); !s.ok()) return s;
  if (absl::Status s = CheckEndpoint(zones, to, "to", inflate_m); !s.ok()) return s;
  if (SegmentClear(zones, from, to, inflate_m)) return std::vector<int>{0, 1};
  std::vector<int> path = Search(zones, nodes, banned, inflate_m);
  if (!path.empty()) return path;
  return absl::NotFoundError(absl::StrCat("no path from ", Point(from), " to ", Point(to)));
}

// Why no path exists: the first zone whose removal opens one.
absl::Status CutOff(const std::vector<Zone>& zones, const Vector2d& from, const Vector2d& to,
                    double inflate_m) {
  const std::string head = absl::StrCat("no path from ", Point(from), " to ", Point(to));
  // Exclusion zones first: a wall across a fence is the wall's fault, not the fence's.
  std::vector<size_t> order;
  for (bool inclusion : {false, true}) {
    for (size_t i = 0; i < zones.size(); ++i) {
      if (zones[i].inclusion == inclusion) order.push_back(i);
    }
  }
  for (size_t i : order) {
    std::vector<Zone> others = zones;
    others.erase(others.begin() + i);
    const std::vector<Node> nodes = Candidates(others, from, to, inflate_m);
    if (Shortest(others, nodes, std::vector<bool>(nodes.size(), false), inflate_m).ok()) {
      return absl::NotFoundError(absl::StrCat(head, ": cut off by ", ZoneName(zones, i)));
    }
  }
  return absl::NotFoundError(absl::StrCat(head, ": cut off by the zones together"));
}

std::vector<Vector2d> Points(const std::vector<Node>& nodes, const std::vector<int>& path) {
  std::vector<Vector2d> out;
  for (int k : path) out.push_back(nodes[k].p);
  return out;
}

}  // namespace

double PolylineLength(const std::vector<Vector2d>& points_m) {
  double length_m = 0.0;
  for (size_t k = 1; k < points_m.size(); ++k) length_m += (points_m[k] - points_m[k - 1]).norm();
  return length_m;
}

absl::StatusOr<std::vector<Vector2d>> ShortestPathAround(const std::vector<Zone>& zones,
                                                         const Vector2d& from, const Vector2d& to,
                                                         double inflate_m) {
  absl::StatusOr<std::vector<std::vector<Vector2d>>> paths =
      PathAlternatives(zones, from, to, inflate_m, 1);
  if (absl::IsNotFound(paths.status()) && absl::StartsWith(paths.status().message(), "no path")) {
    return CutOff(zones, from, to, inflate_m);
  }
  if (!paths.ok()) return paths.status();
  return paths->front();
}

absl::StatusOr<std::vector<std::vector<Vector2d>>> PathAlternatives(const std::vector<Zone>& zones,
                                                                    const Vector2d& from,
                                                                    const Vector2d& to,
                                                                    double inflate_m,
                                                                    int max_count) {
  const std::vector<Node> nodes = Candidates(zones, from, to, inflate_m);
  absl::StatusOr<std::vector<int>> best =
      Shortest(zones, nodes, std::vector<bool>(nodes.size(), false), inflate_m);
  if (!best.ok()) return best.status();
  std::vector<std::vector<int>> found = {*best};
  for (size_t i = 0; i < zones.size() && max_count > 1; ++i) {
    std::vector<bool> banned(nodes.size(), false);
    bool used = false;
    for (int k : *best) {
      if (nodes[k].zone == static_cast<int>(i)) banned[k] = used = true;
    }
    if (!used) continue;
    std::vector<int> other = Search(zones, nodes, banned, inflate_m);
    if (!other.empty() && std::find(found.begin(), found.end(), other) == found.end()) {
      found.push_back(other);
    }
  }
  std::vector<std::vector<Vector2d>> out;
  for (const std::vector<int>& path : found) out.push_back(Points(nodes, path));
  std::sort(out.begin() + 1, out.end(),
            [](const auto& a, const auto& b) { return PolylineLength(a) < PolylineLength(b); });
  if (out.size() > static_cast<size_t>(std::max(max_count, 1))) out.resize(std::max(max_count, 1));
  return out;
}

}  // namespace mspddp
