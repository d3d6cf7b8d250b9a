#include "core/mission.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/biarc.h"
#include "core/hard_targets.h"

namespace mspddp {
namespace {

PlanarUav::State ToState(const Pose2D& pose) {
  return PlanarUav::State(pose.x_m, pose.y_m, WrapAngle(DegToRad(pose.heading_deg)));
}

absl::Status CheckBounded(double value, double max_abs, const std::string& field) {
  if (std::isfinite(value) && std::abs(value) <= max_abs) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": must be finite and within +-", max_abs, ", got ", value));
}

absl::Status CheckPose(const Pose2D& pose, const std::string& field) {
  for (auto status : {CheckBounded(pose.x_m, kMaxCoordinate_m, field + ".x_m"),
                      CheckBounded(pose.y_m, kMaxCoordinate_m, field + ".y_m"),
                      CheckBounded(pose.heading_deg, kMaxHeading_deg, field + ".heading_deg")}) {
    if (!status.ok()) return status;
  }
  return absl::OkStatus();
}

// value > 0, and min <= value <= max.
absl::Status CheckPositive(double value, const char* field,
                           double max = std::numeric_limits<double>::max(), double min = 0.0) {
  if (std::isfinite(value) && value > 0.0 && value >= min && value <= max) {
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite, positive and within [",
                                                 min, ", ", max, "], got ", value));
}

// The initial duration of every segment, when one is given or MSDDP's default applies.
std::optional<double> GivenInitialDuration(const Mission& m) {
  if (m.initial_segment_duration_s || m.free_durations) return m.initial_segment_duration_s;
  return kPaperSegmentDuration_s;
}

// The flight time along the biarc from `from` to `to`, within the bounds (the paper's 18 s where
// there is no biarc).
double PathDuration(const Mission& m, const PlanarUav::State& from, const PlanarUav::State& to) {
  const std::optional<Biarc> biarc = FitBiarc(from[0], from[1], from[2], to[0], to[1], to[2]);
  double duration_s = biarc ? biarc->length_m() / m.speed_m_s : kPaperSegmentDuration_s;
  if (!std::isfinite(duration_s)) duration_s = m.max_segment_duration_s;
  return std::clamp(duration_s, m.min_segment_duration_s, m.max_segment_duration_s);
}

absl::Status CheckMission(const Mission& m) {
  for (auto status :
       {CheckPose(m.start, "start"), CheckPose(m.goal, "goal"),
        CheckPositive(m.speed_m_s, "speed_m_s", kMaxSpeed_m_s, kMinSpeed_m_s),
        CheckPositive(m.max_lateral_accel_deg_s2, "max_lateral_accel_deg_s2",
                      kMaxLateralAccel_deg_s2),
        CheckPositive(m.min_segment_duration_s, "min_segment_duration_s", kMaxSegmentDuration_s),
        CheckPositive(m.max_segment_duration_s, "max_segment_duration_s", kMaxSegmentDuration_s),
        CheckPositive(GivenInitialDuration(m).value_or(1.0), "initial_segment_duration_s",
                      kMaxSegmentDuration_s),
        CheckPositive(m.control_weight, "control_weight", kMaxWeight, kMinControlWeight)}) {
    if (!status.ok()) return status;
  }
  for (size_t i = 0; i < m.waypoints.size(); ++i) {
    if (auto status = CheckPose(m.waypoints[i], absl::StrCat("waypoints[", i, "]")); !status.ok()) {
      return status;
    }
  }
  if (m.steps_per_segment < 1) return absl::InvalidArgumentError("steps_per_segment: must be >= 1");
  if (!(std::isfinite(m.waypoint_weight) && m.waypoint_weight >= 0.0 &&
        m.waypoint_weight <= kMaxWeight)) {
    return absl::InvalidArgumentError(absl::StrCat("waypoint_weight: must lie in [0, ", kMaxWeight,
                                                   "], got ", m.waypoint_weight));
  }
  if (m.min_segment_duration_s > m.max_segment_duration_s) {
    return absl::InvalidArgumentError("min_segment_duration_s: exceeds max_segment_duration_s");
  }
  const std::optional<double> initial_s = GivenInitialDuration(m);
  if (initial_s &&
      (*initial_s < m.min_segment_duration_s || *initial_s > m.max_segment_duration_s)) {
    return absl::InvalidArgumentError("initial_segment_duration_s: outside the duration bounds");
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Problem<PlanarUav>> BuildProblem(const Mission& mission) {
  if (absl::Status status = CheckMission(mission); !status.ok()) return status;
  Problem<PlanarUav> problem;
  problem.model.speed_m_s = mission.speed_m_s;
  problem.start = ToState(mission.start);
  problem.control_weight.setConstant(mission.control_weight);
  const double max_accel = DegToRad(mission.max_lateral_accel_deg_s2);
  problem.control_min.setConstant(-max_accel);
  problem.control_max.setConstant(max_accel);
  problem.shooting = mission.shooting;
  problem.segments.reserve(mission.waypoints.size() + 1);
  const std::optional<double> initial_s = GivenInitialDuration(mission);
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
