#include "server/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/validation.h"
#include "google/rpc/status.pb.h"
#include "server/convert.h"
#include "server/geo.h"

namespace mspddp::server {
namespace {

namespace pb = ::mspddp::planner::v1;

class Violations {
 public:
  explicit Violations(google::rpc::BadRequest* out) : out_(out) {}

  void Add(const std::string& field, const std::string& description) {
    auto* v = out_->add_field_violations();
    v->set_field(field);
    v->set_description(description);
  }

  // Whether a violation names `field`, a field inside it, or a message holding it.
  bool Covers(const std::string& field) const {
    return std::any_of(out_->field_violations().begin(), out_->field_violations().end(),
                       [&](const auto& v) {
                         return v.field() == field || absl::StartsWith(v.field(), field + ".") ||
                                absl::StartsWith(field, v.field() + ".");
                       });
  }

 private:
  google::rpc::BadRequest* out_;
};

constexpr double kMaxAltitude_m = 1e5;  // beyond any aircraft, either way
constexpr int kMaxZoneVertices = 4096;

// One pose in the request's form: a geographic request's local pose (or a local request's
// geographic one) is refused by its own name, a missing one as required.
void CheckForm(bool geographic, bool has_local, bool has_geo, const std::string& local,
               const std::string& geo, Violations* v) {
  if (geographic && has_local) {
    v->Add(local, absl::StrCat("is the local form in a geographic request (home is set or every "
                               "pose is geographic): give ",
                               geo, " only"));
  } else if (!geographic && has_geo) {
    v->Add(geo,
           "is the geographic form in a local request: a geographic request gives home and "
           "geographic poses only (start_geo, goal_geo, waypoints[].geo_pose)");
  } else if (geographic ? !has_geo : !has_local) {
    v->Add(geographic ? geo : local, "is required");
  }
}

void CheckGeoPose(const std::string& name, const pb::GeoPose& pose, Violations* v) {
  if (absl::Status s = CheckLatitude(pose.latitude_deg()); !s.ok()) {
    v->Add(name + ".latitude_deg", std::string(s.message()));
  }
  if (absl::Status s = CheckLongitude(pose.longitude_deg()); !s.ok()) {
    v->Add(name + ".longitude_deg", std::string(s.message()));
  }
  if (!(std::abs(pose.altitude_m()) <= kMaxAltitude_m)) {
    v->Add(name + ".altitude_m", absl::StrCat("must be finite and within +-", kMaxAltitude_m,
                                              " m, got ", pose.altitude_m()));
  }
}

// A geographic request's home, its poses' coordinates and the altitude reference.
void CheckGeographic(const pb::PlanRequest& request, bool check_waypoints, Violations* v) {
  if (!request.has_home()) {
    v->Add("home", "is required by a geographic request (the origin of its local x/y plane)");
  } else {
    CheckGeoPose("home", request.home(), v);
  }
  if (!pb::AltitudeReference_IsValid(request.altitude_reference())) {
    v->Add("altitude_reference",
           absl::StrCat("unknown altitude reference ", request.altitude_reference(),
                        " (relative to home or AMSL; there is no terrain reference: the planner "
                        "has no terrain model)"));
  }
  if (request.has_start_geo()) CheckGeoPose("start_geo", request.start_geo(), v);
  for (int i = 0; check_waypoints && i < request.waypoints_size(); ++i) {
    if (request.waypoints(i).has_geo_pose()) {
      CheckGeoPose(absl::StrCat("waypoints[", i, "].geo_pose"), request.waypoints(i).geo_pose(), v);
    }
  }
  if (request.has_goal_geo()) CheckGeoPose("goal_geo", request.goal_geo(), v);
}

// Each zone's points in the request's form, and few enough of them: the solver evaluates every
// zone at every node of the plan, so their count is its cost.
void CheckZoneForms(const pb::PlanRequest& request, bool geographic, Violations* v) {
  if (request.zones_size() > kMaxZones) {
    v->Add("zones", absl::StrCat("has ", request.zones_size(),
                                 " entries, more than this server's limit of ", kMaxZones));
    return;
  }
  int vertices = 0;
  for (int i = 0; i < request.zones_size(); ++i) {
    const pb::Zone& zone = request.zones(i);
    const std::string name = absl::StrCat("zones[", i, "]");
    if (zone.has_circle()) {
      const pb::Circle& circle = zone.circle();
      CheckForm(geographic, circle.has_center(), circle.has_center_geo(), name + ".circle.center",
                name + ".circle.center_geo", v);
      if (geographic && circle.has_center_geo()) {
        CheckGeoPose(name + ".circle.center_geo", circle.center_geo(), v);
      }
    } else if (zone.has_polygon()) {
      const pb::Polygon& polygon = zone.polygon();
      vertices += polygon.vertices_size() + polygon.vertices_geo_size();
      const std::string local = name + ".polygon.vertices", geo = name + ".polygon.vertices_geo";
      if (geographic && polygon.vertices_size() > 0) {
        v->Add(local,
               absl::StrCat("is the local form in a geographic request: give ", geo, " only"));
      } else if (!geographic && polygon.vertices_geo_size() > 0) {
        v->Add(geo, "is the geographic form in a local request: give vertices (x_m, y_m)");
      }
      for (int k = 0; geographic && k < polygon.vertices_geo_size(); ++k) {
        CheckGeoPose(absl::StrCat(geo, "[", k, "]"), polygon.vertices_geo(k), v);
      }
    } else {
      v->Add(name, "needs a shape: a circle or a polygon");
    }
  }
  if (vertices > kMaxZoneVertices) {
    v->Add("zones", absl::StrCat("have ", vertices,
                                 " polygon vertices in all, more than this "
                                 "server's limit of ",
                                 kMaxZoneVertices));
  }
}

// proto3 gives an absent message default values: a missing pose would plan from (0, 0, 0).
void CheckPresence(const pb::PlanRequest& request, const RequestLimits& limits, Violations* v) {
  const bool geographic = IsGeographic(request);
  CheckForm(geographic, request.has_start(), request.has_start_geo(), "start", "start_geo", v);
  const bool too_many_waypoints = request.waypoints_size() > limits.max_waypoints;
  if (too_many_waypoints) {
    v->Add("waypoints",
           absl::StrCat("has ", request.waypoints_size(),
                        " entries, more than this server's limit of ", limits.max_waypoints));
  } else {
    for (int i = 0; i < request.waypoints_size(); ++i) {
      const std::string name = absl::StrCat("waypoints[", i, "].");
      CheckForm(geographic, request.waypoints(i).has_pose(), request.waypoints(i).has_geo_pose(),
                name + "pose", name + "geo_pose", v);
    }
  }
  CheckForm(geographic, request.has_goal(), request.has_goal_geo(), "goal", "goal_geo", v);
  if (geographic) CheckGeographic(request, !too_many_waypoints, v);
  CheckZoneForms(request, geographic, v);
  if (!pb::Algorithm_IsValid(request.options().algorithm())) {
    v->Add("options.algorithm", absl::StrCat("unknown algorithm ", request.options().algorithm()));
  }
  if (!pb::Shooting_IsValid(request.options().shooting())) {
    v->Add("options.shooting", absl::StrCat("unknown shooting ", request.options().shooting()));
  } else if (request.options().shooting() == pb::SHOOTING_PINNED &&
             request.options().continuous_path()) {
    v->Add("options.continuous_path", "contradicts options.shooting SHOOTING_PINNED");
  }
}

// The mission's own rules, with the request's field paths.
void CheckMission(const pb::PlanRequest& request, const RequestLimits& limits, Violations* v) {
  // Past the limit the waypoints are already refused as a whole: not thousands of them on top.
  const bool too_many_waypoints = request.waypoints_size() > limits.max_waypoints;
  // Without a valid home every converted position is wrong: home's violation says why.
  const bool bad_home = IsGeographic(request) && v->Covers("home");
  for (const FieldViolation& violation : MissionViolations(ToMission(request))) {
    if (too_many_waypoints && absl::StartsWith(violation.field, "waypoints[")) continue;
    const std::string field = ToRequestField(violation.field, request);
    // A field already refused (a latitude out of range, a bank angle of 95 deg) is not refused
    // again for what it converts to.
    if (v->Covers(field)) continue;
    if (bad_home && field != ToRequestField(violation.field)) continue;
    v->Add(field, violation.description);
  }
}

// The turn limit's forms (Vehicle): each valid by itself, and any two set agreeing.
void CheckTurnLimits(const pb::PlanRequest& request, Violations* v) {
  const pb::Vehicle& vehicle = request.vehicle();
  if (vehicle.has_max_lateral_accel_m_s2() && !(vehicle.max_lateral_accel_m_s2() > 0)) {
    v->Add("vehicle.max_lateral_accel_m_s2",
           absl::StrCat("must be > 0 m/s^2, got ", vehicle.max_lateral_accel_m_s2()));
  }
  if (vehicle.has_max_bank_angle_deg() &&
      !(vehicle.max_bank_angle_deg() > 0 && vehicle.max_bank_angle_deg() < 90)) {
    v->Add("vehicle.max_bank_angle_deg",
           absl::StrCat("must be in (0, 90) degrees, got ", vehicle.max_bank_angle_deg()));
  }
  if (vehicle.has_min_turn_radius_m() &&
      !(vehicle.min_turn_radius_m() > 0 && std::isfinite(vehicle.min_turn_radius_m()))) {
    v->Add("vehicle.min_turn_radius_m",
           absl::StrCat("must be a finite number > 0 m, got ", vehicle.min_turn_radius_m()));
  }
  const std::vector<TurnLimit> limits = TurnLimits(vehicle, DefaultSpeed_m_s(request));
  for (size_t i = 1; i < limits.size(); ++i) {
    const TurnLimit& first = limits.front();
    const TurnLimit& other = limits[i];
    if (v->Covers("vehicle." + first.field) || v->Covers("vehicle." + other.field)) continue;
    const double scale =
        std::max(std::abs(first.lateral_accel_m_s2), std::abs(other.lateral_accel_m_s2));
    if (std::abs(first.lateral_accel_m_s2 - other.lateral_accel_m_s2) <= 1e-6 * scale) continue;
    v->Add("vehicle." + other.field, absl::StrCat("contradicts vehicle.", first.field,
                                                  ": they bound the lateral "
                                                  "acceleration by ",
                                                  other.lateral_accel_m_s2, " and ",
                                                  first.lateral_accel_m_s2, " m/s^2; set one"));
  }
}

// This server's limits, and the stopping rule (SolveOptions, not part of the mission).
void CheckLimits(const pb::PlanRequest& request, const RequestLimits& limits, Violations* v) {
  const pb::SolverOptions& o = request.options();
  // The effective value (unset is the Mission default) must fit this server's limit too.
  const int64_t steps =
      o.has_steps_per_segment() ? int64_t{o.steps_per_segment()} : Mission{}.steps_per_segment;
  if (steps > limits.max_steps_per_segment) {
    v->Add("options.steps_per_segment",
           absl::StrCat(steps, " exceeds this server's limit of ", limits.max_steps_per_segment));
  } else if (steps > 0 && request.waypoints_size() <= limits.max_waypoints) {
    // The solver's memory grows with the steps of all segments together.
    const int64_t segments = int64_t{request.waypoints_size()} + 1;
    const int64_t total = steps * segments;
    if (total > limits.max_total_steps) {
      v->Add("options.steps_per_segment",
             absl::StrCat(steps, " steps x ", segments, " segments = ", total,
                          " steps exceeds this server's limit of ", limits.max_total_steps,
                          " in total"));
    }
  }
  if (o.has_max_iterations() && o.max_iterations() == 0) {
    v->Add("options.max_iterations", "must be > 0");
  }
  if (o.has_max_iterations() && o.max_iterations() > static_cast<uint32_t>(limits.max_iterations)) {
    v->Add("options.max_iterations", absl::StrCat("must be <= ", limits.max_iterations));
  }
  if (o.has_tolerance() && !(std::isfinite(o.tolerance()) && o.tolerance() > 0)) {
    v->Add("options.tolerance", absl::StrCat("must be a finite number > 0, got ", o.tolerance()));
  }
}

}  // namespace

absl::Status ValidateLimits(const RequestLimits& limits) {
  if (limits.max_waypoints < 0) return absl::InvalidArgumentError("max_waypoints must be >= 0");
  if (limits.max_steps_per_segment < 1) {
    return absl::InvalidArgumentError("max_steps (max_steps_per_segment) must be >= 1");
  }
  if (limits.max_total_steps < 1) return absl::InvalidArgumentError("max_total_steps must be >= 1");
  if (limits.max_request_id_chars < 0) {
    return absl::InvalidArgumentError("max_request_id_chars must be >= 0");
  }
  if (limits.max_iterations < 1) return absl::InvalidArgumentError("max_iterations must be >= 1");
  if (!(limits.max_solve_s > 0 && limits.max_solve_s <= 86400)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_solve_s must be in (0, 86400] seconds (got ", limits.max_solve_s, ")"));
  }
  return absl::OkStatus();
}

google::rpc::BadRequest ValidateRequest(const pb::PlanRequest& request,
                                        const RequestLimits& limits) {
  google::rpc::BadRequest bad;
  Violations v(&bad);
  if (static_cast<int>(request.request_id().size()) > limits.max_request_id_chars) {
    v.Add("request_id", absl::StrCat("is ", request.request_id().size(), " characters, more than ",
                                     limits.max_request_id_chars));
  }
  CheckPresence(request, limits, &v);
  CheckTurnLimits(request, &v);
  CheckMission(request, limits, &v);
  CheckLimits(request, limits, &v);
  return bad;
}

grpc::Status InvalidArgumentStatus(const google::rpc::BadRequest& bad) {
  std::vector<std::string> parts;
  for (const auto& violation : bad.field_violations()) {
    parts.push_back(absl::StrCat(violation.field(), ": ", violation.description()));
  }
  const std::string message = absl::StrCat("invalid PlanRequest: ", absl::StrJoin(parts, "; "));
  google::rpc::Status status;
  status.set_code(grpc::StatusCode::INVALID_ARGUMENT);
  status.set_message(message);
  status.add_details()->PackFrom(bad);
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message, status.SerializeAsString());
}

}  // namespace mspddp::server
