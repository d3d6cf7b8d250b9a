#include "core/zone_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/zone_clear.h"
#include "core/zone_corners.h"

namespace mspddp {
namespace {

using Eigen::Vector2d;

using Node = PathNode;

// Dijkstra from node 0 to node 1 over the visibility graph, ordered by the distance so far plus
// the straight distance left (A*: a consistent bound, so still the shortest), chords checked
// lazily; the node indices of the path, or empty.
std::vector<int> Search(const std::vector<Zone>& zones, const std::vector<Node>& nodes,
                        const std::vector<bool>& banned, double inflate_m) {
  const size_t n = nodes.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity()), left(n);
  for (size_t k = 0; k < n; ++k) left[k] = (nodes[1].p - nodes[k].p).norm();
  std::vector<int> parent(n, -1);
  std::vector<bool> done(n, false);
  dist[0] = 0.0;
  while (true) {
    int u = -1;
    for (size_t k = 0; k < n; ++k) {
      if (!done[k] && std::isfinite(dist[k]) && (u < 0 || dist[k] + left[k] < dist[u] + left[u])) {
        u = k;
      }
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

// InvalidArgument for a zone the geometry cannot take (validation proper is the mission's).
absl::Status CheckZones(const std::vector<Zone>& zones) {
  for (size_t i = 0; i < zones.size(); ++i) {
    const Zone& z = zones[i];
    std::string problem;
    if (!(z.margin_m >= 0.0) || !std::isfinite(z.margin_m)) problem = "a margin not >= 0";
    if (z.shape == Zone::Shape::kCircle &&
        (!(z.radius_m > 0.0) || !std::isfinite(z.radius_m) || !z.center_m.allFinite())) {
      problem = "a radius not > 0 or a centre not finite";
    }
    if (z.shape == Zone::Shape::kPolygon) {
      bool finite = true;
      for (const Vector2d& v : z.vertices_m) finite = finite && v.allFinite();
      if (!finite || !IsSimplePolygon(z.vertices_m)) {
        problem = "not a simple polygon of at least 3 finite vertices";
      }
    }
    if (!problem.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(ZoneName(zones, i), " has ", problem));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckEndpoint(const std::vector<Zone>& zones, const Vector2d& p, const char* which,
                           double inflate_m) {
  bool fenced = false, inside = false;
  for (size_t i = 0; i < zones.size(); ++i) {
    const Zone& z = zones[i];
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
  if (absl::Status s = CheckZones(zones); !s.ok()) return s;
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
    const std::vector<Node> nodes = PathCandidates(others, from, to, inflate_m);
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
  const std::vector<Node> nodes = PathCandidates(zones, from, to, inflate_m);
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
