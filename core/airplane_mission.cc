#include "core/airplane_mission.h"

#include <algorithm>

#include "core/alternative_starts.h"
#include "core/augmented_lagrangian.h"
#include "core/mission_constraints.h"
#include "core/zone_solve.h"

namespace mspddp {

Problem<DubinsAirplane> LiftToAirplane(const Problem<PlanarUav>& planar, const Lift& lift) {
  using State = DubinsAirplane::State;
  using Control = DubinsAirplane::Control;
  const auto z = [&](size_t i) { return i < lift.altitudes_m.size() ? lift.altitudes_m[i] : 0.0; };
  const auto lift_state = [](const PlanarUav::State& x, double z_m) {
    return State(x[0], x[1], x[2], z_m);
  };
  Problem<DubinsAirplane> out;
  out.model.speed_m_s = planar.model.speed_m_s;
  out.model.wind_x_m_s = planar.model.wind_x_m_s;
  out.model.wind_y_m_s = planar.model.wind_y_m_s;
  out.start = lift_state(planar.start, z(0));
  out.control_weight = Control(planar.control_weight[0], lift.climb_weight);
  out.state_weight =
      State(planar.state_weight[0], planar.state_weight[1], planar.state_weight[2], 0);
  out.time_weight = planar.time_weight;
  out.control_min = Control(planar.control_min[0], -lift.max_sink_rate_m_s);
  out.control_max = Control(planar.control_max[0], lift.max_climb_rate_m_s);
  out.shooting = planar.shooting;
  out.initial_guess = planar.initial_guess;
  out.segments.reserve(planar.segments.size());
  for (size_t j = 0; j < planar.segments.size(); ++j) {
    const Segment<PlanarUav>& in = planar.segments[j];
    Segment<DubinsAirplane> segment;
    segment.steps = in.steps;
    segment.target = lift_state(in.target, z(j + 1));
    segment.endpoint_weight = State(in.endpoint_weight[0], in.endpoint_weight[1],
                                    in.endpoint_weight[2], lift.altitude_weight);
    segment.endpoint_multiplier =
        State(in.endpoint_multiplier[0], in.endpoint_multiplier[1], in.endpoint_multiplier[2], 0.0);
    segment.initial_duration_s = in.initial_duration_s;
    segment.min_duration_s = in.min_duration_s;
    segment.max_duration_s = in.max_duration_s;
    segment.duration_free = in.duration_free;
    out.segments.push_back(segment);
  }
  if (!planar.initial_controls.empty()) {
    out.initial_controls.reserve(planar.initial_controls.size());
    for (size_t j = 0, k = 0; j < planar.segments.size(); ++j) {
      const Segment<PlanarUav>& in = planar.segments[j];
      const double climb_m_s = (z(j + 1) - z(j)) / in.initial_duration_s;
      for (int step = 0; step < in.steps && k < planar.initial_controls.size(); ++step, ++k) {
        out.initial_controls.emplace_back(planar.initial_controls[k][0], climb_m_s);
      }
    }
  }
  out.initial_starts.reserve(planar.initial_starts.size());
  for (size_t j = 0; j < planar.initial_starts.size(); ++j) {
    out.initial_starts.push_back(lift_state(planar.initial_starts[j], z(j)));
  }
  return out;
}

Lift MissionLift(const Mission& mission) {
  Lift lift;
  lift.altitudes_m.reserve(mission.waypoints.size() + 2);
  lift.altitudes_m.push_back(mission.start.z_m.value_or(0.0));
  for (const Pose2D& w : mission.waypoints) lift.altitudes_m.push_back(w.z_m.value_or(0.0));
  lift.altitudes_m.push_back(mission.goal.z_m.value_or(0.0));
  lift.max_climb_rate_m_s = ClimbRate_m_s(mission);
  lift.max_sink_rate_m_s = SinkRate_m_s(mission);
  lift.climb_weight = mission.climb_weight;
  lift.altitude_weight = mission.waypoint_weight;
  return lift;
}

absl::StatusOr<Problem<DubinsAirplane>> BuildAirplaneProblem(const Mission& mission) {
  absl::StatusOr<Problem<PlanarUav>> planar = BuildProblem(mission);
  if (!planar.ok()) return planar.status();
  return LiftToAirplane(*planar, MissionLift(mission));
}

absl::Status SolveAirplaneMission(const Mission& mission, const SolveOptions& options,
                                  Solver<DubinsAirplane>* solver, Result<DubinsAirplane>* result) {
  absl::StatusOr<Problem<PlanarUav>> planar = BuildProblem(mission);
  if (!planar.ok()) return planar.status();
  if (!mission.zones.empty()) {
    // The planar first iterate around the zones, lifted with a steady climb on each leg.
    Result<PlanarUav> refused;
    if (absl::Status status = StartAroundZones(mission, &*planar, &refused); !status.ok()) {
      if (!absl::IsNotFound(status)) return status;
      *result = Result<DubinsAirplane>{};
      result->status = refused.status;
      result->message = refused.message;
      return absl::OkStatus();  // a leg the zones cut off is the plan's answer
    }
  }
  const Problem<DubinsAirplane> problem = LiftToAirplane(*planar, MissionLift(mission));
  MissionConstraints<DubinsAirplane> ends;
  MakeMissionConstraints(mission, problem, &ends);
  if (!mission.zones.empty()) {
    return SolveWithZones(solver, problem, ends.constraints, mission.zones, options,
                          MissionAlOptions(mission), result);
  }
  if (!ends.any) return solver->Solve(problem, options, result);
  return SolveWithAlternativeStarts(solver, problem, ends.constraints, options,
                                    MissionAlOptions(mission), result);
}

void SplitAltitude(const Result<DubinsAirplane>& airplane, Result<PlanarUav>* planar,
                   AltitudeTrack* altitude) {
  planar->status = airplane.status;
  planar->message = airplane.message;
  planar->iterations = airplane.iterations;
  planar->cost = airplane.cost;
  planar->merit = airplane.merit;
  planar->max_defect = airplane.max_defect;
  planar->solve_time_ms = airplane.solve_time_ms;
  planar->segments.resize(airplane.segments.size());
  altitude->end_z_m.resize(airplane.segments.size());
  altitude->end_z_defect_m.resize(airplane.segments.size());
  for (size_t j = 0; j < airplane.segments.size(); ++j) {
    const SegmentResult<DubinsAirplane>& in = airplane.segments[j];
    SegmentResult<PlanarUav>& out = planar->segments[j];
    out.duration_s = in.duration_s;
    out.initial_duration_s = in.initial_duration_s;
    out.end_state = in.end_state.head<3>();
    out.end_defect = in.end_defect.head<3>();
    out.start_gap = in.start_gap.head<3>();
    out.cost_gradient_per_s = in.cost_gradient_per_s;
    out.cost = in.cost;
    altitude->end_z_m[j] = in.end_state[3];
    altitude->end_z_defect_m[j] = in.end_defect[3];
  }
  planar->times_s = airplane.times_s;
  planar->segment_of_point = airplane.segment_of_point;
  planar->states.resize(airplane.states.size());
  altitude->z_m.resize(airplane.states.size());
  for (size_t i = 0; i < airplane.states.size(); ++i) {
    planar->states[i] = airplane.states[i].head<3>();
    altitude->z_m[i] = airplane.states[i][3];
  }
  planar->controls.resize(airplane.controls.size());
  altitude->climb_rate_m_s.resize(airplane.controls.size());
  for (size_t i = 0; i < airplane.controls.size(); ++i) {
    planar->controls[i] = PlanarUav::Control(airplane.controls[i][0]);
    altitude->climb_rate_m_s[i] = airplane.controls[i][1];
  }
}

absl::Status SolveAnyMission(const Mission& mission, const SolveOptions& options,
                             MissionSolvers* solvers, Result<PlanarUav>* result,
                             AltitudeTrack* altitude) {
  *altitude = AltitudeTrack{};
  if (!HasAltitudes(mission)) return SolveMission(mission, options, &solvers->planar, result);
  const absl::Status status =
      SolveAirplaneMission(mission, options, &solvers->airplane, &solvers->airplane_result);
  if (status.ok()) SplitAltitude(solvers->airplane_result, result, altitude);
  return status;
}

}  // namespace mspddp
