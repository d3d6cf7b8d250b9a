#pragma once

// Reading typed values out of nlohmann::json without exceptions: errors name the field in the
// file's own terms ("mission.items[3].params[4]: a number expected, found string").

#include <string>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace mspddp::client {

// The member or nullptr (also where json is not an object).
const nlohmann::json* Member(const nlohmann::json& json, const char* key);

// A JSON number as a double; null as NaN where null_is_nan (QGroundControl writes NaN as null).
absl::StatusOr<double> JsonNumber(const nlohmann::json& json, const std::string& field,
                                  bool null_is_nan);

// A JSON number with an integral value (1 and 1.0 alike).
absl::StatusOr<int> JsonInteger(const nlohmann::json& json, const std::string& field);

// An array of exactly n (min_n..max_n) entries.
absl::Status JsonArraySize(const nlohmann::json& json, const std::string& field, size_t min_n,
                           size_t max_n);

}  // namespace mspddp::client
