#pragma once

// The rules a mission and a solver Problem must keep, written once. BuildProblem, the service's
// request validation (server/validate.cc, which renames the fields to the request's paths) and
// the Ipopt peer ask here, so that they all refuse the same inputs, and name every bad field.

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/field_violation.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/problem.h"
#include "core/problem_rules.h"

namespace mspddp {

// Every rule `mission` breaks, in the order start, waypoints, goal, vehicle, settings; empty when
// BuildProblem accepts it. A value wrong by itself is named by itself; pairs (the duration
// bounds, the initial duration between them) are compared only once each member is valid.
std::vector<FieldViolation> MissionViolations(const Mission& mission);

}  // namespace mspddp
