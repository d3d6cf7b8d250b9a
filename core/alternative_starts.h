#pragma once

// Other local optima for targets behind the vehicle. A segment whose target lies behind its start
// can turn either way round, tightly or wide (a wide turn at the longest duration flies gentler
// controls), and each is a local optimum: neither DDP nor Ipopt changes from one to another. When
// a plan under end constraints meets its targets and one of them is behind, it is solved again
// from steady turns that are wide or go the other way round; each segment is then taken from
// whichever solve flew it cheapest without missing its target by more (with the targets met the
// segments barely couple), the mix is solved once more, and the result kept is the cheapest of
// all that meets as many targets. Measured against Ipopt in tests/peer/hard_missions_test.cc.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/status/status.h"
#include "core/angles.h"
#include "core/augmented_lagrangian.h"
#include "core/initial_guess.h"
#include "core/multi_start.h"
#include "core/problem.h"
#include "core/result.h"
#include "core/solver.h"

namespace mspddp {

// True when segment j's target lies behind its start: more than 90 deg off the start heading.
template <class Model>
bool TargetBehind(const Problem<Model>& problem, int j) {
  const typename Model::State from = SegmentStart(problem, j);
  const typename Model::State& to = problem.segments[j].target;
  return (to[0] - from[0]) * std::cos(from[2]) + (to[1] - from[1]) * std::sin(from[2]) < 0.0;
}

namespace internal {

// The largest end defect of segment j in the components the problem weights or the constraints
// make hard.
template <class Model>
double SegmentMiss(const Problem<Model>& problem, const EndConstraints<Model>& constraints,
                   const Result<Model>& result, int j) {
  using State = typename Model::State;
  const State hard = constraints.equal.empty() ? State::Zero().eval() : constraints.equal[j];
  const auto counted = problem.segments[j].endpoint_weight.array() > 0.0 || hard.array() > 0.0;
  return counted.select(result.segments[j].end_defect.array().abs(), 0.0).maxCoeff();
}

// `problem` starting from `result`'s plan segment by segment, each from the result `pick` names.
template <class Model>
void MixFirstIterate(const Problem<Model>& problem, const std::vector<const Result<Model>*>& pick,
                     Problem<Model>* mixed) {
  const int segments = static_cast<int>(problem.segments.size());
  *mixed = problem;
  mixed->initial_controls.resize(problem.TotalSteps());
  mixed->initial_starts.resize(segments);
  for (int j = 0, point = 0; j < segments; point += problem.segments[j++].steps) {
    const Result<Model>& from = *pick[j];
    std::copy_n(from.controls.begin() + point, problem.segments[j].steps,
                mixed->initial_controls.begin() + point);
    mixed->initial_starts[j] = from.states[point];
    mixed->segments[j].initial_duration_s = from.segments[j].duration_s;
  }
}

}  // namespace internal

// SolveWithEndConstraints, then the alternatives above where a target is behind. The result counts
// every solve's iterations and time; progress counts up across them.
template <VehicleModel Model>
absl::Status SolveWithAlternativeStarts(Solver<Model>* solver, const Problem<Model>& problem,
                                        const EndConstraints<Model>& constraints,
                                        const SolveOptions& options,
                                        const AugmentedLagrangianOptions& al,
                                        Result<Model>* result) {
  if (absl::Status status =
          SolveWithEndConstraints(solver, problem, constraints, options, al, result);
      !status.ok()) {
    return status;
  }
  const int segments = static_cast<int>(problem.segments.size());
  if (!(options.retry_defect > 0.0) || !problem.initial_controls.empty() ||
      problem.initial_guess == InitialGuess::kZero || result->status != SolveStatus::kConverged) {
    return absl::OkStatus();
  }
  std::vector<int> other_way(segments, 0);
  bool any_behind = false;
  for (int j = 0; j < segments; ++j) {
    if (!TargetBehind(problem, j)) continue;
    any_behind = true;
    const double turn_rad = WrapAngle(problem.segments[j].target[2] - SegmentStart(problem, j)[2]);
    other_way[j] = turn_rad > 0.0 ? -1 : 1;
  }
  if (!any_behind) return absl::OkStatus();

  int iterations = result->iterations;
  double solve_ms = result->solve_time_ms;
  const double longest_s = std::numeric_limits<double>::infinity();  // clamped to each bound
  // The wide turn (what Ipopt finds from a straight line: the longest duration at the gentlest
  // controls), and the other way round at that duration.
  const std::array<GuessSpec, 2> specs = {
      GuessSpec{InitialGuess::kShortestPath, {}, longest_s, true},
      GuessSpec{InitialGuess::kSteadyTurn, other_way, longest_s}};
  std::array<Result<Model>, specs.size()> alternatives;
  std::vector<const Result<Model>*> pick(segments, result);
  bool mixed = false;
  Problem<Model> start = problem;
  InitialIterate<Model> first;
  // Each solve gets what is left of the plan's iteration budget; none is tried once it is spent.
  const auto solve_from = [&](const Problem<Model>& from, Result<Model>* out) -> absl::Status {
    const SolveOptions inner = NextSolveOptions(options, &iterations, &solve_ms);
    if (inner.max_iterations <= 0) {
      out->status = SolveStatus::kMaxIterations;
      return absl::OkStatus();
    }
    absl::Status status = SolveWithEndConstraints(solver, from, constraints, inner, al, out);
    iterations += out->iterations;
    solve_ms += out->solve_time_ms;
    return status;
  };
  for (size_t a = 0; a < specs.size(); ++a) {
    MakeInitialIterate(problem, specs[a], &first);
    start.initial_controls = first.controls;
    for (int j = 0; j < segments; ++j) start.segments[j].initial_duration_s = first.durations_s[j];
    Result<Model>& alternative = alternatives[a];
    if (absl::Status status = solve_from(start, &alternative); !status.ok()) return status;
    if (alternative.status == SolveStatus::kStopped) break;
    if (alternative.status != SolveStatus::kConverged) continue;
    for (int j = 0; j < segments; ++j) {
      const bool no_worse_miss =
          internal::SegmentMiss(problem, constraints, alternative, j) <=
          internal::SegmentMiss(problem, constraints, *pick[j], j) + al.tolerance;
      if (no_worse_miss && alternative.segments[j].cost < pick[j]->segments[j].cost) {
        pick[j] = &alternative;
        mixed = true;
      }
    }
  }
  Result<Model>* best = result;
  for (Result<Model>& alternative : alternatives) {
    if (alternative.status == SolveStatus::kConverged &&
        alternative.max_defect <= best->max_defect + al.tolerance &&
        alternative.cost < best->cost) {
      best = &alternative;
    }
  }
  Result<Model> mix;
  if (mixed) {
    internal::MixFirstIterate(problem, pick, &start);
    if (absl::Status status = solve_from(start, &mix); !status.ok()) return status;
    if (mix.status == SolveStatus::kConverged &&
        mix.max_defect <= best->max_defect + al.tolerance && mix.cost < best->cost) {
      best = &mix;
    }
  }
  if (best != result) {
    // The first iterate reported is the plan's own (where the first solve started).
    for (int j = 0; j < segments; ++j) {
      best->segments[j].initial_duration_s = result->segments[j].initial_duration_s;
    }
    std::swap(*result, *best);
  }
  result->iterations = iterations;
  result->solve_time_ms = solve_ms;
  return absl::OkStatus();
}

}  // namespace mspddp
