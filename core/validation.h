#pragma once

// The rules a mission and a solver Problem must keep, written once. BuildProblem, the service's
// request validation (server/validate.cc, which renames the fields to the request's paths) and
// the Ipopt peer ask here, so that they all refuse the same inputs, and name every bad field.

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/problem.h"

namespace mspddp {

struct FieldViolation {
  // The path of the bad value in the checked struct: "waypoints[2].x_m", "speed_m_s",
  // "segments[1].min_duration_s", ...
  std::string field;
  std::string description;  // what is wrong, e.g. "must lie in (0, 1e+06] s, got -2"
};

// Every rule `mission` breaks, in the order start, waypoints, goal, vehicle, settings; empty when
// BuildProblem accepts it. A value wrong by itself is named by itself; pairs (the duration
// bounds, the initial duration between them) are compared only once each member is valid.
std::vector<FieldViolation> MissionViolations(const Mission& mission);

// Every rule `problem` breaks, for solvers that take a Problem directly (the Ipopt peer):
// the model's speed, the weights, the control limits, each segment's steps, target and
// durations, and the initial controls' count.
std::vector<FieldViolation> ProblemViolations(const Problem<PlanarUav>& problem);

// InvalidArgument "invalid <what>: <field> <description>; ..." listing every violation; OK when
// there is none.
absl::Status ViolationsStatus(absl::string_view what,
                              const std::vector<FieldViolation>& violations);

}  // namespace mspddp
