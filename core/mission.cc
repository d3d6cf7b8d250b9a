#include "core/mission.h"

#include <algorithm>
#include <cmath>

#include "core/alternative_starts.h"
#include "core/angles.h"
#include "core/augmented_lagrangian.h"
#include "core/biarc.h"
#include "core/inequality.h"
#include "core/mission_constraints.h"
#include "core/validation.h"
#include "core/warm_start.h"
#include "core/zone_guess.h"
#include "core/zone_solve.h"

namespace mspddp {
namespace {

const TargetSpec kDefaultTargetSpec{};

PlanarUav::State ToState(const Pose2D& pose) {
  return PlanarUav::State(pose.x_m, pose.y_m, WrapAngle(DegToRad(pose.heading_deg)));
}

// The flight time along the biarc from `from` to `to`, within the bounds (the paper's 18 s where
// there is no biarc).
// With a time weight, along the shortest path at the turn-rate limit instead (the first iterate's
// path then, InitialGuess::kShortestPath).
// In wind, the flight time T to the air target (PlanarUav::AirTarget) drifted by the wind over T:
// T = L(T) / V, solved by fixed-point iteration (a contraction: L moves by at most |w| dT, |w| <
// V). A 3D leg takes at least climb_s, the time its altitude change needs at the climb limit.
double PathDuration(const Mission& m, const PlanarUav& model, const PlanarUav::State& from,
                    const PlanarUav::State& to, const DurationBounds& bounds, double climb_s) {
  double duration_s = kPaperSegmentDuration_s;
  if (m.time_weight > 0.0) {
    duration_s = PlanarUav::ShortestPathGuess::FlightTime(model, from, to,
                                                          DegToRad(m.max_lateral_accel_deg_s2));
  } else {
    const auto biarc_s = [&](double t_s) {
      const PlanarUav::State air = model.AirTarget(to, t_s);
      const std::optional<Biarc> biarc =
          FitBiarc(from[0], from[1], from[2], air[0], air[1], air[2]);
      return biarc ? biarc->length_m() / m.speed_m_s : std::numeric_limits<double>::quiet_NaN();
    };
    duration_s = biarc_s(0.0);
    const bool windy = model.wind_x_m_s != 0.0 || model.wind_y_m_s != 0.0;
    for (int i = 0; windy && i < 50 && std::isfinite(duration_s); ++i) {
      const double next_s = biarc_s(duration_s);
      const bool settled = std::abs(next_s - duration_s) <= 1e-9 * duration_s;
      duration_s = next_s;
      if (settled) break;
    }
    if (!std::isfinite(duration_s)) duration_s = kPaperSegmentDuration_s;
  }
  if (!std::isfinite(duration_s)) duration_s = bounds.max_s;
  return std::clamp(std::max(duration_s, climb_s), bounds.min_s, bounds.max_s);
}

// The least time leg i's altitude change takes at the climb or sink limit; 0 without altitudes.
double ClimbTime_s(const Mission& m, size_t i) {
  const size_t n = m.waypoints.size();
  const Pose2D& from = i == 0 ? m.start : m.waypoints[i - 1];
  const Pose2D& to = i < n ? m.waypoints[i] : m.goal;
  if (!from.z_m || !to.z_m) return 0.0;
  const double dz_m = *to.z_m - *from.z_m;
  return dz_m >= 0.0 ? dz_m / ClimbRate_m_s(m) : -dz_m / SinkRate_m_s(m);
}

// The unit vector from a to b, or zero when they coincide.
Eigen::Vector2d Direction(const Pose2D& a, const Pose2D& b) {
  const Eigen::Vector2d d(b.x_m - a.x_m, b.y_m - a.y_m);
  const double length = d.norm();
  return length > 0.0 ? Eigen::Vector2d(d / length) : Eigen::Vector2d::Zero();
}

// Target i's heading (rad) where it is free: the bisector of the legs in and out (the goal's: the
// leg in), the stated heading where there are no legs (coincident points).
double FreeHeading(const Mission& m, size_t i) {
  const size_t n = m.waypoints.size();
  const auto point = [&](size_t k) -> const Pose2D& { return k < n ? m.waypoints[k] : m.goal; };
  const Pose2D& here = point(i);
  const Eigen::Vector2d in = Direction(i == 0 ? m.start : point(i - 1), here);
  const Eigen::Vector2d out = i < n ? Direction(here, point(i + 1)) : Eigen::Vector2d::Zero();
  Eigen::Vector2d sum = in + out;
  if (sum.norm() < 1e-9) sum = in.norm() > 0.0 ? in : out;  // a reversal: along the leg in
  if (sum.norm() < 1e-9) return DegToRad(here.heading_deg);
  return std::atan2(sum.y(), sum.x());
}

}  // namespace

// A metre of miss saves about 1 / V seconds of flight, worth time_weight / V: the first penalty
// must pull harder than that, or a miss is the cheaper plan and the first solve settles in a
// local optimum that misses (a leg needing a loop: shorter and shorter at the duration bound).
AugmentedLagrangianOptions MissionAlOptions(const Mission& mission) {
  AugmentedLagrangianOptions al;
  al.initial_penalty = std::max(al.initial_penalty, 20.0 * mission.time_weight / mission.speed_m_s);
  return al;
}

absl::Status StartAroundZones(const Mission& mission, Problem<PlanarUav>* problem,
                              Result<PlanarUav>* result) {
  const absl::StatusOr<ZoneGuess> guess = GuessAroundZones(mission);
  if (!guess.ok()) {
    if (absl::IsNotFound(guess.status())) {
      *result = Result<PlanarUav>{};
      result->status = SolveStatus::kInfeasible;
      result->message = std::string(guess.status().message());
    }
    return guess.status();
  }
  problem->initial_controls = guess->controls;
  for (size_t j = 0; j < problem->segments.size(); ++j) {
    Segment<PlanarUav>& segment = problem->segments[j];
    const double guess_s = guess->durations_s[j];
    if (mission.leg_duration_bounds) {
      segment.max_duration_s =
          std::min(std::max(segment.max_duration_s, 1.5 * guess_s), kMaxSegmentDuration_s);
      segment.min_duration_s = std::min(segment.min_duration_s, 0.5 * guess_s);
    }
    segment.initial_duration_s =
        std::clamp(guess_s, segment.min_duration_s, segment.max_duration_s);
  }
  return absl::OkStatus();
}

DurationBounds LegDurationBounds(const Mission& mission, const PlanarUav::State& from,
                                 const PlanarUav::State& to, double climb_s) {
  // Below 0.1 s a leg is a point: its segment still needs a positive duration.
  constexpr double kShortest_s = 0.1;
  PlanarUav model;
  model.speed_m_s = mission.speed_m_s;
  model.wind_x_m_s = mission.wind.east_m_s;
  model.wind_y_m_s = mission.wind.north_m_s;
  const double accel = DegToRad(mission.max_lateral_accel_deg_s2);
  const double v = mission.speed_m_s;
  const double wind = std::hypot(mission.wind.east_m_s, mission.wind.north_m_s);
  // The ground speed is at most V + |w|.
  const double straight_s = (to.head<2>() - from.head<2>()).norm() / (v + wind);
  const double circle_s = 2.0 * M_PI * v / accel;
  double shortest_s = PlanarUav::ShortestPathGuess::FlightTime(model, from, to, accel);
  if (!std::isfinite(shortest_s)) shortest_s = straight_s + circle_s;
  shortest_s = std::max(shortest_s, climb_s);
  DurationBounds bounds;
  // Within kMaxSegmentDuration_s: a turn limit of 1e-307 makes the turn circle's time overflow
  // (found by fuzzing). A climb cannot be flown faster than climb_s.
  bounds.min_s =
      std::min(std::max({0.5 * straight_s, climb_s, kShortest_s}), kMaxSegmentDuration_s);
  bounds.max_s = std::max(2.0 * shortest_s + circle_s, 2.0 * bounds.min_s);
  if (!(bounds.max_s <= kMaxSegmentDuration_s)) bounds.max_s = kMaxSegmentDuration_s;
  return bounds;
}

bool HasAltitudes(const Mission& mission) { return mission.start.z_m.has_value(); }

double ClimbRate_m_s(const Mission& mission) {
  return mission.max_climb_rate_m_s.value_or(kDefaultClimbRatePerSpeed * mission.speed_m_s);
}

double SinkRate_m_s(const Mission& mission) {
  return mission.max_sink_rate_m_s.value_or(kDefaultClimbRatePerSpeed * mission.speed_m_s);
}

const TargetSpec& SpecOf(const Mission& mission, size_t i) {
  if (i == mission.waypoints.size()) return mission.goal_spec;
  if (i < mission.waypoint_specs.size()) return mission.waypoint_specs[i];
  return kDefaultTargetSpec;
}

bool TargetIsHard(const Mission& mission, size_t i) {
  const TargetSpec& spec = SpecOf(mission, i);
  if (spec.hard) return *spec.hard;
  const bool goal = i == mission.waypoints.size();
  if (mission.hard_waypoints) return *mission.hard_waypoints && !goal;
  return mission.shooting == ShootingMode::kContinuous;
}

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
  problem.model.wind_x_m_s = mission.wind.east_m_s;
  problem.model.wind_y_m_s = mission.wind.north_m_s;
  problem.start = ToState(mission.start);
  problem.control_weight.setConstant(mission.control_weight);
  const double max_accel = DegToRad(mission.max_lateral_accel_deg_s2);
  problem.control_min.setConstant(-max_accel);
  problem.control_max.setConstant(max_accel);
  problem.shooting = mission.shooting;
  problem.time_weight = mission.time_weight;
  if (mission.time_weight > 0.0) problem.initial_guess = InitialGuess::kShortestPath;
  problem.segments.reserve(mission.waypoints.size() + 1);
  const std::optional<double> initial_s = InitialSegmentDuration(mission);
  const auto add_segment = [&](const Pose2D& target) {
    const size_t i = problem.segments.size();
    const TargetSpec& spec = SpecOf(mission, i);
    Segment<PlanarUav> segment;
    segment.steps = mission.steps_per_segment;
    segment.target = ToState(target);
    segment.endpoint_weight.setConstant(mission.waypoint_weight);
    // An acceptance radius replaces the position's penalty; a free heading has none.
    if (spec.acceptance_radius_m > 0.0) segment.endpoint_weight.head<2>().setZero();
    if (spec.heading_free) {
      segment.target[2] = FreeHeading(mission, i);
      segment.endpoint_weight[2] = 0.0;
    }
    const PlanarUav::State& from =
        problem.segments.empty() ? problem.start : problem.segments.back().target;
    DurationBounds bounds{mission.min_segment_duration_s, mission.max_segment_duration_s};
    if (mission.leg_duration_bounds) {
      bounds = LegDurationBounds(mission, from, segment.target, ClimbTime_s(mission, i));
      // A given initial duration widens its leg's bounds rather than being refused by them.
      if (initial_s) {
        bounds.min_s = std::min(bounds.min_s, *initial_s);
        bounds.max_s = std::max(bounds.max_s, *initial_s);
      }
    }
    segment.initial_duration_s = initial_s.value_or(PathDuration(
        mission, problem.model, from, segment.target, bounds, ClimbTime_s(mission, i)));
    segment.min_duration_s = bounds.min_s;
    segment.max_duration_s = bounds.max_s;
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
  MissionConstraints<PlanarUav> ends;
  MakeMissionConstraints(mission, *problem, &ends);
  const std::vector<uint64_t> keys =
      mission.warm_start ? SegmentKeys(mission, *problem) : std::vector<uint64_t>{};
  if (mission.zones.empty()) ApplyWarmStart(mission, keys, /*only_unchanged=*/false, &*problem);
  if (!mission.zones.empty()) {
    // A changed leg starts from the detour around the zones (it decides the side), an unchanged
    // one from the previous plan.
    if (absl::Status status = StartAroundZones(mission, &*problem, result); !status.ok()) {
      // A leg the zones cut off is the plan's answer, not a bad request.
      return absl::IsNotFound(status) ? absl::OkStatus() : status;
    }
    ApplyWarmStart(mission, keys, /*only_unchanged=*/true, &*problem);
    return SolveWithZones(solver, *problem, ends.constraints, mission.zones, options,
                          MissionAlOptions(mission), result);
  }
  if (!ends.any) return solver->Solve(*problem, options, result);
  return SolveWithAlternativeStarts(solver, *problem, ends.constraints, options,
                                    MissionAlOptions(mission), result);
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
