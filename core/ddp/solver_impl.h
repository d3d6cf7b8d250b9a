#pragma once

// One MSPDDP solve (paper section 4) from a given first iterate: the iteration loop. Each
// iteration runs every active block's backward pass (core/ddp/backward_pass.h) and the line search
// of those that go on (core/ddp/line_search.h); the retries from other first iterates are
// core/multi_start.h's.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/ddp/backward_pass.h"
#include "core/ddp/blocks.h"
#include "core/ddp/forward_pass.h"
#include "core/ddp/line_search.h"
#include "core/ddp/merit.h"
#include "core/ddp/workspace.h"
#include "core/initial_guess.h"
#include "core/parallel_help.h"
#include "core/result.h"
#include "core/solver.h"
#include "core/vehicle_model.h"

namespace mspddp::ddp {

// Where an attempt sits in a whole solve: its progress continues the earlier attempts' count and
// clock.
struct AttemptClock {
  std::chrono::steady_clock::time_point started;
  int iteration_offset = 0;

  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
        .count();
  }
};

template <VehicleModel Model>
class DdpSolver {
 public:
  // Solves `problem` from `initial` until convergence, failure, a stop or the iteration limit;
  // fills `result` (reusing its storage). The problem and options are valid (Solver checks).
  void Solve(const Problem<Model>& problem, const SolveOptions& options,
             const InitialIterate<Model>& initial, const AttemptClock& clock,
             Result<Model>* result);

 private:
  bool BeginStep(const Problem<Model>& problem, const SolveOptions& options, Block* block);
  void StepBlocks(const Problem<Model>& problem, const SolveOptions& options, int first, int end,
                  int part);
  int ParallelSplit(const Problem<Model>& problem, const SolveOptions& options) const;
  std::optional<SolveStatus> Stopped(const SolveOptions& options, std::string* message) const;
  void FillResult(const Problem<Model>& problem, const InitialIterate<Model>& initial,
                  Result<Model>* result) const;

  Workspace<Model> ws_;
  std::vector<Block> blocks_;
  // The blocks in this iteration's line search and its verdict for each, per thread.
  std::vector<Block*> searching_[2];
  std::vector<char> accepted_[2];
  bool parallel_ = false;  // the problem may be split between threads
  Merit merit_;
};

// The size of the full step the backward pass proposes for a block: the stopping measure.
template <class Model>
double BlockStepNorm(const Problem<Model>& problem, const Block& block,
                     const Workspace<Model>& ws) {
  double norm = 0.0;
  for (int j = block.first; j < block.end; ++j) {
    const int su = ws.layout.control_offset[j];
    for (int k = 0; k < problem.segments[j].steps; ++k) {
      norm = std::max(norm, ws.k[su + k].template lpNorm<Eigen::Infinity>());
    }
    norm = std::max(norm, std::abs(ws.node_k_theta[j]));
    if (j > block.first) {
      norm = std::max(norm, ws.current.gaps[j].template lpNorm<Eigen::Infinity>());
    }
  }
  return norm;
}

// The first part of one iteration on a block: the backward pass (Gauss-Newton where full DDP is
// indefinite) and the stopping test. True when the block goes on to its line search.
template <VehicleModel Model>
bool DdpSolver<Model>::BeginStep(const Problem<Model>& problem, const SolveOptions& options,
                                 Block* block) {
  const bool second_order = options.curvature == DynamicsCurvature::kSecondOrder ||
                            (options.curvature == DynamicsCurvature::kAuto &&
                             problem.shooting == ShootingMode::kPinnedAtWaypoints);
  absl::StatusOr<ExpectedDecrease> expected = BackwardBlock(problem, *block, second_order, &ws_);
  if (!expected.ok() && second_order && options.gauss_newton_fallback) {
    // Far from a minimum the dynamics' curvature can make the full-DDP Hessian indefinite: take a
    // Gauss-Newton step now, and try full DDP again next time with more regularisation.
    RaiseRegularization(options, block);
    if (block->status == BlockStatus::kActive) {
      expected = BackwardBlock(problem, *block, /*second_order=*/false, &ws_);
    }
  }
  if (!expected.ok()) {
    if (RaiseRegularization(options, block)) return false;
    block->note = "regularisation limit reached: the Hessian is not positive definite";
    return false;
  }
  block->expected = *expected;
  RaiseWeight(problem, ws_.node_value, &merit_, &ws_.current);
  block->alpha = 1.0;
  if (BlockStepNorm(problem, *block, ws_) < options.tolerance) {
    // Within the tolerance of a minimiser: one last full (Newton) step, not counted as an
    // iteration, makes the answer accurate well past the tolerance where it lowers the merit.
    Block* self = block;
    RolloutBlocks(problem, &self, 1, &ws_);
    if (Acceptable(merit_, *block, ws_.current, ws_.trial, /*allow_equal=*/true)) {
      for (int j = block->first; j < block->end; ++j) {
        CopySegment(problem, ws_.layout, j, ws_.trial, &ws_.current);
      }
    }
    block->status = BlockStatus::kConverged;
    return false;
  }
  return true;
}

// One iteration's backward passes and line search on blocks [first, end), with the searching
// lists of `part` (0 or 1: the two threads of a split iteration).
template <VehicleModel Model>
void DdpSolver<Model>::StepBlocks(const Problem<Model>& problem, const SolveOptions& options,
                                  int first, int end, int part) {
  for (int b = first; b < end; ++b) {
    Block& block = blocks_[b];
    block.stepped = false;
    block.in_pass = block.status == BlockStatus::kActive;
    if (block.in_pass && BeginStep(problem, options, &block)) searching_[part].push_back(&block);
  }
  LineSearch(problem, options, merit_, static_cast<int>(blocks_.size()), &searching_[part],
             &accepted_[part], &ws_);
}

// Where this iteration's blocks split into two halves of about equal work (active steps), or 0
// when it is not split: no helper, or too little work for the hand-off to pay.
template <VehicleModel Model>
int DdpSolver<Model>::ParallelSplit(const Problem<Model>& problem,
                                    const SolveOptions& options) const {
  if (!parallel_) return 0;
  // Pinned: block b is segment b.
  const int blocks = static_cast<int>(blocks_.size());
  const auto active_steps = [&](int b) {
    return blocks_[b].status == BlockStatus::kActive ? problem.segments[b].steps : 0;
  };
  int total = 0;
  for (int b = 0; b < blocks; ++b) total += active_steps(b);
  if (total < options.parallel_min_steps) return 0;
  int steps = 0;
  for (int b = 0; b < blocks; ++b) {
    steps += active_steps(b);
    if (2 * steps >= total) return b + 1 < blocks ? b + 1 : 0;
  }
  return 0;
}

// A set cancel flag or a passed deadline.
template <VehicleModel Model>
std::optional<SolveStatus> DdpSolver<Model>::Stopped(const SolveOptions& options,
                                                     std::string* message) const {
  const bool cancelled =
      options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed);
  if (!cancelled && !(options.deadline && std::chrono::steady_clock::now() >= *options.deadline)) {
    return std::nullopt;
  }
  *message = options.cancel != nullptr && options.cancel->load() ? "cancelled" : "deadline passed";
  return SolveStatus::kStopped;
}

template <VehicleModel Model>
void DdpSolver<Model>::Solve(const Problem<Model>& problem, const SolveOptions& options,
                             const InitialIterate<Model>& initial, const AttemptClock& clock,
                             Result<Model>* result) {
  merit_ = Merit{options.merit_weight, options.sufficient_decrease};
  Resize(problem, &ws_);
  RollOutInitial(problem, initial, merit_, &ws_);
  InitBlocks(problem, options, &blocks_);
  for (const Block& block : blocks_) {
    if (block.status != BlockStatus::kConverged) continue;  // kept: no backward pass sets it
    for (int j = block.first; j < block.end; ++j) ws_.node_gradient[j] = 0.0;
  }
  for (int part = 0; part < 2; ++part) {
    searching_[part].reserve(blocks_.size());
    accepted_[part].reserve(blocks_.size());
  }
  // Zone terms keep scratch of their own, and the backward pass's path-cost buffers are shared.
  parallel_ =
      options.parallel_help != nullptr && problem.shooting == ShootingMode::kPinnedAtWaypoints &&
      std::none_of(problem.segments.begin(), problem.segments.end(), [](const Segment<Model>& s) {
        return s.path_cost != nullptr || s.end_cost != nullptr;
      });

  SolveStatus status = SolveStatus::kMaxIterations;
  std::string message;
  int iteration = 0;  // iterations in which some block took a step
  int passes = 0;     // including those in which none did, bounded as well
  if (!std::isfinite(ws_.current.merit)) {
    status = SolveStatus::kFailed;
    message = "the initial guess evaluates to a non-finite cost";
  }
  while (status == SolveStatus::kMaxIterations && iteration < options.max_iterations &&
         passes < 2 * options.max_iterations) {
    if (std::optional<SolveStatus> stopped = Stopped(options, &message)) {
      status = *stopped;
      break;
    }
    ++passes;
    const int blocks = static_cast<int>(blocks_.size());
    if (const int split = ParallelSplit(problem, options); split > 0) {
      // The blocks are independent: [split, end) on the helper's thread if it takes them.
      auto second = [&] { StepBlocks(problem, options, split, blocks, 1); };
      const bool offered = options.parallel_help->TryStart(second);
      StepBlocks(problem, options, 0, split, 0);
      if (!offered || !options.parallel_help->Join()) second();
    } else {
      StepBlocks(problem, options, 0, blocks, 0);
    }
    bool stepped = false, active = false;
    double smallest_step = 1.0, largest_regularization = 0.0;
    for (const Block& block : blocks_) {
      if (!block.in_pass) continue;
      if (block.stepped) {
        stepped = true;
        smallest_step = std::min(smallest_step, block.alpha);
      }
      active = active || block.status == BlockStatus::kActive;
      largest_regularization = std::max(largest_regularization, block.regularization);
    }
    Summarize(merit_, &ws_.current);
    if (stepped) {
      ++iteration;
      if (options.on_iteration) {
        const Iterate<Model>& it = ws_.current;
        options.on_iteration(IterationInfo{clock.iteration_offset + iteration, it.cost, it.merit,
                                           it.max_defect, it.durations_s, smallest_step,
                                           largest_regularization, clock.ElapsedMs()});
      }
    }
    if (!active) status = BlocksStatus(problem, blocks_, &message);
  }
  if (status == SolveStatus::kMaxIterations) {
    message = absl::StrCat("iteration limit ", options.max_iterations, " reached");
  }
  result->status = status;
  result->message = message;
  result->iterations = iteration;
  FillResult(problem, initial, result);
  result->solve_time_ms = clock.ElapsedMs();
}

template <VehicleModel Model>
void DdpSolver<Model>::FillResult(const Problem<Model>& problem,
                                  const InitialIterate<Model>& initial,
                                  Result<Model>* result) const {
  const Iterate<Model>& it = ws_.current;
  const Layout& layout = ws_.layout;
  const int segments = static_cast<int>(problem.segments.size());
  result->cost = it.cost;
  result->merit = it.merit;
  result->max_defect = it.max_defect;
  result->segments.resize(segments);
  const int points = problem.TotalSteps() + 1;
  result->times_s.resize(points);
  result->states.resize(points);
  result->controls.resize(points);
  result->segment_of_point.resize(points);
  double t_s = 0.0;
  int point = 0;
  for (int j = 0; j < segments; ++j) {
    const Segment<Model>& segment = problem.segments[j];
    SegmentResult<Model>& out = result->segments[j];
    out.duration_s = it.durations_s[j];
    out.initial_duration_s = initial.durations_s[j];
    out.end_state = it.xs[layout.state_offset[j] + segment.steps];
    out.end_defect = it.end_defects[j];
    out.start_gap = it.gaps[j];
    out.cost_gradient_per_s = ws_.node_gradient[j];
    out.kept = segment.keep && problem.shooting == ShootingMode::kPinnedAtWaypoints;
    out.cost = it.segment_costs[j];
    const double dt_s = out.duration_s / segment.steps;
    for (int k = 0; k < segment.steps; ++k, ++point) {
      result->times_s[point] = t_s + k * dt_s;
      result->states[point] = it.xs[layout.state_offset[j] + k];
      result->controls[point] = it.us[layout.control_offset[j] + k];
      result->segment_of_point[point] = j;
    }
    t_s += out.duration_s;
  }
  result->times_s[point] = t_s;
  result->states[point] = it.xs.back();
  result->controls[point] = it.us.back();
  result->segment_of_point[point] = segments - 1;
}

}  // namespace mspddp::ddp
