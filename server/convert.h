#pragma once

// The one place where the wire types (mspddp.planner.v1) meet the core's types. No solver logic.

#include "absl/status/status.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/result.h"
#include "core/solver.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::server {

namespace pb = ::mspddp::planner::v1;

// A request already accepted by ValidateRequest; unset vehicle and options give the paper's values.
Mission ToMission(const pb::PlanRequest& request);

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
void ToPlanResult(const Result<PlanarUav>& result, const TrajectoryOutput& output,
                  pb::PlanResult* out);

}  // namespace mspddp::server
