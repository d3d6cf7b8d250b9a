#pragma once

// The one place where the wire types (mspddp.planner.v1) meet the core's types. No solver logic.

#include <string>

#include "absl/status/status.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/result.h"
#include "core/solver.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::server {

namespace pb = ::mspddp::planner::v1;

// Unset fields (and the Vehicle's zero ones, proto3 cannot tell them apart) keep Mission{}'s
// defaults, as the proto says. Any request converts; MissionViolations judges the result.
Mission ToMission(const pb::PlanRequest& request);

// The request's path of a field that MissionViolations names in the Mission:
// "waypoints[2].x_m" -> "waypoints[2].pose.x_m", "speed_m_s" -> "vehicle.speed_m_s",
// "min_segment_duration_s" -> "options.min_segment_duration_s"; start and goal paths stay.
std::string ToRequestField(const std::string& mission_field);

// Only the stopping rule comes from the request; callbacks, cancel and deadline are the caller's.
SolveOptions ToSolveOptions(const pb::SolverOptions& options);

void ToProgress(const IterationInfo& info, pb::Progress* progress);

pb::PlanStatus ToPlanStatus(SolveStatus status);

// Which of the result's trajectory points go out (PlanRequest.trajectory_stride, omit_trajectory).
struct TrajectoryOutput {
  int stride = 1;  // every stride-th point of each segment, and the final point
  bool omit = false;
};
TrajectoryOutput ToTrajectoryOutput(const pb::PlanRequest& request);

// Headings go out in degrees in TrajectoryPoint and in radians in Defect, as the proto says.
// waypoint_results judge `result` against `mission` (core/verdict.h). The status, in order: a
// stopped or failed solve FAILED, the iteration limit MAX_ITERATIONS (both keep their status
// whatever the verdicts: the solve did not finish), a converged one WAYPOINTS_MISSED when a
// waypoint or the goal is missed (the message names the first), else CONVERGED.
void ToPlanResult(const Mission& mission, const Result<PlanarUav>& result,
                  const TrajectoryOutput& output, pb::PlanResult* out);

}  // namespace mspddp::server
