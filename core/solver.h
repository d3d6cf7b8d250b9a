#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/dubins_airplane.h"
#include "core/planar_uav.h"
#include "core/problem.h"
#include "core/result.h"
#include "core/vehicle_model.h"

namespace mspddp {

class ParallelHelp;  // core/parallel_help.h

// What the solver reports after every accepted iteration.
struct IterationInfo {
  int iteration = 0;
  double cost = 0.0;
  double merit = 0.0;
  double max_defect = 0.0;
  std::span<const double> durations_s;  // valid only during the callback
  double step_size = 0.0;
  double regularization = 0.0;
  double elapsed_ms = 0.0;
};

// What the backward pass takes of the dynamics' curvature.
enum class DynamicsCurvature {
  // Full DDP in the pinned mode; Gauss-Newton in the continuous mode, where all segments form one
  // coupled block: an indefinite step anywhere fails the whole full-DDP pass, and the fallback's
  // raised regularisation then stalls it (a 10-waypoint zigzag reaches the iteration limit with
  // full DDP and converges with Gauss-Newton; docs/performance.md).
  kAuto,
  kSecondOrder,  // full DDP: eq. 15 plus the dynamics' Hessians contracted with the value gradient
  kGaussNewton,  // iLQR: eq. 15 as the paper prints it
};

// Defaults are the paper's Table 1.
struct SolveOptions {
  int max_iterations = 200;  // of one solve
  // Of the whole plan: every attempt, retry and augmented-Lagrangian or zone round together (each
  // solve also at most max_iterations). The server sets both to a request's max_iterations.
  int max_plan_iterations = 5000;
  double tolerance = 1e-5;                // stopping threshold on the step and the defects
  double merit_weight = 10.0;             // mu in eq. 18, on the l1 norm of the shooting gaps
  double state_regularization = 1e-5;     // rho_mu in eq. 17, the initial value
  double duration_regularization = 1e-5;  // rho_nu in eq. 17
  double min_regularization = 1e-9;
  double max_regularization = 1e9;
  double regularization_factor = 10.0;  // raised on a failed factorisation or a rejected step
  // Step size shrink per rejected trial. Table 1's damping coefficient is 0.9; 0.5 reaches the
  // same optima in fewer iterations on the paper's scenarios, so it is the default.
  double line_search_factor = 0.5;
  int max_line_search_trials = 10;  // then the regularisation is raised instead
  // A step is accepted when the merit decreases (eq. 19) by at least this fraction of the
  // decrease the backward pass predicts (Armijo). 0 is the paper's bare condition; 0.1 avoids
  // long steps into poor local optima (fewer iterations on the 100-waypoint zigzag).
  double sufficient_decrease = 0.1;
  // The regularisation is lowered only after a step at least this long (crocoddyl's rule), so
  // that it does not oscillate between a rejected and an accepted iteration.
  double regularization_decrease_min_step = 0.5;
  DynamicsCurvature curvature = DynamicsCurvature::kAuto;
  bool gauss_newton_fallback = true;  // on an indefinite full-DDP pass, step Gauss-Newton
  // A converged plan missing a target by more than this (m or rad) is solved again from guesses
  // that loop once left and once right on the segments that missed; the cheapest is kept.
  // 0 disables the retries.
  double retry_defect = 0.5;
  // The steady-turn retries after a path guess (InitialGuess::kPath) start each free segment's
  // duration here, within its bounds: the paper's 18 s.
  double retry_duration_s = 18.0;
  // Called after every accepted iteration; keep it cheap, it runs on the solver's thread.
  std::function<void(const IterationInfo&)> on_iteration;
  // Checked every iteration: a set flag or a passed deadline stops the solve (status kStopped).
  const std::atomic<bool>* cancel = nullptr;
  std::optional<std::chrono::steady_clock::time_point> deadline;
  // Segment-parallel solve (pinned mode, no zones): each iteration offers half of the active
  // segments to this helper's other thread, when the active segments have at least
  // parallel_min_steps steps between them (below that the hand-off costs more than it saves).
  // Null: one thread. The answer is the same bit for bit either way.
  ParallelHelp* parallel_help = nullptr;
  int parallel_min_steps = 8000;
};

// The options for a further solve within a plan that has used `used` iterations: what is left of
// the plan's budget (at most 0: none is left, do not solve), each solve at most max_iterations.
inline SolveOptions WithIterationsLeft(const SolveOptions& options, int used) {
  SolveOptions rest = options;
  rest.max_plan_iterations = options.max_plan_iterations - used;
  rest.max_iterations = std::min(options.max_iterations, rest.max_plan_iterations);
  return rest;
}

// The options for one solve of a plan made of several (alternative starts, augmented-Lagrangian
// rounds, zone rounds) after `*iterations` of its iterations and `*solve_ms` of its time: what is
// left of the plan's budget (WithIterationsLeft), and progress that keeps counting up across the
// solves (the counts are read at each report, so they must outlive the solve).
inline SolveOptions NextSolveOptions(const SolveOptions& plan, const int* iterations,
                                     const double* solve_ms) {
  SolveOptions next = WithIterationsLeft(plan, *iterations);
  if (plan.on_iteration) {
    next.on_iteration = [report = plan.on_iteration, iterations,
                         solve_ms](const IterationInfo& info) {
      IterationInfo shifted = info;
      shifted.iteration += *iterations;
      shifted.elapsed_ms += *solve_ms;
      report(shifted);
    };
  }
  return next;
}

// The message of a plan that has used up its budget.
inline std::string IterationLimitMessage(const SolveOptions& options) {
  return absl::StrCat("iteration limit ", options.max_plan_iterations, " reached");
}

// A result that has used up the plan's budget within a part of the plan (a solve given the rest)
// says the plan's limit instead of the part's; the rest of its message is kept.
template <class Model>
void RestateIterationLimit(const SolveOptions& options, Result<Model>* result) {
  if (result->status != SolveStatus::kMaxIterations ||
      result->iterations < options.max_plan_iterations) {
    return;
  }
  const size_t detail = result->message.find("; ");
  result->message = detail == std::string::npos
                        ? IterationLimitMessage(options)
                        : IterationLimitMessage(options) + result->message.substr(detail);
}

template <VehicleModel Model>
class MultiStart;

// An MSPDDP solver instance: checks the problem, then solves it with the retries of
// core/multi_start.h. It owns a workspace sized on first use and reused, so that solving many
// problems on one instance allocates nothing once the largest size has been seen. Not
// thread-safe: give each thread its own instance.
template <VehicleModel Model>
class Solver {
 public:
  Solver();
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;

  // InvalidArgument when the problem is malformed; otherwise fills `result` (reusing its storage),
  // whatever the outcome of the solve (see Result::status).
  absl::Status Solve(const Problem<Model>& problem, const SolveOptions& options,
                     Result<Model>* result);
  absl::StatusOr<Result<Model>> Solve(const Problem<Model>& problem, const SolveOptions& options);

 private:
  std::unique_ptr<MultiStart<Model>> impl_;
};

extern template class Solver<PlanarUav>;
extern template class Solver<DubinsAirplane>;

}  // namespace mspddp
