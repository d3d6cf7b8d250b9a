#pragma once

#include "core/mission.h"

namespace mspddp::bench {

// A reproducible zigzag survey: `waypoint_count` waypoints 12 m apart in x, alternating between
// y = 0 and y = 10 m (with a fixed +-2 m wobble so that no two legs are alike), each heading along
// the chord from the previous to the next point; the goal is the next zigzag point. Legs of about
// 16 m and heading changes under 90 deg are flyable inside the paper's [5, 38] s duration bounds
// at 1 m/s with the 30 deg/s turn limit. The other fields are the paper's defaults.
Mission ZigzagMission(int waypoint_count, bool free_durations, int steps_per_segment);

}  // namespace mspddp::bench
