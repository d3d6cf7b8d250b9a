#pragma once

#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/limits.h"
#include "core/planar_uav.h"
#include "core/previous_plan.h"
#include "core/problem.h"
#include "core/solver.h"
#include "core/zone.h"

namespace mspddp {

struct Pose2D {
  constexpr Pose2D() = default;
  constexpr Pose2D(double x, double y, double heading, std::optional<double> z = std::nullopt)
      : x_m(x), y_m(y), heading_deg(heading), z_m(z) {}

  double x_m = 0.0;
  double y_m = 0.0;
  double heading_deg = 0.0;
  // Metres up. Set on every pose of a mission (start, waypoints, goal) or on none: set, the
  // mission flies the Dubins airplane (core/airplane_mission.h); unset, the planar model.
  std::optional<double> z_m;
};

// A constant wind: the air's velocity over the ground, m/s, along the local x (east in a
// geographic frame) and y (north). Its speed must be below the airspeed.
struct Wind {
  double east_m_s = 0.0;
  double north_m_s = 0.0;
};

// A 3D mission's climb and sink rates where it sets none: this fraction of the airspeed (5 m/s at
// a fixed-wing's 15 m/s).
inline constexpr double kDefaultClimbRatePerSpeed = 1.0 / 3.0;

// A climb costs 1/2 R_w dz^2 / T over a leg of T seconds: it falls as the leg stretches, so a large
// R_w buys slower climbs with longer, wandering legs (scenario 2 at 0/20/40/30 m: every leg at
// its 38 s bound with R_w = 1). At 0.01 a climb within its limits leaves the horizontal plan as it
// is (there: durations within 0.5% of the planar ones) while the bounds still hold the rate.
inline constexpr double kDefaultClimbWeight = 0.01;

inline constexpr double kPaperSegmentDuration_s = 18.0;  // the paper's initial (MSDDP: fixed)

// When a plan counts as meeting a waypoint or the goal (core/verdict.h), unless the mission says.
// 1 m: tighter than autopilots' default acceptance radii (ArduPilot's WPNAV_RADIUS 2 m, PX4's
// NAV_ACC_RAD 10 m), so a met plan is one they would accept, yet ~1000 times the paper's scenario 2
// defects (~1e-3 m), so a converged paper plan is met while a miss by metres is not. 5 deg: ~15
// times the paper's largest heading defect (MSDDP's 0.0114 rad = 0.65 deg), small enough that
// the path does not visibly kink where the next leg starts at the waypoint's heading.
inline constexpr double kDefaultWaypointTolerance_m = 1.0;
inline constexpr double kDefaultHeadingTolerance_deg = 5.0;

// How a waypoint (or the goal) is to be met, beyond its pose.
struct TargetSpec {
  // Position only: the heading there is the solver's to choose (QGroundControl leaves yaw empty).
  // In the continuous mode the path flies through with whatever heading is best. In the pinned
  // mode, whose next segment must start at a pose, it starts at the bisector of the headings of
  // the legs in and out (the goal's: the leg in), and the end heading there is not penalised.
  bool heading_free = false;
  // > 0: the segment's end counts as met anywhere within this distance of the position (an
  // inequality, not a penalty: the plan need not come closer). 0: the end point itself, penalised
  // or hard.
  double acceptance_radius_m = 0.0;
  // Hard (the end defect 0, the heading too unless free) or penalised by waypoint_weight. Unset:
  // the mission's default (TargetIsHard).
  std::optional<bool> hard;
};

// A waypoint mission in the user's terms; defaults are the paper's Tables 1-3. BuildProblem turns
// it into the solver's Problem (one segment per waypoint plus one to the goal).
struct Mission {
  Pose2D start;
  std::vector<Pose2D> waypoints;
  Pose2D goal;
  double speed_m_s = 1.0;
  double max_lateral_accel_deg_s2 = 30.0;  // bounds |a_y| by this, converted to rad
  bool free_durations = true;              // MSPDDP; false gives MSDDP
  int steps_per_segment = 180;
  // Where the solve starts each segment's duration. Unset: MSPDDP starts from the flight time
  // along the segment's biarc (core/biarc.h, clamped to the bounds), close to the optimum;
  // MSDDP, whose durations stay fixed, uses the paper's kPaperSegmentDuration_s.
  std::optional<double> initial_segment_duration_s;
  double min_segment_duration_s = 5.0;
  double max_segment_duration_s = 38.0;
  // Each segment's duration bounds from its own leg instead of the two above (the paper's 5-38 s
  // suit 15 m legs at 1 m/s, not 400 m legs at 15 m/s): LegDurationBounds.
  bool leg_duration_bounds = false;
  double waypoint_weight = 20.0;  // W = weight * I on each segment's end mismatch
  double control_weight = 1.0;    // R
  // Cost per second of flight (minimum time against control effort); 0: the paper's cost.
  double time_weight = 0.0;
  ShootingMode shooting = ShootingMode::kPinnedAtWaypoints;
  // Per waypoint (empty: every waypoint's default TargetSpec), and the goal's.
  std::vector<TargetSpec> waypoint_specs;
  TargetSpec goal_spec;
  // The default of TargetSpec::hard (TargetIsHard). true: waypoints hard, the goal penalised.
  // false: all penalised (the paper's). Unset: in the continuous mode everything hard, so that a
  // plan meets its mission at any scale (the paper's weight W = 20 suits a 30 m mission at 1 m/s
  // and leaves misses of tens of degrees over kilometres at 15 m/s); in the pinned mode the
  // paper's penalties.
  std::optional<bool> hard_waypoints;
  // A waypoint (or the goal) is met when the end of the segment flown to it lies within
  // waypoint_tolerance_m of its position and within heading_tolerance_deg of its heading.
  double waypoint_tolerance_m = kDefaultWaypointTolerance_m;
  double heading_tolerance_deg = kDefaultHeadingTolerance_deg;
  // No-fly zones and geofences the whole path keeps (core/zone.h; PX4's rule), in the local plane.
  std::vector<Zone> zones;
  Wind wind;
  // 3D missions (poses with z_m): the bounds on the climb rate w, -sink <= w <= climb, m/s > 0
  // (unset: kDefaultClimbRatePerSpeed times the speed), and its weight R_w (1/2 R_w w^2 dt).
  std::optional<double> max_climb_rate_m_s;
  std::optional<double> max_sink_rate_m_s;
  double climb_weight = kDefaultClimbWeight;
  // A previous plan to start from (core/warm_start.h): re-planning after an edit.
  std::optional<PreviousPlan> warm_start;
};

// Whether the mission has altitudes (its start's z_m is set; MissionViolations checks the others).
bool HasAltitudes(const Mission& mission);
double ClimbRate_m_s(const Mission& mission);
double SinkRate_m_s(const Mission& mission);

// Waypoint i's spec, or the goal's for i == waypoints.size().
const TargetSpec& SpecOf(const Mission& mission, size_t i);
// Whether waypoint i (the goal for i == waypoints.size()) is a hard constraint.
bool TargetIsHard(const Mission& mission, size_t i);

// The initial duration every segment starts from when one applies to all: the given one, or for
// MSDDP the paper's fixed kPaperSegmentDuration_s. Unset: each segment's own (its biarc's).
std::optional<double> InitialSegmentDuration(const Mission& mission);

// A segment's duration bounds from its leg, from `from` to `to` (states: x, y, heading rad), for
// Mission::leg_duration_bounds: at least half the straight flight time (an acceptance radius or a
// free heading can shorten the leg, never halve it) and at most twice the shortest flyable path's
// time at the turn limit (core/dubins.h) plus one full turn circle (room for a loop).
struct DurationBounds {
  double min_s = 0.0;
  double max_s = 0.0;
};
// In wind, the straight time at the ground speed V + |w| and the shortest path's in the wind
// (PlanarUav::ShortestPathGuess::FlightTime). A 3D leg's altitude change takes at least climb_s
// (at the climb or sink limit): both bounds are at least that.
DurationBounds LegDurationBounds(const Mission& mission, const PlanarUav::State& from,
                                 const PlanarUav::State& to, double climb_s = 0.0);

// InvalidArgument listing MissionViolations (core/validation.h), each named by its field (e.g.
// "waypoints[2].x_m"), when the mission breaks a rule.
absl::StatusOr<Problem<PlanarUav>> BuildProblem(const Mission& mission);

// The first iterate SolveMission starts a mission with zones from (core/zone_guess.h): each leg's
// controls and flight time around the zones, the leg's duration bounds widened to it where they
// are the leg's own (a detour is longer than the leg), clamped to the mission's where the request
// set them. NotFound where no path keeps the zones, with *result INFEASIBLE naming the leg.
absl::Status StartAroundZones(const Mission& mission, Problem<PlanarUav>* problem,
                              Result<PlanarUav>* result);

// Builds and solves the mission on `solver`: InvalidArgument as BuildProblem, else the result.
absl::Status SolveMission(const Mission& mission, const SolveOptions& options,
                          Solver<PlanarUav>* solver, Result<PlanarUav>* result);

// The paper's scenarios (section 5), as given in ../shared/paper/REPRODUCTION.md.
Mission PaperScenario2(bool free_durations);
// case_index in 1..6: start -> waypoint case_index -> goal.
Mission PaperScenario1(int case_index);

}  // namespace mspddp
