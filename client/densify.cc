#include "client/densify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace mspddp::client {
namespace {

using planner::v1::TrajectoryPoint;

double Distance(const TrajectoryPoint& a, const TrajectoryPoint& b) {
  return std::hypot(b.x_m() - a.x_m(), b.y_m() - a.y_m());
}

// Distance of p from the segment a-b.
double DistanceToChord(const TrajectoryPoint& p, const TrajectoryPoint& a,
                       const TrajectoryPoint& b) {
  const double dx = b.x_m() - a.x_m(), dy = b.y_m() - a.y_m();
  const double length2 = dx * dx + dy * dy;
  double s = 0;
  if (length2 > 0) {
    s = std::clamp(((p.x_m() - a.x_m()) * dx + (p.y_m() - a.y_m()) * dy) / length2, 0.0, 1.0);
  }
  return std::hypot(p.x_m() - (a.x_m() + s * dx), p.y_m() - (a.y_m() + s * dy));
}

double WrappedDeg(double deg) { return std::abs(std::remainder(deg, 360.0)); }

// Whether the stretch from trajectory[from] to trajectory[to] breaks a rule.
bool Breaks(const std::vector<TrajectoryPoint>& t, int from, int to, double path_length_m,
            const DensifyOptions& o) {
  if (path_length_m > o.max_spacing_m) return true;
  if (WrappedDeg(t[to].heading_deg() - t[from].heading_deg()) > o.max_heading_change_deg) {
    return true;
  }
  for (int k = from + 1; k < to; ++k) {
    if (DistanceToChord(t[k], t[from], t[to]) > o.max_cross_track_m) return true;
  }
  return false;
}

}  // namespace

std::vector<int> SegmentEndIndices(const planner::v1::PlanResult& result) {
  std::vector<int> ends;
  const int n = result.trajectory_size();
  if (n == 0) return ends;
  double end_s = 0;
  int search_from = 0;
  for (int s = 0; s < result.segments_size(); ++s) {
    end_s += result.segments(s).duration_s();
    if (s + 1 == result.segments_size()) {
      ends.push_back(n - 1);
      break;
    }
    for (int i = search_from; i < n; ++i) {
      if (std::abs(result.trajectory(i).t_s() - end_s) < 1e-6) {
        ends.push_back(i);
        search_from = i + 1;
        break;
      }
    }
  }
  return ends;
}

std::vector<DensePoint> DensifyPath(const std::vector<TrajectoryPoint>& t,
                                    const std::vector<int>& must_keep,
                                    const DensifyOptions& options) {
  std::vector<DensePoint> kept;
  const int n = static_cast<int>(t.size());
  if (n == 0) return kept;
  std::vector<bool> forced(n, false);
  for (int i : must_keep) {
    if (i >= 0 && i < n) forced[i] = true;
  }
  forced[n - 1] = true;
  auto keep = [&](int i) {
    if (!kept.empty() && Distance(t[kept.back().index], t[i]) < 1e-3) return;
    kept.push_back({i, 0.0});
  };
  keep(0);
  int from = 0;
  double length_m = 0;  // along the path from `from` to i
  for (int i = 1; i < n; ++i) {
    const double step_m = Distance(t[i - 1], t[i]);
    if (i - 1 > from && Breaks(t, from, i, length_m + step_m, options)) {
      keep(i - 1);
      from = i - 1;
      length_m = 0;
    }
    length_m += step_m;
    if (forced[i]) {
      keep(i);
      from = i;
      length_m = 0;
    }
  }
  // A point the rules kept just before a forced one (closer than min_spacing_m to it) is dropped
  // where the chord past it still keeps the cross-track tolerance: no near-duplicate items, with a
  // tiny acceptance radius, next to each waypoint.
  std::vector<DensePoint> thinned;
  for (size_t k = 0; k < kept.size(); ++k) {
    const bool inner = k > 0 && k + 1 < kept.size();
    if (inner && !forced[kept[k].index] && forced[kept[k + 1].index] &&
        Distance(t[kept[k].index], t[kept[k + 1].index]) < options.min_spacing_m) {
      const int a = thinned.back().index, b = kept[k + 1].index;
      bool within = true;
      for (int i = a + 1; i < b && within; ++i) {
        within = DistanceToChord(t[i], t[a], t[b]) <= options.max_cross_track_m;
      }
      if (within) continue;
    }
    thinned.push_back(kept[k]);
  }
  kept = std::move(thinned);
  // Acceptance radii: half the shorter neighbouring chord, clamped.
  for (size_t k = 0; k < kept.size(); ++k) {
    double chord_m = std::numeric_limits<double>::infinity();
    if (k > 0) chord_m = std::min(chord_m, Distance(t[kept[k - 1].index], t[kept[k].index]));
    if (k + 1 < kept.size()) {
      chord_m = std::min(chord_m, Distance(t[kept[k].index], t[kept[k + 1].index]));
    }
    if (!std::isfinite(chord_m)) chord_m = 2 * options.max_acceptance_radius_m;
    kept[k].acceptance_radius_m =
        std::clamp(chord_m / 2, options.min_acceptance_radius_m, options.max_acceptance_radius_m);
  }
  return kept;
}

}  // namespace mspddp::client
