#pragma once

// The CLI's vehicle flags (--speed, --max-lateral-accel): each sets one field of the request's
// Vehicle, by name through the proto's descriptor, so that a new Vehicle field gets its flag
// from one row of kVehicleFlags (vehicle_flags.cc).

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

struct VehicleFlag {
  const char* flag;   // without the leading "--", e.g. "speed"
  const char* field;  // the Vehicle field it sets, e.g. "speed_m_s"
  const char* unit;   // as the help prints it, e.g. "m/s"
  const char* help;   // one line: what it is, and the value used when neither flag nor file set it
};

const std::vector<VehicleFlag>& VehicleFlags();

// The row for a flag name (without "--"), or nullptr.
const VehicleFlag* FindVehicleFlag(const std::string& name);

// A vehicle flag's value: a finite number > 0; errors name the flag.
absl::StatusOr<double> ParseVehicleValue(const VehicleFlag& flag, const std::string& text);

// Sets each (Vehicle field name, value) on request.vehicle.
// Errors if a row names no double field of Vehicle.
absl::Status ApplyVehicleValues(const std::vector<std::pair<std::string, double>>& values,
                                planner::v1::PlanRequest* request);

}  // namespace mspddp::client
