#include "server/validate.h"

#include <cmath>
#include <cstdint>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/validation.h"
#include "google/rpc/status.pb.h"
#include "server/convert.h"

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

 private:
  google::rpc::BadRequest* out_;
};

// proto3 gives an absent message default values: a missing pose would plan from (0, 0, 0).
void CheckPresence(const pb::PlanRequest& request, const RequestLimits& limits, Violations* v) {
  if (!request.has_start()) v->Add("start", "is required");
  if (request.waypoints_size() > limits.max_waypoints) {
    v->Add("waypoints",
           absl::StrCat("has ", request.waypoints_size(),
                        " entries, more than this server's limit of ", limits.max_waypoints));
  } else {
    for (int i = 0; i < request.waypoints_size(); ++i) {
      if (!request.waypoints(i).has_pose())
        v->Add(absl::StrCat("waypoints[", i, "].pose"), "is required");
    }
  }
  if (!request.has_goal()) v->Add("goal", "is required");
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
  for (const FieldViolation& violation : MissionViolations(ToMission(request))) {
    if (too_many_waypoints && absl::StartsWith(violation.field, "waypoints[")) continue;
    v->Add(ToRequestField(violation.field), violation.description);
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
