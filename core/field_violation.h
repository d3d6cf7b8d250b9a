#pragma once

// A rule broken by one field of a checked struct, and the checks that collect them: shared by the
// mission rules (core/validation.h) and the problem rules (core/problem_rules.h).

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"

namespace mspddp {

struct FieldViolation {
  // The path of the bad value in the checked struct: "waypoints[2].x_m", "speed_m_s",
  // "segments[1].min_duration_s", ...
  std::string field;
  std::string description;  // what is wrong, e.g. "must lie in (0, 1e+06] s, got -2"
};

// InvalidArgument "invalid <what>: <field> <description>; ..." listing every violation; OK when
// there is none.
absl::Status ViolationsStatus(absl::string_view what,
                              const std::vector<FieldViolation>& violations);

// Appends violations; each check returns whether its value is valid, so that pairs are compared
// only between valid members.
class Checker {
 public:
  explicit Checker(std::vector<FieldViolation>* out) : out_(out) {}

  // The fields added from now on are under `array[index].`, or `array.` for a negative index (an
  // empty array: none). The path is built only when a rule is broken, so that checking valid
  // input allocates nothing.
  void Scope(absl::string_view array, int index) {
    scope_ = array;
    index_ = index;
  }
  // The scope's path, "array[index]" (or "array").
  std::string ScopePath() const {
    return index_ < 0 ? std::string(scope_) : absl::StrCat(scope_, "[", index_, "]");
  }

  void Add(absl::string_view field, std::string description) {
    out_->push_back({scope_.empty() ? std::string(field) : absl::StrCat(ScopePath(), ".", field),
                     std::move(description)});
  }
  bool Finite(absl::string_view field, double value) {
    if (std::isfinite(value)) return true;
    Add(field, absl::StrCat("must be a finite number, got ", value));
    return false;
  }
  // Finite, and within [-max_abs, max_abs].
  bool Bounded(absl::string_view field, double value, double max_abs) {
    if (!Finite(field, value)) return false;
    if (std::abs(value) <= max_abs) return true;
    Add(field, absl::StrCat("must lie in [-", max_abs, ", ", max_abs, "], got ", value));
    return false;
  }
  // Finite, > 0 and within [min, max] (min = 0 leaves the interval open at 0).
  bool Positive(absl::string_view field, double value,
                double max = std::numeric_limits<double>::infinity(), double min = 0,
                absl::string_view unit = "") {
    if (!Finite(field, value)) return false;
    if (value > 0 && value >= min && value <= max) return true;
    const std::string suffix = unit.empty() ? "" : absl::StrCat(" ", unit);
    if (std::isinf(max)) {
      Add(field, absl::StrCat("must be > ", min, suffix, ", got ", value));
    } else {
      Add(field, absl::StrCat("must lie in ", min > 0 ? "[" : "(", min, ", ", max, "]", suffix,
                              ", got ", value));
    }
    return false;
  }
  // Finite and within [0, max].
  bool NonNegative(absl::string_view field, double value,
                   double max = std::numeric_limits<double>::infinity()) {
    if (!Finite(field, value)) return false;
    if (value >= 0 && value <= max) return true;
    Add(field, std::isinf(max) ? absl::StrCat("must be >= 0, got ", value)
                               : absl::StrCat("must lie in [0, ", max, "], got ", value));
    return false;
  }
  template <class Vector>
  bool AllFinite(absl::string_view field, const Vector& v) {
    if (v.allFinite()) return true;
    Add(field, absl::StrCat("must be finite, got (",
                            absl::StrJoin(v.data(), v.data() + v.size(), ", "), ")"));
    return false;
  }
  template <class Vector>
  bool AllNonNegative(absl::string_view field, const Vector& v) {
    if (v.allFinite() && (v.array() >= 0.0).all()) return true;
    Add(field, absl::StrCat("must be finite and >= 0, got (",
                            absl::StrJoin(v.data(), v.data() + v.size(), ", "), ")"));
    return false;
  }

 private:
  std::vector<FieldViolation>* out_;
  absl::string_view scope_;
  int index_ = 0;
};

}  // namespace mspddp
