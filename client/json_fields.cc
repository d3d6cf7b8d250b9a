#include "client/json_fields.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"

namespace mspddp::client {

const nlohmann::json* Member(const nlohmann::json& json, const char* key) {
  if (!json.is_object()) return nullptr;
  const auto it = json.find(key);
  return it == json.end() ? nullptr : &*it;
}

absl::StatusOr<double> JsonNumber(const nlohmann::json& json, const std::string& field,
                                  bool null_is_nan) {
  if (json.is_number()) return json.get<double>();
  if (json.is_null() && null_is_nan) return std::numeric_limits<double>::quiet_NaN();
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": a number expected, found ", json.type_name()));
}

absl::StatusOr<int> JsonInteger(const nlohmann::json& json, const std::string& field) {
  absl::StatusOr<double> value = JsonNumber(json, field, false);
  if (!value.ok()) return value.status();
  if (std::trunc(*value) != *value || std::abs(*value) > std::numeric_limits<int>::max()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": an integer expected, found ", *value));
  }
  return static_cast<int>(*value);
}

absl::Status JsonArraySize(const nlohmann::json& json, const std::string& field, size_t min_n,
                           size_t max_n) {
  if (!json.is_array()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": an array expected, found ", json.type_name()));
  }
  if (json.size() < min_n || json.size() > max_n) {
    const std::string expected =
        min_n == max_n ? absl::StrCat(min_n) : absl::StrCat(min_n, " to ", max_n);
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", expected, " values expected, found ", json.size()));
  }
  return absl::OkStatus();
}

}  // namespace mspddp::client
