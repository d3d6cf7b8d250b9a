#pragma once

// Missions with altitudes: the Dubins airplane (core/dubins_airplane.h) flies a mission whose
// poses all carry z_m. Its problem is the planar one (BuildProblem: the same segments, duration
// bounds and first durations, which already allow for the climbs) lifted to the airplane's state,
// and its result splits back into the planar result and the altitudes beside it, so that the
// verdicts, the zones and the output read a 3D plan as they read a planar one.

#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/dubins_airplane.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/problem.h"
#include "core/result.h"
#include "core/solver.h"

namespace mspddp {

// How a planar problem becomes the airplane's: the altitudes of its start and of each segment's
// target (segments + 1 values), the climb rate's bounds and weight, and the weight on an end's
// altitude mismatch.
struct Lift {
  std::vector<double> altitudes_m;  // start, then each segment's target
  double max_climb_rate_m_s = 1.0;
  double max_sink_rate_m_s = 1.0;
  double climb_weight = kDefaultClimbWeight;  // R on the climb rate: 1/2 R w^2 dt
  double altitude_weight = 20.0;              // W on the end's z defect
};

// `planar` with z appended to every state (targets, start, initial starts) and the climb rate to
// every control (initial controls: a steady climb over each segment, by its first duration); the
// model keeps the speed and the wind. End and path costs are not carried over (none may be set).
Problem<DubinsAirplane> LiftToAirplane(const Problem<PlanarUav>& planar, const Lift& lift);

// The lift of a mission with altitudes: its poses' z_m, its climb and sink rates
// (ClimbRate_m_s, SinkRate_m_s), Mission::climb_weight and waypoint_weight.
Lift MissionLift(const Mission& mission);

// BuildProblem(mission) lifted by MissionLift: InvalidArgument as BuildProblem.
absl::StatusOr<Problem<DubinsAirplane>> BuildAirplaneProblem(const Mission& mission);

// SolveMission for a mission with altitudes: the same end constraints (a hard target's z too,
// whatever its acceptance radius, which is horizontal) and zones (upright prisms: the path's x-y
// keeps them at every altitude).
absl::Status SolveAirplaneMission(const Mission& mission, const SolveOptions& options,
                                  Solver<DubinsAirplane>* solver, Result<DubinsAirplane>* result);

// A 3D plan's altitudes, point by point beside the planar result SplitAltitude makes of it.
struct AltitudeTrack {
  std::vector<double> z_m;             // per trajectory point
  std::vector<double> climb_rate_m_s;  // per trajectory point: the control w
  std::vector<double> end_z_m;         // per segment: its end's altitude
  std::vector<double> end_z_defect_m;  // per segment: its end's z minus its target's
};

// `airplane` as the planar result of its horizontal motion (x, y, heading, a_y; every other field
// copied) and the altitudes (reusing both outputs' storage).
void SplitAltitude(const Result<DubinsAirplane>& airplane, Result<PlanarUav>* planar,
                   AltitudeTrack* altitude);

// Both models' solvers and the 3D result's storage, for a caller that solves missions of either
// kind (a server's worker): each allocates its workspace on first use only.
struct MissionSolvers {
  Solver<PlanarUav> planar;
  Solver<DubinsAirplane> airplane;
  Result<DubinsAirplane> airplane_result;
};

// SolveMission, or SolveAirplaneMission where the mission has altitudes, its result split by
// SplitAltitude into *result and *altitude (emptied for a planar plan).
absl::Status SolveAnyMission(const Mission& mission, const SolveOptions& options,
                             MissionSolvers* solvers, Result<PlanarUav>* result,
                             AltitudeTrack* altitude);

}  // namespace mspddp
