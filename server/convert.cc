#include "server/convert.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/verdict.h"
#include "core/warm_start.h"
#include "core/zone_verdict.h"

namespace mspddp::server {
namespace {

Pose2D ToPose(const pb::Pose2D& pose) {
  return {pose.x_m(), pose.y_m(), pose.heading_deg(),
          pose.has_z_m() ? std::optional<double>(pose.z_m()) : std::nullopt};
}

LocalFrame HomeFrame(const pb::PlanRequest& request) {
  const pb::GeoPose& home = request.home();
  return LocalFrame(home.latitude_deg(), home.longitude_deg(), home.altitude_m());
}

Pose2D ToPose(const pb::PlanRequest& request, const LocalFrame& frame, const pb::GeoPose& pose) {
  const EastNorthUp enu =
      frame.ToEnu(pose.latitude_deg(), pose.longitude_deg(), HeightAboveHome_m(request, pose));
  return {enu.east_m, enu.north_m, CompassToLocalHeadingDeg(pose.heading_deg())};
}

double SpeedOf(const pb::Vehicle& vehicle, double default_speed_m_s) {
  return vehicle.speed_m_s() != 0 ? vehicle.speed_m_s() : default_speed_m_s;
}

// "Unset (or zero) fields mean the paper's values": a zero is never taken literally.
void ApplyVehicle(const pb::Vehicle& vehicle, Mission* mission) {
  const double default_speed_m_s = mission->speed_m_s;
  if (vehicle.speed_m_s() != 0) mission->speed_m_s = vehicle.speed_m_s();
  if (vehicle.has_max_climb_rate_m_s()) mission->max_climb_rate_m_s = vehicle.max_climb_rate_m_s();
  if (vehicle.has_max_sink_rate_m_s()) mission->max_sink_rate_m_s = vehicle.max_sink_rate_m_s();
  mission->wind = {vehicle.wind().east_m_s(), vehicle.wind().north_m_s()};
  const std::vector<TurnLimit> limits = TurnLimits(vehicle, default_speed_m_s);
  if (limits.empty()) return;
  // The core bounds |a_y| by DegToRad(max_lateral_accel_deg_s2) m/s^2 (core/mission.cc).
  mission->max_lateral_accel_deg_s2 = limits.front().field == "max_lateral_accel_deg_s2"
                                          ? vehicle.max_lateral_accel_deg_s2()
                                          : RadToDeg(limits.front().lateral_accel_m_s2);
}

// "start.x_m" -> "start_geo", "waypoints[3].heading_deg" -> "waypoints[3].geo_pose.heading_deg".
std::optional<std::string> GeoPoseField(const std::string& mission_field) {
  // Whole poses (the zone rules name them) and zones' points.
  if (mission_field == "start" || mission_field == "goal") return mission_field + "_geo";
  if (absl::StartsWith(mission_field, "waypoints[") && absl::EndsWith(mission_field, "].pose")) {
    return mission_field.substr(0, mission_field.size() - 4) + "geo_pose";
  }
  if (absl::StartsWith(mission_field, "zones[")) {
    const size_t center = mission_field.find(".circle.center.");
    if (center != std::string::npos) return mission_field.substr(0, center) + ".circle.center_geo";
    const size_t vertex = mission_field.find(".polygon.vertices[");
    if (vertex != std::string::npos) {
      const size_t close = mission_field.find(']', vertex);
      return absl::StrCat(mission_field.substr(0, vertex), ".polygon.vertices_geo",
                          mission_field.substr(vertex + 17, close - vertex - 16));
    }
    if (absl::EndsWith(mission_field, ".polygon.vertices")) return mission_field + "_geo";
    return std::nullopt;
  }
  const size_t dot = mission_field.rfind('.');
  if (dot == std::string::npos) return std::nullopt;
  const std::string owner = mission_field.substr(0, dot);
  const std::string member = mission_field.substr(dot + 1);
  if (member != "x_m" && member != "y_m" && member != "heading_deg" && member != "z_m") {
    return std::nullopt;
  }
  std::string geo;
  if (owner == "start" || owner == "goal") {
    geo = owner + "_geo";
  } else if (absl::StartsWith(owner, "waypoints[")) {
    geo = owner + ".geo_pose";
  } else {
    return std::nullopt;
  }
  if (member == "z_m") return geo + ".altitude_m";
  return member == "heading_deg" ? geo + ".heading_deg" : geo;
}

void ApplyOptions(const pb::SolverOptions& options, Mission* mission) {
  mission->free_durations = options.algorithm() != pb::ALGORITHM_MSDDP;
  if (options.has_steps_per_segment()) {
    // Beyond INT_MAX it is over any server's limit anyway; the cast must not make it negative.
    mission->steps_per_segment = static_cast<int>(
        std::min<uint32_t>(options.steps_per_segment(), std::numeric_limits<int>::max()));
  }
  if (options.has_initial_segment_duration_s()) {
    mission->initial_segment_duration_s = options.initial_segment_duration_s();
  }
  if (options.has_min_segment_duration_s()) {
    mission->min_segment_duration_s = options.min_segment_duration_s();
  }
  if (options.has_max_segment_duration_s()) {
    mission->max_segment_duration_s = options.max_segment_duration_s();
  }
  // Unset bounds follow each leg (LegDurationBounds): the paper's 5-38 s fit only its own scale.
  mission->leg_duration_bounds = mission->free_durations && !options.has_min_segment_duration_s() &&
                                 !options.has_max_segment_duration_s();
  if (options.has_waypoint_weight()) mission->waypoint_weight = options.waypoint_weight();
  if (options.has_control_weight()) mission->control_weight = options.control_weight();
  // proto3 cannot tell an unset hard_waypoints from false: a set waypoint_weight says the caller
  // wants the penalties.
  if (options.hard_waypoints()) {
    mission->hard_waypoints = true;
  } else if (options.has_waypoint_weight()) {
    mission->hard_waypoints = false;
  }
  mission->shooting = options.shooting() == pb::SHOOTING_PINNED && !options.continuous_path()
                          ? ShootingMode::kPinnedAtWaypoints
                          : ShootingMode::kContinuous;
  mission->time_weight = options.time_weight();
  if (options.has_climb_weight()) mission->climb_weight = options.climb_weight();
  if (options.has_waypoint_tolerance_m()) {
    mission->waypoint_tolerance_m = options.waypoint_tolerance_m();
  }
  if (options.has_heading_tolerance_deg()) {
    mission->heading_tolerance_deg = options.heading_tolerance_deg();
  }
}

Eigen::Vector2d ToPoint(const pb::Point2D& point) { return {point.x_m(), point.y_m()}; }

// A geographic point on the local plane: its east and north of home at home's height (a zone is
// a region of the plane; its altitude is not the planner's).
Eigen::Vector2d ToPoint(const LocalFrame& frame, const pb::GeoPose& pose) {
  const EastNorthUp enu = frame.ToEnu(pose.latitude_deg(), pose.longitude_deg(), 0.0);
  return {enu.east_m, enu.north_m};
}

Zone ToZone(const pb::Zone& zone, const LocalFrame* frame) {
  Zone out;
  out.inclusion = zone.inclusion();
  out.margin_m = zone.margin_m();
  out.name = zone.name();
  if (zone.has_circle()) {
    out.center_m = frame != nullptr ? ToPoint(*frame, zone.circle().center_geo())
                                    : ToPoint(zone.circle().center());
    out.radius_m = zone.circle().radius_m();
  } else {
    out.shape = Zone::Shape::kPolygon;
    if (frame != nullptr) {
      for (const auto& v : zone.polygon().vertices_geo())
        out.vertices_m.push_back(ToPoint(*frame, v));
    } else {
      for (const auto& v : zone.polygon().vertices()) out.vertices_m.push_back(ToPoint(v));
    }
  }
  return out;
}

// A geographic mission is 3D where its heights above home differ (the climb is then planned);
// at one height the planar model's answer is the 3D one's, and it is flown at that height.
void SetAltitudesWhereTheyDiffer(const pb::PlanRequest& request, Mission* mission) {
  std::vector<double> heights_m = {HeightAboveHome_m(request, request.start_geo())};
  for (const auto& waypoint : request.waypoints()) {
    heights_m.push_back(HeightAboveHome_m(request, waypoint.geo_pose()));
  }
  heights_m.push_back(HeightAboveHome_m(request, request.goal_geo()));
  if (std::all_of(heights_m.begin(), heights_m.end(),
                  [&](double h_m) { return h_m == heights_m.front(); })) {
    return;
  }
  mission->start.z_m = heights_m.front();
  for (size_t i = 0; i < mission->waypoints.size(); ++i)
    mission->waypoints[i].z_m = heights_m[i + 1];
  mission->goal.z_m = heights_m.back();
}

}  // namespace

bool IsGeographic(const pb::PlanRequest& request) {
  if (request.has_home()) return true;
  bool geographic = request.has_start_geo() || request.has_goal_geo();
  bool local = request.has_start() || request.has_goal();
  for (const auto& waypoint : request.waypoints()) {
    geographic = geographic || waypoint.has_geo_pose();
    local = local || waypoint.has_pose();
  }
  return geographic && !local;
}

double HeightAboveHome_m(const pb::PlanRequest& request, const pb::GeoPose& pose) {
  return request.altitude_reference() == pb::ALTITUDE_REFERENCE_AMSL
             ? pose.altitude_m() - request.home().altitude_m()
             : pose.altitude_m();
}

double DefaultSpeed_m_s(const pb::PlanRequest& request) {
  return IsGeographic(request) ? kGeographicSpeed_m_s : Mission{}.speed_m_s;
}

std::vector<TurnLimit> TurnLimits(const pb::Vehicle& vehicle, double default_speed_m_s) {
  std::vector<TurnLimit> limits;
  if (vehicle.has_max_lateral_accel_m_s2()) {
    limits.push_back({"max_lateral_accel_m_s2", vehicle.max_lateral_accel_m_s2()});
  }
  if (vehicle.has_max_bank_angle_deg()) {
    limits.push_back({"max_bank_angle_deg",
                      kStandardGravity_m_s2 * std::tan(DegToRad(vehicle.max_bank_angle_deg()))});
  }
  if (vehicle.has_min_turn_radius_m()) {
    const double speed_m_s = SpeedOf(vehicle, default_speed_m_s);
    limits.push_back({"min_turn_radius_m", speed_m_s * speed_m_s / vehicle.min_turn_radius_m()});
  }
  if (vehicle.max_lateral_accel_deg_s2() != 0) {
    limits.push_back({"max_lateral_accel_deg_s2", DegToRad(vehicle.max_lateral_accel_deg_s2())});
  }
  return limits;
}

Mission ToMission(const pb::PlanRequest& request) {
  Mission mission;  // the paper's defaults
  if (IsGeographic(request)) {
    const LocalFrame frame = HomeFrame(request);
    mission.start = ToPose(request, frame, request.start_geo());
    mission.goal = ToPose(request, frame, request.goal_geo());
    mission.waypoints.reserve(request.waypoints_size());
    for (const auto& waypoint : request.waypoints())
      mission.waypoints.push_back(ToPose(request, frame, waypoint.geo_pose()));
    SetAltitudesWhereTheyDiffer(request, &mission);
  } else {
    mission.start = ToPose(request.start());
    mission.goal = ToPose(request.goal());
    mission.waypoints.reserve(request.waypoints_size());
    for (const auto& waypoint : request.waypoints())
      mission.waypoints.push_back(ToPose(waypoint.pose()));
  }
  mission.waypoint_specs.reserve(request.waypoints_size());
  for (const auto& waypoint : request.waypoints()) {
    TargetSpec& spec = mission.waypoint_specs.emplace_back();
    spec.heading_free = waypoint.heading_free();
    spec.acceptance_radius_m = waypoint.acceptance_radius_m();
    if (waypoint.has_hard()) spec.hard = waypoint.hard();
  }
  mission.goal_spec.heading_free = request.goal_heading_free();
  mission.goal_spec.acceptance_radius_m = request.goal_acceptance_radius_m();
  if (request.has_goal_hard()) mission.goal_spec.hard = request.goal_hard();
  if (IsGeographic(request)) {
    // A geographic mission is a ground station's: a small fixed-wing's figures where unset.
    mission.speed_m_s = kGeographicSpeed_m_s;
    mission.max_lateral_accel_deg_s2 =
        RadToDeg(kStandardGravity_m_s2 * std::tan(DegToRad(kGeographicBankAngle_deg)));
  }
  if (request.has_vehicle()) ApplyVehicle(request.vehicle(), &mission);
  ApplyOptions(request.options(), &mission);
  std::optional<LocalFrame> frame;
  if (IsGeographic(request)) frame.emplace(HomeFrame(request));
  mission.zones.reserve(request.zones_size());
  for (const auto& zone : request.zones()) {
    mission.zones.push_back(ToZone(zone, frame ? &*frame : nullptr));
  }
  if (request.has_warm_start()) {
    PreviousPlan& plan = mission.warm_start.emplace();
    plan.segments.reserve(request.warm_start().segments_size());
    for (const pb::WarmStartSegment& in : request.warm_start().segments()) {
      PreviousSegment& out = plan.segments.emplace_back();
      out.duration_s = in.duration_s();
      out.lateral_accel_m_s2.assign(in.lateral_accel_m_s2().begin(), in.lateral_accel_m_s2().end());
      if (in.has_start()) {
        out.start_x_m = in.start().x_m();
        out.start_y_m = in.start().y_m();
        out.start_heading_deg = in.start().heading_deg();
      }
      out.key = in.key();
    }
  }
  return mission;
}

std::string ToRequestField(const std::string& mission_field) {
  if (absl::StartsWith(mission_field, "waypoints[")) {
    const size_t dot = mission_field.find("].");
    if (dot == std::string::npos) return mission_field;
    const std::string member = mission_field.substr(dot + 2);
    // A TargetSpec's fields are the Waypoint's own; a Pose2D's are under pose.
    if (pb::Waypoint::descriptor()->FindFieldByName(member) != nullptr) return mission_field;
    return absl::StrCat(mission_field.substr(0, dot + 2), "pose.", member);
  }
  if (absl::StartsWith(mission_field, "goal.") &&
      pb::PlanRequest::descriptor()->FindFieldByName("goal_" + mission_field.substr(5))) {
    return "goal_" + mission_field.substr(5);  // the goal's TargetSpec: goal_acceptance_radius_m
  }
  if (absl::StartsWith(mission_field, "wind.")) return "vehicle." + mission_field;
  // The Mission's vehicle and solver fields carry the names of Vehicle's and SolverOptions'.
  if (pb::Vehicle::descriptor()->FindFieldByName(mission_field) != nullptr) {
    return "vehicle." + mission_field;
  }
  if (pb::SolverOptions::descriptor()->FindFieldByName(mission_field) != nullptr) {
    return "options." + mission_field;
  }
  return mission_field;  // start.*, goal.*
}

std::string ToRequestField(const std::string& mission_field, const pb::PlanRequest& request) {
  if (mission_field == "max_lateral_accel_deg_s2") {
    const std::vector<TurnLimit> limits = TurnLimits(request.vehicle(), DefaultSpeed_m_s(request));
    if (!limits.empty()) return "vehicle." + limits.front().field;
  }
  if (IsGeographic(request)) {
    if (std::optional<std::string> geo = GeoPoseField(mission_field)) return *geo;
  }
  return ToRequestField(mission_field);
}

SolveOptions ToSolveOptions(const pb::SolverOptions& options) {
  SolveOptions solve;
  if (options.has_max_iterations()) {  // one solve's and the whole plan's (retries, rounds)
    solve.max_iterations = static_cast<int>(options.max_iterations());
    solve.max_plan_iterations = solve.max_iterations;
  }
  if (options.has_tolerance()) solve.tolerance = options.tolerance();
  return solve;
}

void ToProgress(const IterationInfo& info, pb::Progress* progress) {
  progress->set_iteration(static_cast<uint32_t>(info.iteration));
  progress->set_cost(info.cost);
  progress->set_merit(info.merit);
  progress->set_max_defect(info.max_defect);
  progress->mutable_segment_durations_s()->Assign(info.durations_s.begin(), info.durations_s.end());
  progress->set_step_size(info.step_size);
  progress->set_regularization(info.regularization);
  progress->set_elapsed_ms(info.elapsed_ms);
}

pb::PlanStatus ToPlanStatus(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return pb::PLAN_STATUS_CONVERGED;
    case SolveStatus::kMaxIterations:
      return pb::PLAN_STATUS_MAX_ITERATIONS;
    // The service turns a cancel or the client's deadline into CANCELLED/DEADLINE_EXCEEDED and
    // converts only a solve its time limit (--max_solve_s) stopped.
    case SolveStatus::kStopped:
      return pb::PLAN_STATUS_TIME_LIMIT;
    case SolveStatus::kFailed:
      return pb::PLAN_STATUS_FAILED;
    case SolveStatus::kInfeasible:
      return pb::PLAN_STATUS_INFEASIBLE;
  }
  return pb::PLAN_STATUS_UNSPECIFIED;
}

TrajectoryOutput ToTrajectoryOutput(const pb::PlanRequest& request) {
  TrajectoryOutput output;
  output.stride = static_cast<int>(std::clamp<uint32_t>(request.trajectory_stride(), 1u, 1u << 30));
  output.omit = request.omit_trajectory();
  output.warm_start = request.return_warm_start();
  if (!IsGeographic(request)) return output;
  GeoOutput geo{.frame = HomeFrame(request), .reference_offset_m = 0, .heights_above_home_m = {}};
  if (request.altitude_reference() == pb::ALTITUDE_REFERENCE_AMSL) {
    geo.reference_offset_m = request.home().altitude_m();
  }
  geo.heights_above_home_m.push_back(HeightAboveHome_m(request, request.start_geo()));
  for (const auto& waypoint : request.waypoints()) {
    geo.heights_above_home_m.push_back(HeightAboveHome_m(request, waypoint.geo_pose()));
  }
  geo.heights_above_home_m.push_back(HeightAboveHome_m(request, request.goal_geo()));
  output.geo = std::move(geo);
  return output;
}

namespace {

// The height above home at time t_s of `segment`, which starts at start_s: linear in time (the
// speed is constant, so along the path) from the height of the pose it leaves to the next one's.
double HeightAt(const GeoOutput& geo, size_t segment, double start_s, double duration_s,
                double t_s) {
  const std::vector<double>& h = geo.heights_above_home_m;
  if (h.empty()) return 0;
  if (segment + 1 >= h.size()) return h.back();
  const double fraction = duration_s > 0 ? std::clamp((t_s - start_s) / duration_s, 0.0, 1.0) : 1;
  return h[segment] + fraction * (h[segment + 1] - h[segment]);
}

void SetGeographic(const GeoOutput& geo, double height_above_home_m, pb::TrajectoryPoint* p) {
  const LatLon lat_lon = geo.frame.ToLatLon(p->x_m(), p->y_m(), height_above_home_m);
  p->set_latitude_deg(lat_lon.latitude_deg);
  p->set_longitude_deg(lat_lon.longitude_deg);
  p->set_altitude_m(height_above_home_m + geo.reference_offset_m);
}

// The ground velocity: V along the (air) heading plus the wind. In still air, V along the heading
// itself: four libm calls a point fewer (a tenth of a scenario-2 plan's server CPU outside the
// solve).
void SetGroundVelocity(const Mission& mission, double heading_rad, pb::TrajectoryPoint* p) {
  if (mission.wind.east_m_s == 0.0 && mission.wind.north_m_s == 0.0) {
    p->set_ground_speed_m_s(mission.speed_m_s);
    p->set_course_deg(LocalToCompassHeadingDeg(p->heading_deg()));
    return;
  }
  const double east_m_s = mission.speed_m_s * std::cos(heading_rad) + mission.wind.east_m_s;
  const double north_m_s = mission.speed_m_s * std::sin(heading_rad) + mission.wind.north_m_s;
  p->set_ground_speed_m_s(std::hypot(east_m_s, north_m_s));
  p->set_course_deg(LocalToCompassHeadingDeg(RadToDeg(std::atan2(north_m_s, east_m_s))));
}

// PlanResult.warm_start: the plan as the next request's first iterate (core/warm_start.h).
void ToWarmStart(const Mission& mission, const Result<PlanarUav>& result, pb::PlanResult* out) {
  const PreviousPlan plan = PreviousPlanOf(mission, result);
  pb::WarmStart* warm = out->mutable_warm_start();
  warm->mutable_segments()->Reserve(static_cast<int>(plan.segments.size()));
  for (const PreviousSegment& in : plan.segments) {
    pb::WarmStartSegment* s = warm->add_segments();
    s->set_duration_s(in.duration_s);
    s->mutable_lateral_accel_m_s2()->Add(in.lateral_accel_m_s2.begin(),
                                         in.lateral_accel_m_s2.end());
    if (in.start_x_m && in.start_y_m && in.start_heading_deg) {
      s->mutable_start()->set_x_m(*in.start_x_m);
      s->mutable_start()->set_y_m(*in.start_y_m);
      s->mutable_start()->set_heading_deg(*in.start_heading_deg);
    }
    s->set_key(in.key);
  }
}

}  // namespace

void ToPlanResult(const Mission& mission, const Result<PlanarUav>& result,
                  const TrajectoryOutput& output, pb::PlanResult* out) {
  ToPlanResult(mission, result, AltitudeTrack{}, output, out);
}

void ToPlanResult(const Mission& mission, const Result<PlanarUav>& result,
                  const AltitudeTrack& altitude, const TrajectoryOutput& output,
                  pb::PlanResult* out) {
  out->set_status(ToPlanStatus(result.status));
  out->set_iterations(static_cast<uint32_t>(result.iterations));
  out->set_cost(result.cost);
  out->set_merit(result.merit);
  out->set_max_defect(result.max_defect);
  out->set_solve_time_ms(result.solve_time_ms);
  out->set_message(result.message);
  const std::vector<EndTolerance> tolerances = EndTolerances(mission);
  const std::vector<EndVerdict> verdicts = JudgeEnds(result, tolerances, altitude.end_z_defect_m);
  for (const EndVerdict& v : verdicts) {
    pb::WaypointResult* w = out->add_waypoint_results();
    w->set_met(v.met);
    w->set_miss_distance_m(v.miss_distance_m);
    w->set_heading_error_deg(v.heading_error_deg);
    w->set_arrival_time_s(v.arrival_time_s);
    w->set_altitude_error_m(v.altitude_error_m);
  }
  if (std::optional<std::string> miss = FirstMiss(verdicts, tolerances)) {
    // Only a converged solve becomes WAYPOINTS_MISSED: it is the answer, and it misses. The
    // others keep their status, which says the solve itself did not finish; their message
    // still says what is missed.
    if (result.status == SolveStatus::kConverged) out->set_status(pb::PLAN_STATUS_WAYPOINTS_MISSED);
    // The headline first: the miss for a plan that misses, the solve's own message otherwise.
    if (result.message.empty()) {
      out->set_message(*miss);
    } else if (out->status() == pb::PLAN_STATUS_WAYPOINTS_MISSED) {
      out->set_message(absl::StrCat(*miss, "; ", result.message));
    } else {
      out->set_message(absl::StrCat(result.message, "; ", *miss));
    }
  }
  const std::vector<ZoneVerdict> zones = JudgeZones(mission.zones, result);
  for (const ZoneVerdict& v : zones) {
    pb::ZoneResult* z = out->add_zone_results();
    z->set_min_clearance_m(v.min_clearance_m);
    z->set_kept(v.kept);
  }
  if (std::optional<std::string> breach = FirstBreach(mission.zones, zones)) {
    // A path through a zone is never to be flown, whatever else the solve achieved.
    out->set_status(pb::PLAN_STATUS_INFEASIBLE);
    out->set_message(out->message().empty() ? *breach
                                            : absl::StrCat(*breach, "; ", out->message()));
  }
  for (size_t j = 0; j < result.segments.size(); ++j) {
    const SegmentResult<PlanarUav>& segment = result.segments[j];
    pb::Segment* s = out->add_segments();
    s->set_duration_s(segment.duration_s);
    s->set_initial_duration_s(segment.initial_duration_s);
    s->set_kept(segment.kept);
    s->mutable_end_defect()->set_x_m(segment.end_defect[0]);
    s->mutable_end_defect()->set_y_m(segment.end_defect[1]);
    s->mutable_end_defect()->set_heading_rad(segment.end_defect[2]);
    if (j < altitude.end_z_defect_m.size()) {
      s->mutable_end_defect()->set_z_m(altitude.end_z_defect_m[j]);
    }
  }
  if (output.warm_start && !HasAltitudes(mission)) ToWarmStart(mission, result, out);
  if (output.omit) return;
  const size_t points = std::min(result.times_s.size(), result.states.size());
  const size_t kept =
      output.stride == 1 ? points : points / output.stride + result.segments.size() + 1;
  out->mutable_trajectory()->Reserve(static_cast<int>(kept));
  // Each segment's start time, for the altitudes of a geographic request.
  std::vector<double> segment_start_s(result.segments.size() + 1,
                                      points > 0 ? result.times_s[0] : 0);
  for (size_t k = 0; k < result.segments.size(); ++k) {
    segment_start_s[k + 1] = segment_start_s[k] + result.segments[k].duration_s;
  }
  int step_in_segment = 0;  // of point i, counted from its segment's first point
  for (size_t i = 0; i < points; ++i, ++step_in_segment) {
    if (i > 0 && i < result.segment_of_point.size() &&
        result.segment_of_point[i] != result.segment_of_point[i - 1]) {
      step_in_segment = 0;
    }
    if (step_in_segment % output.stride != 0 && i + 1 < points) continue;
    pb::TrajectoryPoint* p = out->add_trajectory();
    p->set_t_s(result.times_s[i]);
    p->set_x_m(result.states[i][0]);
    p->set_y_m(result.states[i][1]);
    p->set_heading_deg(RadToDeg(result.states[i][2]));
    if (i < result.controls.size()) p->set_lateral_accel(result.controls[i][0]);
    SetGroundVelocity(mission, result.states[i][2], p);
    const bool three_d = i < altitude.z_m.size();
    if (three_d) p->set_z_m(altitude.z_m[i]);
    if (i < altitude.climb_rate_m_s.size()) p->set_climb_rate_m_s(altitude.climb_rate_m_s[i]);
    if (output.geo && three_d) {
      SetGeographic(*output.geo, altitude.z_m[i], p);
    } else if (output.geo) {
      const size_t k = i < result.segment_of_point.size()
                           ? static_cast<size_t>(std::max(result.segment_of_point[i], 0))
                           : result.segments.size();
      const bool in_segment = k < result.segments.size();
      const double height_m =
          in_segment ? HeightAt(*output.geo, k, segment_start_s[k], result.segments[k].duration_s,
                                p->t_s())
                     : HeightAt(*output.geo, output.geo->heights_above_home_m.size(), 0, 0, 0);
      SetGeographic(*output.geo, height_m, p);
    }
  }
}

}  // namespace mspddp::server
