#include "core/validation.h"

#include <cmath>
#include <limits>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace mspddp {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Appends violations; each check returns whether its value is valid, so that pairs are compared
// only between valid members.
class Checker {
 public:
  explicit Checker(std::vector<FieldViolation>* out) : out_(out) {}

  void Add(std::string field, std::string description) {
    out_->push_back({std::move(field), std::move(description)});
  }
  bool Finite(const std::string& field, double value) {
    if (std::isfinite(value)) return true;
    Add(field, absl::StrCat("must be a finite number, got ", value));
    return false;
  }
  // Finite, and within [-max_abs, max_abs].
  bool Bounded(const std::string& field, double value, double max_abs) {
    if (!Finite(field, value)) return false;
    if (std::abs(value) <= max_abs) return true;
    Add(field, absl::StrCat("must lie in [-", max_abs, ", ", max_abs, "], got ", value));
    return false;
  }
  // Finite, > 0 and within [min, max] (min = 0 leaves the interval open at 0).
  bool Positive(const std::string& field, double value, double max = kInfinity, double min = 0,
                absl::string_view unit = "") {
    if (!Finite(field, value)) return false;
    if (value > 0 && value >= min && value <= max) return true;
    const std::string suffix = unit.empty() ? "" : absl::StrCat(" ", unit);
    if (max == kInfinity) {
      Add(field, absl::StrCat("must be > ", min, suffix, ", got ", value));
    } else {
      Add(field, absl::StrCat("must lie in ", min > 0 ? "[" : "(", min, ", ", max, "]", suffix,
                              ", got ", value));
    }
    return false;
  }
  // Finite and within [0, max].
  bool NonNegative(const std::string& field, double value, double max = kInfinity) {
    if (!Finite(field, value)) return false;
    if (value >= 0 && value <= max) return true;
    Add(field, max == kInfinity ? absl::StrCat("must be >= 0, got ", value)
                                : absl::StrCat("must lie in [0, ", max, "], got ", value));
    return false;
  }
  template <class Vector>
  bool AllFinite(const std::string& field, const Vector& v) {
    if (v.allFinite()) return true;
    Add(field, absl::StrCat("must be finite, got (",
                            absl::StrJoin(v.data(), v.data() + v.size(), ", "), ")"));
    return false;
  }
  template <class Vector>
  bool AllNonNegative(const std::string& field, const Vector& v) {
    if (v.allFinite() && (v.array() >= 0.0).all()) return true;
    Add(field, absl::StrCat("must be finite and >= 0, got (",
                            absl::StrJoin(v.data(), v.data() + v.size(), ", "), ")"));
    return false;
  }

 private:
  std::vector<FieldViolation>* out_;
};

// Finite is not enough: see kMaxCoordinate_m.
void CheckPose(const std::string& path, const Pose2D& pose, Checker* c) {
  c->Bounded(path + ".x_m", pose.x_m, kMaxCoordinate_m);
  c->Bounded(path + ".y_m", pose.y_m, kMaxCoordinate_m);
  c->Bounded(path + ".heading_deg", pose.heading_deg, kMaxHeading_deg);
}

void CheckDurations(const Mission& m, Checker* c) {
  const std::optional<double> initial_s = InitialSegmentDuration(m);
  const bool initial_ok = !initial_s || c->Positive("initial_segment_duration_s", *initial_s,
                                                    kMaxSegmentDuration_s, 0, "s");
  const bool min_ok = c->Positive("min_segment_duration_s", m.min_segment_duration_s,
                                  kMaxSegmentDuration_s, 0, "s");
  const bool max_ok = c->Positive("max_segment_duration_s", m.max_segment_duration_s,
                                  kMaxSegmentDuration_s, 0, "s");
  if (!min_ok || !max_ok) return;
  if (m.min_segment_duration_s > m.max_segment_duration_s) {
    c->Add("min_segment_duration_s",
           absl::StrCat("must not exceed max_segment_duration_s (", m.max_segment_duration_s,
                        " s), got ", m.min_segment_duration_s));
    return;
  }
  if (initial_s && initial_ok &&
      (*initial_s < m.min_segment_duration_s || *initial_s > m.max_segment_duration_s)) {
    c->Add("initial_segment_duration_s",
           absl::StrCat("must lie in [min_segment_duration_s, max_segment_duration_s] = [",
                        m.min_segment_duration_s, ", ", m.max_segment_duration_s, "] s, got ",
                        *initial_s,
                        m.initial_segment_duration_s ? "" : " (MSDDP's fixed duration, unset)"));
  }
}

void CheckSegment(const Segment<PlanarUav>& segment, const std::string& path, Checker* c) {
  if (segment.steps < 1) c->Add(path + ".steps", absl::StrCat("must be >= 1, got ", segment.steps));
  c->AllFinite(path + ".target", segment.target);
  c->AllNonNegative(path + ".endpoint_weight", segment.endpoint_weight);
  const bool min_ok =
      c->Positive(path + ".min_duration_s", segment.min_duration_s, kInfinity, 0, "s");
  bool max_ok = c->Finite(path + ".max_duration_s", segment.max_duration_s);
  if (min_ok && max_ok && segment.max_duration_s < segment.min_duration_s) {
    c->Add(path + ".max_duration_s",
           absl::StrCat("must be >= ", path, ".min_duration_s (", segment.min_duration_s,
                        " s), got ", segment.max_duration_s));
    max_ok = false;
  }
  // A fixed duration (MSDDP) too: the solver clamps every duration to its bounds.
  if (min_ok && max_ok &&
      !(segment.initial_duration_s >= segment.min_duration_s &&
        segment.initial_duration_s <= segment.max_duration_s)) {
    c->Add(path + ".initial_duration_s",
           absl::StrCat("must lie in [", path, ".min_duration_s, ", path, ".max_duration_s] = [",
                        segment.min_duration_s, ", ", segment.max_duration_s, "] s, got ",
                        segment.initial_duration_s));
  }
}

}  // namespace

std::vector<FieldViolation> MissionViolations(const Mission& mission) {
  std::vector<FieldViolation> violations;
  Checker c(&violations);
  CheckPose("start", mission.start, &c);
  for (size_t i = 0; i < mission.waypoints.size(); ++i) {
    CheckPose(absl::StrCat("waypoints[", i, "]"), mission.waypoints[i], &c);
  }
  CheckPose("goal", mission.goal, &c);
  c.Positive("speed_m_s", mission.speed_m_s, kMaxSpeed_m_s, kMinSpeed_m_s, "m/s");
  c.Positive("max_lateral_accel_deg_s2", mission.max_lateral_accel_deg_s2, kMaxLateralAccel_deg_s2,
             0, "deg/s^2");
  if (mission.steps_per_segment < 1) {
    c.Add("steps_per_segment", absl::StrCat("must be >= 1, got ", mission.steps_per_segment));
  }
  CheckDurations(mission, &c);
  c.NonNegative("waypoint_weight", mission.waypoint_weight, kMaxWeight);
  c.Positive("control_weight", mission.control_weight, kMaxWeight, kMinControlWeight);
  return violations;
}

std::vector<FieldViolation> ProblemViolations(const Problem<PlanarUav>& problem) {
  std::vector<FieldViolation> violations;
  Checker c(&violations);
  // The mission's bounds on the speed: the turn rate a_y / V overflows below, the cost above.
  c.Positive("model.speed_m_s", problem.model.speed_m_s, kMaxSpeed_m_s, kMinSpeed_m_s, "m/s");
  c.AllFinite("start", problem.start);
  if (!(problem.control_weight.allFinite() && (problem.control_weight.array() > 0.0).all())) {
    c.Add("control_weight",
          absl::StrCat("must be finite and > 0, got ", problem.control_weight[0]));
  }
  c.AllNonNegative("state_weight", problem.state_weight);
  if (problem.control_min.hasNaN() || problem.control_max.hasNaN() ||
      (problem.control_min.array() > problem.control_max.array()).any()) {
    c.Add("control_min", absl::StrCat("must not exceed control_max, got ", problem.control_min[0],
                                      " > ", problem.control_max[0]));
  }
  if (problem.segments.empty()) c.Add("segments", "is empty: at least one segment is needed");
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    CheckSegment(problem.segments[j], absl::StrCat("segments[", j, "]"), &c);
  }
  if (!problem.initial_controls.empty() &&
      static_cast<int>(problem.initial_controls.size()) != problem.TotalSteps()) {
    c.Add("initial_controls",
          absl::StrCat("has ", problem.initial_controls.size(),
                       " entries, expected 0 or one per step (", problem.TotalSteps(), ")"));
  }
  return violations;
}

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
