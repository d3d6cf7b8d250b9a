#pragma once

// The rules a mission's zones keep (part of MissionViolations, core/validation.h): each zone well
// formed, then the start, every waypoint and the goal on the allowed side of every zone by its
// margin (PX4's rule), since no path can leave or reach a point the zones forbid.

#include "core/field_violation.h"
#include "core/mission.h"

namespace mspddp {

// Adds every rule the mission's zones break to `checker`, named by the request's paths:
// "zones[1].circle.radius_m", "zones[0].polygon.vertices", "waypoints[2].pose" (its description
// naming the zone: "lies inside zones[1] ('pad')").
void CheckZones(const Mission& mission, Checker* checker);

}  // namespace mspddp
