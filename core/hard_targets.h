#pragma once

// Hard waypoints: targets that segment ends must reach exactly (defect 0) instead of the paper's
// penalised mismatch, by an augmented Lagrangian around the MSPDDP solver: each outer iteration is
// an ordinary solve with lambda^T e + rho/2 |e|^2 on the segment's end mismatch e (the segment's
// endpoint_multiplier and endpoint_weight), warm-started from the previous one; then
// lambda += rho e, and rho grows while e does not shrink fast enough.

#include <algorithm>
#include <vector>

#include "absl/status/status.h"
#include "core/solver.h"

namespace mspddp {

struct HardTargetOptions {
  double tolerance = 1e-6;        // on every hard segment's end mismatch (infinity norm)
  double initial_penalty = 20.0;  // rho, the paper's endpoint weight
  double penalty_factor = 10.0;   // rho grows when the mismatch does not shrink enough
  double max_penalty = 1e8;
  int max_outer_iterations = 20;
};

// Solves `problem` with the ends of the segments flagged in `hard` (one flag per segment) as
// equality constraints. The result's cost is the original problem's cost with those mismatches
// at zero weight, its defects are measured against the original targets, and its iterations
// count every inner iteration (and its solve time every inner solve). The status is the last inner
// solve's, or kFailed when the mismatch tolerance is not reached.
template <class Model>
absl::Status SolveWithHardTargets(Solver<Model>* solver, const Problem<Model>& problem,
                                  const std::vector<bool>& hard, const SolveOptions& options,
                                  const HardTargetOptions& al, Result<Model>* result) {
  using State = typename Model::State;
  const int segments = static_cast<int>(problem.segments.size());
  if (static_cast<int>(hard.size()) != segments) {
    return absl::InvalidArgumentError("hard: need one flag per segment");
  }
  Problem<Model> working = problem;
  int iterations = 0;
  double solve_ms = 0.0;  // of the inner solves so far
  // Progress keeps counting up across the outer iterations, in iterations and in time.
  SolveOptions inner = options;
  if (options.on_iteration) {
    inner.on_iteration = [&](const IterationInfo& info) {
      IterationInfo shifted = info;
      shifted.iteration += iterations;
      shifted.elapsed_ms += solve_ms;
      options.on_iteration(shifted);
    };
  }
  std::vector<State> multipliers(segments, State::Zero());
  double penalty = al.initial_penalty;
  double previous_mismatch = std::numeric_limits<double>::infinity();
  std::vector<double> start_s;  // each segment's initial duration in the first inner solve
  for (int outer = 0; outer < al.max_outer_iterations; ++outer) {
    for (int j = 0; j < segments; ++j) {
      if (!hard[j]) continue;
      working.segments[j].endpoint_weight.setConstant(penalty);
      working.segments[j].endpoint_multiplier = multipliers[j];
    }
    if (absl::Status status = solver->Solve(working, inner, result); !status.ok()) return status;
    // The first inner solve's start is the plan's; later ones start where the last one ended.
    if (outer == 0) {
      for (const auto& segment : result->segments) start_s.push_back(segment.initial_duration_s);
    }
    for (int j = 0; j < segments; ++j) result->segments[j].initial_duration_s = start_s[j];
    iterations += result->iterations;
    solve_ms += result->solve_time_ms;
    result->solve_time_ms = solve_ms;  // all the inner solves', not the last one's
    double mismatch = 0.0;
    for (int j = 0; j < segments; ++j) {
      if (!hard[j]) continue;
      // The constraint's terms are no part of the original cost.
      const State& e = result->segments[j].end_defect;
      result->cost -= 0.5 * penalty * e.squaredNorm() + multipliers[j].dot(e);
      multipliers[j] += penalty * e;
      mismatch = std::max(mismatch, e.template lpNorm<Eigen::Infinity>());
    }
    result->iterations = iterations;
    if (result->status == SolveStatus::kStopped || result->status == SolveStatus::kFailed) break;
    if (mismatch < al.tolerance) return absl::OkStatus();
    if (mismatch > 0.25 * previous_mismatch)
      penalty = std::min(penalty * al.penalty_factor, al.max_penalty);
    previous_mismatch = mismatch;
    // Warm start: the next outer iteration begins where this one ended.
    working.initial_controls.assign(result->controls.begin(),
                                    result->controls.begin() + problem.TotalSteps());
    for (int j = 0; j < segments; ++j) {
      working.segments[j].initial_duration_s = result->segments[j].duration_s;
    }
  }
  if (result->status != SolveStatus::kStopped) {
    result->status = SolveStatus::kFailed;
    result->message = "hard waypoints: the mismatch did not reach the tolerance";
  }
  return absl::OkStatus();
}

}  // namespace mspddp
