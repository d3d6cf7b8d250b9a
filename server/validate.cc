#include "server/validate.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/mission.h"
#include "google/rpc/status.pb.h"

namespace mspddp::server {
namespace {

namespace pb = ::mspddp::planner::v1;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// "must be > 0" for an open lower bound at 0, "must lie in [min, max]" and the like otherwise.
std::string RangeText(bool open_at_zero, double min, double max, double value) {
  const char* low = open_at_zero && min == 0 ? "(" : "[";
  if (max == kInfinity)
    return absl::StrCat("must be ", *low == '(' ? "> " : ">= ", min, ", got ", value);
  return absl::StrCat("must lie in ", low, min, ", ", max, "], got ", value);
}

class Violations {
 public:
  explicit Violations(google::rpc::BadRequest* out) : out_(out) {}

  void Add(const std::string& field, const std::string& description) {
    auto* v = out_->add_field_violations();
    v->set_field(field);
    v->set_description(description);
  }
  // Returns whether the value is finite, adding a violation when it is not.
  bool Finite(const std::string& field, double value) {
    if (std::isfinite(value)) return true;
    Add(field, absl::StrCat("must be a finite number, got ", value));
    return false;
  }
  void Bounded(const std::string& field, double value, double max_abs) {
    if (Finite(field, value) && std::abs(value) > max_abs) {
      Add(field, absl::StrCat("must lie in [-", max_abs, ", ", max_abs, "], got ", value));
    }
  }
  // Positive, and within [min, max] when min > 0 (the bounds of core/mission.h).
  void Positive(const std::string& field, double value, double max = kInfinity, double min = 0) {
    if (!Finite(field, value)) return;
    if (value <= 0 || value < min || value > max) Add(field, RangeText(true, min, max, value));
  }
  void NonNegative(const std::string& field, double value, double max = kInfinity) {
    if (Finite(field, value) && (value < 0 || value > max)) {
      Add(field, RangeText(false, 0, max, value));
    }
  }

 private:
  google::rpc::BadRequest* out_;
};

void CheckPose(const std::string& path, bool present, const pb::Pose2D& pose, Violations* v) {
  if (!present) {
    v->Add(path, "is required");
    return;
  }
  // Finite is not enough: see kMaxCoordinate_m (core/mission.h).
  v->Bounded(path + ".x_m", pose.x_m(), kMaxCoordinate_m);
  v->Bounded(path + ".y_m", pose.y_m(), kMaxCoordinate_m);
  v->Bounded(path + ".heading_deg", pose.heading_deg(), kMaxHeading_deg);
}

void CheckWaypoints(const pb::PlanRequest& request, const RequestLimits& limits, Violations* v) {
  if (request.waypoints_size() > limits.max_waypoints) {
    v->Add("waypoints",
           absl::StrCat("has ", request.waypoints_size(),
                        " entries, more than this server's limit of ", limits.max_waypoints));
    return;  // don't list thousands of per-waypoint violations on top
  }
  for (int i = 0; i < request.waypoints_size(); ++i) {
    const auto& waypoint = request.waypoints(i);
    CheckPose(absl::StrCat("waypoints[", i, "].pose"), waypoint.has_pose(), waypoint.pose(), v);
  }
}

// A present Vehicle is taken literally (proto3 cannot tell 0 from unset); omit it for the paper's.
void CheckVehicle(const pb::PlanRequest& request, Violations* v) {
  if (!request.has_vehicle()) return;
  v->Positive("vehicle.speed_m_s", request.vehicle().speed_m_s(), kMaxSpeed_m_s, kMinSpeed_m_s);
  v->Positive("vehicle.max_lateral_accel_deg_s2", request.vehicle().max_lateral_accel_deg_s2(),
              kMaxLateralAccel_deg_s2);
}

void CheckDurations(const pb::SolverOptions& o, Violations* v) {
  // The effective values: unset ones are the paper's defaults (5, 38 s; an unset initial duration
  // is MSDDP's fixed 18 s, and for MSPDDP each segment's own, already within the bounds).
  const bool initial_given =
      o.has_initial_segment_duration_s() || o.algorithm() == pb::ALGORITHM_MSDDP;
  const double initial_s =
      o.has_initial_segment_duration_s() ? o.initial_segment_duration_s() : kPaperSegmentDuration_s;
  const double min_s = o.has_min_segment_duration_s() ? o.min_segment_duration_s() : 5;
  const double max_s = o.has_max_segment_duration_s() ? o.max_segment_duration_s() : 38;
  bool ok = true;
  if (o.has_min_segment_duration_s()) {
    ok &= v->Finite("options.min_segment_duration_s", min_s);
    if (ok && min_s <= 0) {
      v->Add("options.min_segment_duration_s", absl::StrCat("must be > 0, got ", min_s));
      ok = false;
    }
  }
  if (o.has_max_segment_duration_s()) ok &= v->Finite("options.max_segment_duration_s", max_s);
  if (o.has_initial_segment_duration_s()) {
    ok &= v->Finite("options.initial_segment_duration_s", initial_s);
  }
  if (!ok) return;
  if (max_s > kMaxSegmentDuration_s) {
    v->Add("options.max_segment_duration_s",
           absl::StrCat("must be <= ", kMaxSegmentDuration_s, " s, got ", max_s));
    return;
  }
  if (min_s > max_s) {
    v->Add("options.min_segment_duration_s",
           absl::StrCat("min_segment_duration_s ", min_s, " s exceeds max_segment_duration_s ",
                        max_s, " s"));
  } else if (initial_given && (initial_s < min_s || initial_s > max_s)) {
    v->Add("options.initial_segment_duration_s",
           absl::StrCat("must lie in [", min_s, ", ", max_s, "] s, got ", initial_s));
  }
}

void CheckOptions(const pb::PlanRequest& request, const RequestLimits& limits, Violations* v) {
  const pb::SolverOptions& o = request.options();
  if (!pb::Algorithm_IsValid(o.algorithm())) {
    v->Add("options.algorithm", absl::StrCat("unknown algorithm ", o.algorithm()));
  }
  // The effective value (unset is the paper's 180) must fit this server's limit too.
  const uint32_t steps = o.has_steps_per_segment() ? o.steps_per_segment() : 180;
  if (steps == 0) {
    v->Add("options.steps_per_segment", "must be > 0");
  } else if (steps > static_cast<uint32_t>(limits.max_steps_per_segment)) {
    v->Add("options.steps_per_segment",
           absl::StrCat(steps, " exceeds this server's limit of ", limits.max_steps_per_segment));
  } else if (request.waypoints_size() <= limits.max_waypoints) {
    // The solver's memory grows with the steps of all segments together.
    const int64_t segments = int64_t{request.waypoints_size()} + 1;
    const int64_t total = int64_t{steps} * segments;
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
  if (o.has_max_iterations() && o.max_iterations() > 100000) {
    v->Add("options.max_iterations", "must be <= 100000");
  }
  if (o.has_tolerance()) v->Positive("options.tolerance", o.tolerance());
  if (o.has_waypoint_weight()) {
    v->NonNegative("options.waypoint_weight", o.waypoint_weight(), kMaxWeight);
  }
  if (o.has_control_weight()) {
    v->Positive("options.control_weight", o.control_weight(), kMaxWeight, kMinControlWeight);
  }
  CheckDurations(o, v);
}

}  // namespace

google::rpc::BadRequest ValidateRequest(const pb::PlanRequest& request,
                                        const RequestLimits& limits) {
  google::rpc::BadRequest bad;
  Violations v(&bad);
  if (static_cast<int>(request.request_id().size()) > limits.max_request_id_chars) {
    v.Add("request_id", absl::StrCat("is ", request.request_id().size(), " characters, more than ",
                                     limits.max_request_id_chars));
  }
  CheckPose("start", request.has_start(), request.start(), &v);
  CheckWaypoints(request, limits, &v);
  CheckPose("goal", request.has_goal(), request.goal(), &v);
  CheckVehicle(request, &v);
  CheckOptions(request, limits, &v);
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
