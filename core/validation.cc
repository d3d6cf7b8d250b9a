#include "core/validation.h"

#include <cmath>
#include <limits>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/warm_start.h"
#include "core/zone_rules.h"

namespace mspddp {
namespace {

// Finite is not enough: see kMaxCoordinate_m.
// The pose named `name`, or `name[index]` for index >= 0.
// A pose's z_m is set exactly when the start's is (a mission is 3D or planar as a whole).
void CheckPose(absl::string_view name, int index, const Pose2D& pose, bool altitudes, Checker* c) {
  c->Scope(name, index);
  c->Bounded("x_m", pose.x_m, kMaxCoordinate_m);
  c->Bounded("y_m", pose.y_m, kMaxCoordinate_m);
  c->Bounded("heading_deg", pose.heading_deg, kMaxHeading_deg);
  if (pose.z_m) {
    c->Bounded("z_m", *pose.z_m, kMaxCoordinate_m);
    if (!altitudes) c->Add("z_m", "is set but start.z_m is not: set z_m on every pose or on none");
  } else if (altitudes) {
    c->Add("z_m", "is unset but start.z_m is set: set z_m on every pose or on none");
  }
  c->Scope("", 0);
}

// The wind below the airspeed (the vehicle must make headway against it), the climb limits.
void CheckVertical(const Mission& m, Checker* c) {
  const bool east_ok = c->Bounded("wind.east_m_s", m.wind.east_m_s, kMaxSpeed_m_s);
  const bool north_ok = c->Bounded("wind.north_m_s", m.wind.north_m_s, kMaxSpeed_m_s);
  const double wind_m_s = std::hypot(m.wind.east_m_s, m.wind.north_m_s);
  // Against a valid airspeed only (a bad one is named by itself).
  if (east_ok && north_ok && m.speed_m_s >= kMinSpeed_m_s && m.speed_m_s <= kMaxSpeed_m_s &&
      !(wind_m_s < m.speed_m_s)) {
    c->Add("wind", absl::StrCat("speed ", wind_m_s, " m/s must be below the airspeed speed_m_s (",
                                m.speed_m_s, " m/s): the vehicle could not make headway"));
  }
  if (m.max_climb_rate_m_s) {
    c->Positive("max_climb_rate_m_s", *m.max_climb_rate_m_s, kMaxSpeed_m_s, 0, "m/s");
  }
  if (m.max_sink_rate_m_s) {
    c->Positive("max_sink_rate_m_s", *m.max_sink_rate_m_s, kMaxSpeed_m_s, 0, "m/s");
  }
  c->Positive("climb_weight", m.climb_weight, kMaxWeight, kMinControlWeight);
}

void CheckDurations(const Mission& m, Checker* c) {
  const std::optional<double> initial_s = InitialSegmentDuration(m);
  const bool initial_ok = !initial_s || c->Positive("initial_segment_duration_s", *initial_s,
                                                    kMaxSegmentDuration_s, 0, "s");
  const bool min_ok = c->Positive("min_segment_duration_s", m.min_segment_duration_s,
                                  kMaxSegmentDuration_s, 0, "s");
  const bool max_ok = c->Positive("max_segment_duration_s", m.max_segment_duration_s,
                                  kMaxSegmentDuration_s, 0, "s");
  if (!min_ok || !max_ok) return;
  if (m.min_segment_duration_s > m.max_segment_duration_s) {
    c->Add("min_segment_duration_s",
           absl::StrCat("must not exceed max_segment_duration_s (", m.max_segment_duration_s,
                        " s), got ", m.min_segment_duration_s));
    return;
  }
  if (initial_s && initial_ok && !m.leg_duration_bounds &&
      (*initial_s < m.min_segment_duration_s || *initial_s > m.max_segment_duration_s)) {
    c->Add("initial_segment_duration_s",
           absl::StrCat("must lie in [min_segment_duration_s, max_segment_duration_s] = [",
                        m.min_segment_duration_s, ", ", m.max_segment_duration_s, "] s, got ",
                        *initial_s,
                        m.initial_segment_duration_s ? "" : " (MSDDP's fixed duration, unset)"));
  }
}

}  // namespace

std::vector<FieldViolation> MissionViolations(const Mission& mission) {
  std::vector<FieldViolation> violations;
  Checker c(&violations);
  const bool altitudes = HasAltitudes(mission);
  CheckPose("start", -1, mission.start, altitudes, &c);
  for (size_t i = 0; i < mission.waypoints.size(); ++i) {
    CheckPose("waypoints", static_cast<int>(i), mission.waypoints[i], altitudes, &c);
  }
  CheckPose("goal", -1, mission.goal, altitudes, &c);
  if (!mission.waypoint_specs.empty() &&
      mission.waypoint_specs.size() != mission.waypoints.size()) {
    c.Add("waypoint_specs", absl::StrCat("has ", mission.waypoint_specs.size(),
                                         " entries, expected 0 or one per waypoint (",
                                         mission.waypoints.size(), ")"));
  }
  for (size_t i = 0; i < mission.waypoint_specs.size(); ++i) {
    c.Scope("waypoints", static_cast<int>(i));
    c.NonNegative("acceptance_radius_m", mission.waypoint_specs[i].acceptance_radius_m,
                  kMaxCoordinate_m);
  }
  c.Scope("goal", -1);
  c.NonNegative("acceptance_radius_m", mission.goal_spec.acceptance_radius_m, kMaxCoordinate_m);
  c.Scope("", 0);
  c.NonNegative("time_weight", mission.time_weight, kMaxWeight);
  c.Positive("speed_m_s", mission.speed_m_s, kMaxSpeed_m_s, kMinSpeed_m_s, "m/s");
  c.Positive("max_lateral_accel_deg_s2", mission.max_lateral_accel_deg_s2, kMaxLateralAccel_deg_s2,
             0, "deg/s^2");
  if (mission.steps_per_segment < 1) {
    c.Add("steps_per_segment", absl::StrCat("must be >= 1, got ", mission.steps_per_segment));
  }
  CheckDurations(mission, &c);
  CheckVertical(mission, &c);
  c.NonNegative("waypoint_weight", mission.waypoint_weight, kMaxWeight);
  c.Positive("control_weight", mission.control_weight, kMaxWeight, kMinControlWeight);
  c.Positive("waypoint_tolerance_m", mission.waypoint_tolerance_m,
             std::numeric_limits<double>::infinity(), 0, "m");
  c.Positive("heading_tolerance_deg", mission.heading_tolerance_deg,
             std::numeric_limits<double>::infinity(), 0, "deg");
  CheckZones(mission, &c);
  CheckWarmStart(mission, &c);
  return violations;
}

}  // namespace mspddp
