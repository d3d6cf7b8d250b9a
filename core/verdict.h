#pragma once

// Whether a solved plan meets its mission: per waypoint and goal, how far the plan's end of the
// segment flown to it lies from it, the heading error there, when it is reached, and whether that
// is within tolerance. The solver minimises a penalty on these misses; it does not bound them, so
// a converged solve can still miss by metres (a weak waypoint_weight, an unreachable goal): this
// is what tells the caller.

#include <optional>
#include <string>
#include <vector>

#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/result.h"

namespace mspddp {

// How close a segment's end must come to its waypoint (or the goal) to count as met.
struct EndTolerance {
  double position_m = kDefaultWaypointTolerance_m;  // on the distance in the x-y plane
  // On |heading error|; unset: the heading is not judged (for waypoints whose heading is free).
  std::optional<double> heading_deg = kDefaultHeadingTolerance_deg;
  double altitude_m = kDefaultWaypointTolerance_m;  // on |altitude error| (3D plans)
};

// One waypoint's (or the goal's) verdict: the fields of the proto's WaypointResult.
struct EndVerdict {
  bool met = false;
  double miss_distance_m = 0.0;  // |end position - waypoint position|
  // End heading - waypoint heading, wrapped to (-180, 180]; 0 where the heading is free.
  double heading_error_deg = 0.0;
  double arrival_time_s = 0.0;    // from the start: the durations up to this segment's end
  double altitude_error_m = 0.0;  // end altitude - waypoint altitude (3D plans; else 0)
};

// How far beyond its acceptance radius an end still counts as within it: the augmented
// Lagrangian stops within 1e-6 of the circle (core/augmented_lagrangian.h), and a radius is a
// ground station's figure in metres.
inline constexpr double kRadiusSlack_m = 1e-3;

// The tolerance each waypoint and then the goal is judged by (mission.waypoints.size() + 1): its
// acceptance radius (plus kRadiusSlack_m) where it has one, else the mission's
// waypoint_tolerance_m; the mission's heading_tolerance_deg unless its heading is free.
std::vector<EndTolerance> EndTolerances(const Mission& mission);

// One verdict per segment end of `result`, judged by `tolerances` (one per segment); empty when
// the counts differ (a result that carries no segments). A 3D plan's altitude errors are its end
// z defects, one per segment (AltitudeTrack::end_z_defect_m; empty for a planar plan).
std::vector<EndVerdict> JudgeEnds(const Result<PlanarUav>& result,
                                  const std::vector<EndTolerance>& tolerances,
                                  const std::vector<double>& end_z_defects_m = {});

// JudgeEnds(result, EndTolerances(mission)): one verdict per waypoint, then the goal's.
std::vector<EndVerdict> JudgeMission(const Mission& mission, const Result<PlanarUav>& result);

// Whether every verdict is met (true for none).
bool AllMet(const std::vector<EndVerdict>& verdicts);

// The first verdict not met, said for a message: "waypoint 2 (waypoints[1]) missed by 3.4 m
// (tolerance 1 m)", "goal missed: heading off by 12.3 deg (tolerance 5 deg)", with how many
// more are missed; nullopt when all are met. Waypoints are counted from 1, as a mission is
// read, with the request's index beside it. `tolerances` as given to JudgeEnds.
std::optional<std::string> FirstMiss(const std::vector<EndVerdict>& verdicts,
                                     const std::vector<EndTolerance>& tolerances);

}  // namespace mspddp
