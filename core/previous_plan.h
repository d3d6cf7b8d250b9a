#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace mspddp {

// One segment of a plan to start from: what re-planning after an edit reuses (core/warm_start.h).
struct PreviousSegment {
  double duration_s = 0.0;
  // The control at each step, a_y in m/s^2 (PlanarUav's): steps_per_segment values.
  std::vector<double> lateral_accel_m_s2;
  // In the continuous mode, where the segment started (its shooting state): x_m, y_m and the
  // heading in degrees, as the plan flew it. Unset: the mission's default start.
  std::optional<double> start_x_m, start_y_m, start_heading_deg;
  // SegmentKey of what the segment was solved for, set only for a converged plan; 0: unknown.
  uint64_t key = 0;
};

// A previous plan of the same mission, or of one before an edit (a waypoint moved, inserted or
// deleted): the first iterate of the next solve. It carries everything it needs, so any server
// can use it.
struct PreviousPlan {
  std::vector<PreviousSegment> segments;  // one per segment of the plan it was: in order
};

}  // namespace mspddp
