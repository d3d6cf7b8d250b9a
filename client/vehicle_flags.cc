#include "client/vehicle_flags.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iterator>

#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"

namespace mspddp::client {

namespace pb = google::protobuf;
using planner::v1::Vehicle;

const std::vector<VehicleFlag>& VehicleFlags() {
  // One row per flag; a flag for a new double field of Vehicle is one more row.
  static const std::vector<VehicleFlag> kVehicleFlags = {
      {"speed", "speed_m_s", "m/s", "airspeed (default: the file's, else 15 geographic, 1 local)"},
      {"bank-angle", "max_bank_angle_deg", "deg", "steepest bank (default: file's, else 30 geo)"},
      {"min-turn-radius", "min_turn_radius_m", "m", "tightest turn radius at the airspeed"},
      {"max-lateral-accel", "max_lateral_accel_deg_s2", "deg/s^2",
       "|a_y| bound, deprecated form (default: file's)"},
      {"max-climb-rate", "max_climb_rate_m_s", "m/s", "3D plans' fastest climb (default: V / 3)"},
      {"max-sink-rate", "max_sink_rate_m_s", "m/s", "3D plans' fastest sink (default: V / 3)"},
  };
  return kVehicleFlags;
}

const VehicleFlag* FindVehicleFlag(const std::string& name) {
  for (const VehicleFlag& f : VehicleFlags()) {
    if (name == f.flag) return &f;
  }
  return nullptr;
}

absl::StatusOr<double> ParseVehicleValue(const VehicleFlag& flag, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(value) || value <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag.flag, ": '", text, "' is not a positive number (", flag.unit, ")"));
  }
  return value;
}

absl::Status ApplyVehicleValues(const std::vector<std::pair<std::string, double>>& values,
                                planner::v1::PlanRequest* request) {
  Vehicle* vehicle = request->mutable_vehicle();
  // A turn limit on the command line replaces the file's, in whichever form the file gave it
  // (the server refuses two that disagree).
  static constexpr const char* kTurnLimits[] = {"max_lateral_accel_deg_s2",
                                                "max_lateral_accel_m_s2", "max_bank_angle_deg",
                                                "min_turn_radius_m"};
  for (const auto& [field_name, value] : values) {
    if (std::find(std::begin(kTurnLimits), std::end(kTurnLimits), field_name) ==
        std::end(kTurnLimits)) {
      continue;
    }
    for (const char* limit : kTurnLimits) {
      vehicle->GetReflection()->ClearField(vehicle, Vehicle::descriptor()->FindFieldByName(limit));
    }
  }
  for (const auto& [field_name, value] : values) {
    const pb::FieldDescriptor* field = Vehicle::descriptor()->FindFieldByName(field_name);
    if (field == nullptr || field->cpp_type() != pb::FieldDescriptor::CPPTYPE_DOUBLE) {
      return absl::InternalError(absl::StrCat("vehicle flag for ", field_name,
                                              ": not a double field of planner.v1.Vehicle"));
    }
    vehicle->GetReflection()->SetDouble(vehicle, field, value);
  }
  return absl::OkStatus();
}

}  // namespace mspddp::client
