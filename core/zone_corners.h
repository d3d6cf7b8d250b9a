#pragma once

// The visibility graph's nodes for core/zone_path.h: from, to, and the corners a shortest path
// around the inflated zones can bend at (see there), those not clear of the zones dropped.

#include <Eigen/Core>
#include <vector>

#include "core/zone.h"

namespace mspddp {

// Candidates sit this much beyond the offset, so that chords between them pass the exact check.
inline constexpr double kPush_m = 1e-7;

struct PathNode {
  Eigen::Vector2d p;
  int zone;  // the zone whose corner it is; -1 for from and to, -2 for a fence crossing
};

// [0] from, [1] to, then the clear corners.
std::vector<PathNode> PathCandidates(const std::vector<Zone>& zones, const Eigen::Vector2d& from,
                                     const Eigen::Vector2d& to, double inflate_m);

}  // namespace mspddp
