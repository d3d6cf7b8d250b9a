#pragma once

// The retry policy around one DDP solve: when the optimum found misses a target by more than
// options.retry_defect, solve again from other first iterates and keep the cheapest result.
// - From the path guess, a miss or a solve that did not converge is tried again from a steady
//   turn over options.retry_duration_s (the biarc can loop or outturn the vehicle on short legs
//   with large turns; its flight time is what misled the first attempt, e.g. the lower duration
//   bound for a short leg with a large turn).
// - A miss that remains (a local optimum that turns the short way where the target needs a loop,
//   e.g. a waypoint behind the vehicle) is tried from steady turns looping once left and once
//   right on the segments that missed.
// The effect on random missions is measured in docs/performance.md
// (SolverTest.DefaultStartBeatsTheSteadyTurnOnRandomMissions checks it).

#include <chrono>
#include <utility>
#include <vector>

#include "core/ddp/solver_impl.h"
#include "core/initial_guess.h"
#include "core/result.h"
#include "core/solver.h"
#include "core/vehicle_model.h"

namespace mspddp {

template <VehicleModel Model>
class MultiStart {
 public:
  // Solves a valid problem (Solver checks it), retrying as above within options.max_plan_iterations
  // for all attempts together; the result counts every attempt's iterations and time.
  void Solve(const Problem<Model>& problem, const SolveOptions& options, Result<Model>* result);

 private:
  void Attempt(const Problem<Model>& problem, const SolveOptions& options, const GuessSpec& spec,
               Result<Model>* result);
  bool Retry(const Problem<Model>& problem, const SolveOptions& options, const GuessSpec& spec,
             int* total_iterations, Result<Model>* result);

  ddp::DdpSolver<Model> ddp_;
  ddp::AttemptClock clock_;
  InitialIterate<Model> initial_;
  std::vector<int> loops_;  // per segment, for the looping retries
  std::vector<int> missed_;
  std::vector<int> retry_missed_, kept_missed_;  // Retry's comparison
  Result<Model> retry_result_;
};

// The segments whose end misses its target by more than `retry_defect` in a component the
// problem weights (not a free heading, nor a position left to an end cost).
template <class Model>
void MissedSegments(const Problem<Model>& problem, const Result<Model>& result, double retry_defect,
                    std::vector<int>* missed) {
  missed->clear();
  for (int j = 0; j < static_cast<int>(result.segments.size()); ++j) {
    const auto weighted = (problem.segments[j].endpoint_weight.array() > 0.0)
                              .select(result.segments[j].end_defect.array(), 0.0);
    if (weighted.abs().maxCoeff() > retry_defect) missed->push_back(j);
  }
}

template <VehicleModel Model>
void MultiStart<Model>::Attempt(const Problem<Model>& problem, const SolveOptions& options,
                                const GuessSpec& spec, Result<Model>* result) {
  MakeInitialIterate(problem, spec, &initial_);
  ddp_.Solve(problem, options, initial_, clock_, result);
}

// One more attempt from `spec`, kept in *result when it is better (or stopped: a cancel or
// deadline ends the attempts). True when it was kept.
template <VehicleModel Model>
bool MultiStart<Model>::Retry(const Problem<Model>& problem, const SolveOptions& options,
                              const GuessSpec& spec, int* total_iterations, Result<Model>* result) {
  const SolveOptions rest = WithIterationsLeft(options, *total_iterations);
  if (rest.max_iterations <= 0) return false;  // the plan's budget is spent
  clock_.iteration_offset = *total_iterations;
  Attempt(problem, rest, spec, &retry_result_);
  *total_iterations += retry_result_.iterations;
  // Meeting more targets comes first, then the cost: a penalty weak against the rest of the cost
  // (a time weight, a hard target's first penalty) can make a miss the cheaper plan.
  MissedSegments(problem, retry_result_, options.retry_defect, &retry_missed_);
  MissedSegments(problem, *result, options.retry_defect, &kept_missed_);
  const bool fewer_missed = retry_missed_.size() < kept_missed_.size();
  const bool as_many_missed = retry_missed_.size() == kept_missed_.size();
  const bool better = retry_result_.status != SolveStatus::kFailed &&
                      (fewer_missed || (as_many_missed && retry_result_.cost < result->cost) ||
                       result->status == SolveStatus::kFailed);
  if (!better && retry_result_.status != SolveStatus::kStopped) return false;
  std::swap(*result, retry_result_);
  return true;
}

template <VehicleModel Model>
void MultiStart<Model>::Solve(const Problem<Model>& problem, const SolveOptions& options,
                              Result<Model>* result) {
  clock_ = ddp::AttemptClock{std::chrono::steady_clock::now(), 0};
  GuessSpec spec{problem.initial_guess, {}, std::nullopt};
  Attempt(problem, WithIterationsLeft(options, 0), spec, result);
  if (!(options.retry_defect > 0.0) || problem.initial_guess == InitialGuess::kZero ||
      !problem.initial_controls.empty() || result->status == SolveStatus::kStopped) {
    return;
  }
  int total_iterations = result->iterations;
  const bool converged = result->status == SolveStatus::kConverged;
  MissedSegments(problem, *result, options.retry_defect, &missed_);
  spec.guess = InitialGuess::kSteadyTurn;
  const bool path_first = problem.initial_guess == InitialGuess::kPath ||
                          problem.initial_guess == InitialGuess::kShortestPath;
  if (path_first && (!converged || !missed_.empty())) {
    spec.duration_s = options.retry_duration_s;  // and for the looping retries after it
    Retry(problem, options, spec, &total_iterations, result);
  }
  if (result->status == SolveStatus::kConverged) {
    MissedSegments(problem, *result, options.retry_defect, &missed_);
  } else {
    missed_.clear();
  }
  const int segments = static_cast<int>(problem.segments.size());
  for (int turn : {1, -1}) {
    if (missed_.empty() || result->status == SolveStatus::kStopped) break;
    loops_.assign(segments, 0);
    for (int j : missed_) loops_[j] = turn;
    spec.loops = loops_;
    Retry(problem, options, spec, &total_iterations, result);
  }
  result->iterations = total_iterations;
  result->solve_time_ms = clock_.ElapsedMs();
  RestateIterationLimit(options, result);
}

}  // namespace mspddp
