#pragma once

// The shortest polyline between two points around no-fly zones and inside geofences (PX4's
// rule, core/zone_clear.h), each zone inflated by its margin_m + inflate_m: exclusion shapes grow,
// inclusion shapes shrink. A visibility graph, searched by Dijkstra, over
//   - from and to;
//   - each exclusion circle's circumscribed regular kCircleSides-gon of radius (r + offset), whose
//     vertices lie at (r + offset) / cos(pi / kCircleSides): the polygon contains the inflated
//     disk, so the path is clear of it and at most the path around the disk of that larger
//     radius long (0.5% longer radius for 32 sides);
//   - each polygon corner that is convex towards the path (an exclusion zone's convex vertex, a
//     fence's reflex vertex), offset to the path's side where the two offset edges meet (mitred),
//     or where a corner sharper than 60 degrees would put the mitre beyond twice the offset, two
//     bevel points on the offset edges whose chord is tangent to the offset circle about the
//     vertex: the path clears the corner by the offset without going round a long spike;
//   - the crossings of two fences' shrunk boundaries (a path passing from one fence into an
//     overlapping one bends there).
// Candidates not clear of every other zone are dropped, and every chord is checked exactly
// against the un-polygonised shapes (SegmentClear), so the path is never through a zone; it is
// shortest among paths bending at the candidates, which for polygons and fence crossings is the
// shortest path around the mitred (not rounded) offset shapes.

#include <Eigen/Core>
#include <vector>

#include "absl/status/statusor.h"
#include "core/zone.h"

namespace mspddp {

inline constexpr int kCircleSides = 32;

// from, the bends, to. NotFoundError when no path exists, saying why: "from (x, y) is inside
// zones[1] 'name' inflated by 2.5 m", "to (x, y) is outside every inclusion zone shrunk by its
// margin + 2.5 m", or "no path from (x, y) to (x, y): cut off by zones[0] 'name'" (the first zone
// whose removal opens a path; "by the zones together" where no single one does). InvalidArgument
// for a malformed zone ("zones[2] 'name' has not a simple polygon of at least 3 finite vertices",
// a radius not > 0, a negative margin, anything not finite).
absl::StatusOr<std::vector<Eigen::Vector2d>> ShortestPathAround(const std::vector<Zone>& zones,
                                                                const Eigen::Vector2d& from,
                                                                const Eigen::Vector2d& to,
                                                                double inflate_m);

// The shortest path first, then up to max_count - 1 alternatives, shortest first, for "where it
// fails, try the next alternative": for each zone the shortest path bends around, the shortest
// path that does not bend at the corners it used there, which passes that zone on its other side
// (or around a further zone): a different homotopy class in practice, one Dijkstra per zone.
// Distinct paths only. Errors as ShortestPathAround, except that "no path" does not search for
// the zone that cuts the leg off (one search per zone).
absl::StatusOr<std::vector<std::vector<Eigen::Vector2d>>> PathAlternatives(
    const std::vector<Zone>& zones, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
    double inflate_m, int max_count);

double PolylineLength(const std::vector<Eigen::Vector2d>& points_m);

}  // namespace mspddp
