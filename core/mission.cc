#include "core/mission.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/biarc.h"
#include "core/hard_targets.h"
#include "core/validation.h"

namespace mspddp {
namespace {

PlanarUav::State ToState(const Pose2D& pose) {
  return PlanarUav::State(pose.x_m, pose.y_m, WrapAngle(DegToRad(pose.heading_deg)));
}

// The flight time along the biarc from `from` to `to`, within the bounds (the paper's 18 s where
// there is no biarc).
double PathDuration(const Mission& m, const PlanarUav::State& from, const PlanarUav::State& to) {
  const std::optional<Biarc> biarc = FitBiarc(from[0], from[1], from[2], to[0], to[1], to[2]);
  double duration_s = biarc ? biarc->length_m() / m.speed_m_s : kPaperSegmentDuration_s;
  if (!std::isfinite(duration_s)) duration_s = m.max_segment_duration_s;
  return std::clamp(duration_s, m.min_segment_duration_s, m.max_segment_duration_s);
}

}  // namespace

std::optional<double> InitialSegmentDuration(const Mission& mission) {
  if (mission.initial_segment_duration_s || mission.free_durations) {
    return mission.initial_segment_duration_s;
  }
  return kPaperSegmentDuration_s;
}

absl::StatusOr<Problem<PlanarUav>> BuildProblem(const Mission& mission) {
  if (absl::Status status = ViolationsStatus("mission", MissionViolations(mission)); !status.ok()) {
    return status;
  }
  Problem<PlanarUav> problem;
  problem.model.speed_m_s = mission.speed_m_s;
  problem.start = ToState(mission.start);
  problem.control_weight.setConstant(mission.control_weight);
  const double max_accel = DegToRad(mission.max_lateral_accel_deg_s2);
  problem.control_min.setConstant(-max_accel);
  problem.control_max.setConstant(max_accel);
  problem.shooting = mission.shooting;
  problem.segments.reserve(mission.waypoints.size() + 1);
  const std::optional<double> initial_s = InitialSegmentDuration(mission);
  const auto add_segment = [&](const Pose2D& target) {
    Segment<PlanarUav> segment;
    segment.steps = mission.steps_per_segment;
    segment.target = ToState(target);
    segment.endpoint_weight.setConstant(mission.waypoint_weight);
    const PlanarUav::State& from =
        problem.segments.empty() ? problem.start : problem.segments.back().target;
    segment.initial_duration_s = initial_s.value_or(PathDuration(mission, from, segment.target));
    segment.min_duration_s = mission.min_segment_duration_s;
    segment.max_duration_s = mission.max_segment_duration_s;
    segment.duration_free = mission.free_durations;
    problem.segments.push_back(segment);
  };
  for (const Pose2D& waypoint : mission.waypoints) add_segment(waypoint);
  add_segment(mission.goal);
  return problem;
}

absl::Status SolveMission(const Mission& mission, const SolveOptions& options,
                          Solver<PlanarUav>* solver, Result<PlanarUav>* result) {
  absl::StatusOr<Problem<PlanarUav>> problem = BuildProblem(mission);
  if (!problem.ok()) return problem.status();
  if (!mission.hard_waypoints || mission.waypoints.empty()) {
    return solver->Solve(*problem, options, result);
  }
  std::vector<bool> hard(problem->segments.size(), true);
  hard.back() = false;  // the goal stays penalised
  return SolveWithHardTargets(solver, *problem, hard, options, HardTargetOptions{}, result);
}

Mission PaperScenario2(bool free_durations) {
  Mission mission;
  mission.start = {0.0, 0.0, 0.0};
  mission.waypoints = {{8.0, 12.0, 60.0}, {23.0, 18.0, 30.0}};
  mission.goal = {28.0, 33.0, 90.0};
  mission.free_durations = free_durations;
  return mission;
}

Mission PaperScenario1(int case_index) {
  static constexpr Pose2D kWaypoints[] = {{5, 13, 90},  {8, 13, 60}, {10, 10, 60},
                                          {13, 10, 60}, {13, 7, 60}, {16, 7, 45}};
  Mission mission;
  mission.start = {0.0, 0.0, 0.0};
  const int index = std::clamp(case_index, 1, 6) - 1;
  mission.waypoints = {kWaypoints[index]};
  mission.goal = {20.0, 22.0, case_index >= 5 ? 90.0 : 0.0};
  return mission;
}

}  // namespace mspddp
