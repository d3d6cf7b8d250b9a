#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace mspddp {

// How the state at the start of each segment after the first (its shooting state) is treated.
enum class ShootingMode {
  // The paper's formulation: segment j+1 starts exactly at waypoint j's pose; the mismatch between
  // segment j's end and that pose is penalised (the defect of Table 4). Segments are decoupled.
  kPinnedAtWaypoints,
  // Shooting states are decision variables joined to the previous segment's end by defects (gaps)
  // that the solver closes; the waypoint penalty acts on the segment end. The flown path is
  // continuous once converged.
  kContinuous,
};

// The controls the first iterate is rolled out with (when Problem::initial_controls is empty).
enum class InitialGuess {
  // Each segment follows the model's guess of its path (PathGuessOf in core/model_hooks.h; for
  // PlanarUav the biarc that meets the target's position and heading, core/biarc.h), flown in
  // its initial duration.
  kPath,
  // Each segment turns steadily by its heading change (the shorter way) over its initial
  // duration: starts the solver in the basin of the optimum without loops.
  kSteadyTurn,
  kZero,  // the paper's initial guess
};

// One trajectory segment: flown in `steps` forward-Euler steps of duration_s / steps each.
template <class Model>
struct Segment {
  using State = typename Model::State;
  int steps = 180;
  State target = State::Zero();  // pose at the segment's end: its waypoint, or the goal
  State endpoint_weight = State::Constant(20.0);  // diagonal of W in 1/2 e^T W e
  // lambda in a further lambda^T e: the multiplier of an augmented Lagrangian that makes the
  // target a hard constraint (core/hard_targets.h); zero in the paper's formulation.
  State endpoint_multiplier = State::Zero();
  double initial_duration_s = 18.0;
  double min_duration_s = 5.0;
  double max_duration_s = 38.0;
  bool duration_free = true;  // MSPDDP optimises it; MSDDP keeps initial_duration_s
};

template <class Model>
struct Problem {
  using State = typename Model::State;
  using Control = typename Model::Control;

  Model model;
  State start = State::Zero();
  std::vector<Segment<Model>> segments;
  Control control_weight = Control::Ones();  // diagonal of R in 1/2 u^T R u dt
  State state_weight = State::Zero();        // diagonal of Q_s in 1/2 e^T Q_s e dt, e vs target
  Control control_min = Control::Constant(-1e300);
  Control control_max = Control::Constant(1e300);
  ShootingMode shooting = ShootingMode::kPinnedAtWaypoints;
  InitialGuess initial_guess = InitialGuess::kPath;
  // Initial controls, one per step over all segments; empty means initial_guess decides.
  std::vector<Control> initial_controls;

  int TotalSteps() const {
    int total = 0;
    for (const auto& segment : segments) total += segment.steps;
    return total;
  }
};

// The state segment j's first iterate starts from: the start for the first segment, the previous
// segment's target for the others (in the pinned mode, always).
template <class Model>
typename Model::State SegmentStart(const Problem<Model>& problem, int j) {
  return j == 0 ? problem.start : problem.segments[j - 1].target;
}

// Checks the problem's numbers; the message names the offending field.
template <class Model>
absl::Status ValidateProblem(const Problem<Model>& problem) {
  const auto finite = [](const auto& v) { return v.allFinite(); };
  if (problem.segments.empty()) return absl::InvalidArgumentError("segments: at least one needed");
  if (!finite(problem.start)) return absl::InvalidArgumentError("start: not finite");
  if (!finite(problem.control_weight) || (problem.control_weight.array() <= 0.0).any()) {
    return absl::InvalidArgumentError("control_weight: must be finite and positive");
  }
  if (!finite(problem.state_weight) || (problem.state_weight.array() < 0.0).any()) {
    return absl::InvalidArgumentError("state_weight: must be finite and non-negative");
  }
  if (problem.control_min.hasNaN() || problem.control_max.hasNaN() ||
      (problem.control_min.array() > problem.control_max.array()).any()) {
    return absl::InvalidArgumentError("control_min/control_max: need control_min <= control_max");
  }
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    const Segment<Model>& segment = problem.segments[j];
    const std::string field = absl::StrCat("segments[", j, "].");
    if (segment.steps < 1) return absl::InvalidArgumentError(field + "steps: must be >= 1");
    if (!finite(segment.target)) return absl::InvalidArgumentError(field + "target: not finite");
    if (!finite(segment.endpoint_weight) || (segment.endpoint_weight.array() < 0.0).any()) {
      return absl::InvalidArgumentError(field + "endpoint_weight: must be finite and >= 0");
    }
    if (!std::isfinite(segment.min_duration_s) || !(segment.min_duration_s > 0.0)) {
      return absl::InvalidArgumentError(field + "min_duration_s: must be finite and positive");
    }
    if (!std::isfinite(segment.max_duration_s) || segment.max_duration_s < segment.min_duration_s) {
      return absl::InvalidArgumentError(field + "max_duration_s: must be >= min_duration_s");
    }
    if (!(segment.initial_duration_s >= segment.min_duration_s &&
          segment.initial_duration_s <= segment.max_duration_s)) {
      return absl::InvalidArgumentError(field + "initial_duration_s: must lie within the bounds");
    }
  }
  if (!problem.initial_controls.empty() &&
      static_cast<int>(problem.initial_controls.size()) != problem.TotalSteps()) {
    return absl::InvalidArgumentError("initial_controls: need one per step, or none");
  }
  return absl::OkStatus();
}

}  // namespace mspddp
