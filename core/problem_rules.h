#pragma once

// The rules a solver Problem must keep, for any model: the solver (ValidateProblem) and the Ipopt
// peer ask here, so that they refuse the same problems and name every bad field.

#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/field_violation.h"
#include "core/limits.h"
#include "core/problem.h"
#include "core/solver.h"

namespace mspddp {
namespace internal {

// Segment j's rules; its fields are named "segments[j].<field>".
template <class Model>
void CheckSegment(const Segment<Model>& segment, int j, Checker* c) {
  c->Scope("segments", j);
  if (segment.steps < 1) c->Add("steps", absl::StrCat("must be >= 1, got ", segment.steps));
  c->AllFinite("target", segment.target);
  c->AllNonNegative("endpoint_weight", segment.endpoint_weight);
  const bool min_ok = c->Positive("min_duration_s", segment.min_duration_s,
                                  std::numeric_limits<double>::infinity(), 0, "s");
  bool max_ok = c->Finite("max_duration_s", segment.max_duration_s);
  if (min_ok && max_ok && segment.max_duration_s < segment.min_duration_s) {
    c->Add("max_duration_s",
           absl::StrCat("must be >= ", c->ScopePath(), ".min_duration_s (", segment.min_duration_s,
                        " s), got ", segment.max_duration_s));
    max_ok = false;
  }
  // A fixed duration (MSDDP) too: the solver clamps every duration to its bounds.
  if (min_ok && max_ok &&
      !(segment.initial_duration_s >= segment.min_duration_s &&
        segment.initial_duration_s <= segment.max_duration_s)) {
    const std::string path = c->ScopePath();
    c->Add("initial_duration_s",
           absl::StrCat("must lie in [", path, ".min_duration_s, ", path, ".max_duration_s] = [",
                        segment.min_duration_s, ", ", segment.max_duration_s, "] s, got ",
                        segment.initial_duration_s));
  }
  c->Scope("", 0);
}

}  // namespace internal

// Every rule `problem` breaks: the model's speed (for a model that has one), the weights, the
// control limits, each segment's steps, target and durations, and the initial controls' count.
template <class Model>
std::vector<FieldViolation> ProblemViolations(const Problem<Model>& problem) {
  std::vector<FieldViolation> violations;
  Checker c(&violations);
  if constexpr (requires { problem.model.speed_m_s; }) {
    // The mission's bounds on the speed: the turn rate a_y / V overflows below, the cost above.
    c.Positive("model.speed_m_s", problem.model.speed_m_s, kMaxSpeed_m_s, kMinSpeed_m_s, "m/s");
  }
  c.AllFinite("start", problem.start);
  if (!(problem.control_weight.allFinite() && (problem.control_weight.array() > 0.0).all())) {
    c.Add("control_weight",
          absl::StrCat("must be finite and > 0, got ", problem.control_weight[0]));
  }
  c.AllNonNegative("state_weight", problem.state_weight);
  c.NonNegative("time_weight", problem.time_weight, kMaxWeight);
  if (problem.control_min.hasNaN() || problem.control_max.hasNaN() ||
      (problem.control_min.array() > problem.control_max.array()).any()) {
    c.Add("control_min", absl::StrCat("must not exceed control_max, got ", problem.control_min[0],
                                      " > ", problem.control_max[0]));
  }
  if (problem.segments.empty()) c.Add("segments", "is empty: at least one segment is needed");
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    internal::CheckSegment(problem.segments[j], static_cast<int>(j), &c);
  }
  if (!problem.initial_controls.empty() &&
      static_cast<int>(problem.initial_controls.size()) != problem.TotalSteps()) {
    c.Add("initial_controls",
          absl::StrCat("has ", problem.initial_controls.size(),
                       " entries, expected 0 or one per step (", problem.TotalSteps(), ")"));
  }
  if (!problem.initial_starts.empty() && problem.initial_starts.size() != problem.segments.size()) {
    c.Add("initial_starts",
          absl::StrCat("has ", problem.initial_starts.size(),
                       " entries, expected 0 or one per segment (", problem.segments.size(), ")"));
  }
  for (size_t j = 0; j < problem.initial_starts.size(); ++j) {
    if (!problem.initial_starts[j].allFinite()) {
      c.AllFinite(absl::StrCat("initial_starts[", j, "]"), problem.initial_starts[j]);
    }
  }
  return violations;
}

// Every rule the solver's options break (each named by itself).
inline std::vector<FieldViolation> OptionsViolations(const SolveOptions& options) {
  std::vector<FieldViolation> violations;
  Checker c(&violations);
  if (options.max_iterations < 0) {
    c.Add("max_iterations", absl::StrCat("must be >= 0, got ", options.max_iterations));
  }
  if (options.max_plan_iterations < 0) {
    c.Add("max_plan_iterations", absl::StrCat("must be >= 0, got ", options.max_plan_iterations));
  }
  c.Positive("tolerance", options.tolerance);
  c.NonNegative("merit_weight", options.merit_weight);
  if (!(options.line_search_factor > 0.0 && options.line_search_factor < 1.0)) {
    c.Add("line_search_factor",
          absl::StrCat("must lie in (0, 1), got ", options.line_search_factor));
  }
  c.Positive("retry_duration_s", options.retry_duration_s, kMaxSegmentDuration_s, 0, "s");
  return violations;
}

// InvalidArgument naming every bad field, for Solver::Solve.
template <class Model>
absl::Status ValidateProblem(const Problem<Model>& problem) {
  return ViolationsStatus("problem", ProblemViolations(problem));
}

}  // namespace mspddp
