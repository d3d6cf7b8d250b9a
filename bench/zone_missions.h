#pragma once

// Reproducible zone missions for the benchmarks and the peer: the two speed cases, in the
// server's default formulation (continuous shooting, every target hard).

#include "core/mission.h"

namespace mspddp::bench {

// The paper's scenario 2 with three keep-out discs and a keep-out triangle across its legs'
// chords (each leg must bend round one), no point inside any.
Mission Scenario2WithZones();

// ZigzagMission(waypoint_count) inside a rectangular fence 10 m beyond its points, with
// `discs` keep-out discs of radius 1 m on the chords of evenly spaced legs.
Mission FencedZigzag(int waypoint_count, int discs);

}  // namespace mspddp::bench
