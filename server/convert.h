#pragma once

// The one place where the wire types (mspddp.planner.v1) meet the core's types. No solver logic.

#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/airplane_mission.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/result.h"
#include "core/solver.h"
#include "mspddp/planner/v1/planner.pb.h"
#include "server/geo.h"

namespace mspddp::server {

namespace pb = ::mspddp::planner::v1;

inline constexpr double kStandardGravity_m_s2 = 9.80665;  // a_y = g tan(bank)

// A geographic request's vehicle where it sets none: a small fixed-wing survey aircraft's cruise
// airspeed and bank limit (PX4's FW_AIRSPD_TRIM 15 m/s; a 30 deg bank, 5.66 m/s^2, a 40 m turn
// radius at 15 m/s). A local request keeps the paper's 1 m/s and 30 "deg/s^2".
inline constexpr double kGeographicSpeed_m_s = 15.0;
inline constexpr double kGeographicBankAngle_deg = 30.0;

// The geographic form (home, start_geo, goal_geo, Waypoint.geo_pose): home is set, or some
// geographic pose is and no local one. Any other request is local.
bool IsGeographic(const pb::PlanRequest& request);

// A GeoPose's altitude_m as the height above home in metres, by request.altitude_reference.
double HeightAboveHome_m(const pb::PlanRequest& request, const pb::GeoPose& pose);

// The Vehicle's turn limits that are set, each as the lateral acceleration bound it states (m/s^2;
// the turn radius at the mission's speed), in the order ToMission prefers them: the first is the
// one used (the validation refuses others that disagree).
struct TurnLimit {
  std::string field;  // the Vehicle's field, e.g. "max_bank_angle_deg"
  double lateral_accel_m_s2 = 0;
};
std::vector<TurnLimit> TurnLimits(const pb::Vehicle& vehicle, double default_speed_m_s);

// The airspeed a request without vehicle.speed_m_s flies at: kGeographicSpeed_m_s for a
// geographic request, the paper's 1 m/s for a local one.
double DefaultSpeed_m_s(const pb::PlanRequest& request);

// Unset fields (and the Vehicle's zero ones, proto3 cannot tell them apart) keep Mission{}'s
// defaults, as the proto says. A geographic request's poses are converted to the plane tangent at
// home (x east, y north; server/geo.h), compass headings to the local frame's. Any request
// converts (out of range latitudes give NaN poses); MissionViolations judges the result.
Mission ToMission(const pb::PlanRequest& request);

// The request's path of a field that MissionViolations names in the Mission:
// "waypoints[2].x_m" -> "waypoints[2].pose.x_m", "speed_m_s" -> "vehicle.speed_m_s",
// "min_segment_duration_s" -> "options.min_segment_duration_s"; start and goal paths stay.
std::string ToRequestField(const std::string& mission_field);
// The same for `request`'s form: in a geographic request a pose's position fields name its
// GeoPose ("waypoints[2].x_m" -> "waypoints[2].geo_pose", "start.y_m" -> "start_geo") and its
// heading the GeoPose's ("goal.heading_deg" -> "goal_geo.heading_deg"); the turn limit
// (max_lateral_accel_deg_s2) names the Vehicle field it came from.
std::string ToRequestField(const std::string& mission_field, const pb::PlanRequest& request);

// Only the stopping rule comes from the request; callbacks, cancel and deadline are the caller's.
SolveOptions ToSolveOptions(const pb::SolverOptions& options);

void ToProgress(const IterationInfo& info, pb::Progress* progress);

pb::PlanStatus ToPlanStatus(SolveStatus status);

// A geographic request's frame and altitudes, for its trajectory points' latitude, longitude,
// altitude and course.
struct GeoOutput {
  LocalFrame frame;
  // Added to a height above home for the request's altitude_reference: home's AMSL altitude for
  // ALTITUDE_REFERENCE_AMSL, else 0.
  double reference_offset_m = 0;
  std::vector<double> heights_above_home_m;  // start, each waypoint, goal
};

// Which of the result's trajectory points go out (PlanRequest.trajectory_stride, omit_trajectory),
// and for a geographic request how.
struct TrajectoryOutput {
  int stride = 1;  // every stride-th point of each segment, and the final point
  bool omit = false;
  std::optional<GeoOutput> geo = std::nullopt;
  bool warm_start =
      false;  // PlanRequest.return_warm_start: the result carries PlanResult.warm_start
};
TrajectoryOutput ToTrajectoryOutput(const pb::PlanRequest& request);

// Headings go out in degrees in TrajectoryPoint and in radians in Defect, as the proto says. With
// output.geo each point also carries latitude/longitude, its altitude (interpolated linearly in
// time within each segment between the altitudes of the poses it joins) and its compass course.
// waypoint_results judge `result` against `mission` (core/verdict.h). The status, in order: a
// stopped or failed solve FAILED, the iteration limit MAX_ITERATIONS (both keep their status
// whatever the verdicts: the solve did not finish), a converged one WAYPOINTS_MISSED when a
// waypoint or the goal is missed (the message names the first), else CONVERGED.
// A 3D plan (altitude from SplitAltitude, core/airplane_mission.h) adds each point's z_m and
// climb_rate_m_s, its segments' Defect.z_m and its waypoints' altitude_error_m, and a geographic
// one's altitudes are its z above home. Every point carries its ground speed and course (the air
// velocity plus mission.wind).
void ToPlanResult(const Mission& mission, const Result<PlanarUav>& result,
                  const AltitudeTrack& altitude, const TrajectoryOutput& output,
                  pb::PlanResult* out);
// A planar plan's (no altitudes).
void ToPlanResult(const Mission& mission, const Result<PlanarUav>& result,
                  const TrajectoryOutput& output, pb::PlanResult* out);

}  // namespace mspddp::server
