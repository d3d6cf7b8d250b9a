#include "core/field_violation.h"

namespace mspddp {

absl::Status ViolationsStatus(absl::string_view what,
                              const std::vector<FieldViolation>& violations) {
  if (violations.empty()) return absl::OkStatus();
  std::vector<std::string> parts;
  parts.reserve(violations.size());
  for (const FieldViolation& v : violations) parts.push_back(v.field + " " + v.description);
  return absl::InvalidArgumentError(
      absl::StrCat("invalid ", what, ": ", absl::StrJoin(parts, "; ")));
}

}  // namespace mspddp
