#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/augmented_lagrangian.h"
#include "core/inequality.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/problem.h"
#include "core/zone.h"
#include "core/zone_constraint.h"
#include "core/zone_solve.h"

namespace mspddp::bench {

// A reproducible zigzag survey: `waypoint_count` waypoints 12 m apart in x, alternating between
// y = 0 and y = 10 m (with a fixed +-2 m wobble so that no two legs are alike), each heading along
// the chord from the previous to the next point; the goal is the next zigzag point. Legs of about
// 16 m and heading changes under 90 deg are flyable inside the paper's [5, 38] s duration bounds
// at 1 m/s with the 30 deg/s turn limit. The other fields are the paper's defaults.
Mission ZigzagMission(int waypoint_count, bool free_durations, int steps_per_segment);

// The end constraints core's SolveMission puts on BuildProblem(mission)'s problem (mirroring
// core/mission.cc): per target an acceptance radius where it has one, and where it is hard an
// equality on its position (unless it has a radius) and its heading (unless free); and the zones'
// path inequalities (ZoneConstraints, core/zone_constraint.h: one per exclusion zone, one for the
// inclusion zones together) at every node of each segment they can reach (ZoneReaches), in
// ZoneConstraints' order, at their margins (extra_m 0: no chord tightening), as core/zone_solve.cc
// gives them. Owns the radii and a copy of the zones (the constraints point into both).
struct MissionEndConstraints {
  EndConstraints<PlanarUav> constraints;
  std::vector<std::unique_ptr<WithinRadius<PlanarUav>>> radii;
  std::unique_ptr<std::vector<Zone>> zones;
  std::vector<KeepZone<PlanarUav>> zone_constraints;
};
MissionEndConstraints EndConstraintsOf(const Mission& mission, const Problem<PlanarUav>& problem);

// The hard missions of issue 14's robustness check. All start at the origin heading 0 deg, legs of
// 5-9 m, in the server's default formulation (continuous shooting, every target hard); the other
// fields are the paper's defaults.
enum class HardMissionKind {
  // 4-8 targets, each heading turned by up to +-100 deg from the last, the leg along the mean of
  // the two headings (a circular arc's chord).
  kSharpTurns,
  // 3-6 targets, each behind the vehicle: at a bearing of 100-170 deg (either side) from its
  // heading at the previous target, reached heading along the leg (turns up to +-170 deg).
  kBehind,
  // A random walk of 15-30 waypoints: each leg's direction turned by up to +-100 deg from the
  // last, each waypoint's heading the bisector of its legs in and out (the goal's: the leg in).
  kRandomWalk,
};
// Reproducible from the seed on any platform (mt19937's raw output, not the <random>
// distributions, whose algorithms the standard leaves to the library).
Mission HardMission(HardMissionKind kind, std::uint32_t seed, int steps_per_segment);

}  // namespace mspddp::bench
