#pragma once

// Blocks: the independent subproblems of one solve, each with its own regularisation schedule and
// step size. In the pinned mode every segment is one (its start is fixed), so each stops costing
// work once converged; in the continuous mode all segments form one block, coupled through their
// shooting states.

#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/ddp/value.h"
#include "core/problem.h"
#include "core/result.h"
#include "core/solver.h"

namespace mspddp::ddp {

enum class BlockStatus { kActive, kConverged, kFailed };

struct Block {
  int first = 0;
  int end = 0;                           // one past its last segment
  double regularization = 0.0;           // rho_mu (eq. 17)
  double duration_regularization = 0.0;  // rho_nu
  BlockStatus status = BlockStatus::kActive;
  const char* note = nullptr;  // why it failed
  // This iteration's: the backward pass's prediction, and the line search's state.
  ExpectedDecrease expected;
  double alpha = 1.0;
  bool in_pass = false;  // active when the iteration began
  bool stepped = false;
};

template <class Model>
void InitBlocks(const Problem<Model>& problem, const SolveOptions& options,
                std::vector<Block>* blocks) {
  const int segments = static_cast<int>(problem.segments.size());
  const bool continuous = problem.shooting == ShootingMode::kContinuous;
  blocks->resize(continuous ? 1 : segments);
  for (size_t b = 0; b < blocks->size(); ++b) {
    Block& block = (*blocks)[b];
    block.first = continuous ? 0 : static_cast<int>(b);
    block.end = continuous ? segments : static_cast<int>(b) + 1;
    block.regularization = options.state_regularization;
    block.duration_regularization = options.duration_regularization;
    // A kept segment is its own block (pinned mode): converged before the first iteration.
    block.status =
        !continuous && problem.segments[b].keep ? BlockStatus::kConverged : BlockStatus::kActive;
    block.note = nullptr;
  }
}

// After a failed factorisation or a rejected step. False (and the block failed) past the limit.
inline bool RaiseRegularization(const SolveOptions& options, Block* block) {
  block->regularization =
      std::max(block->regularization * options.regularization_factor, options.min_regularization);
  block->duration_regularization = std::max(
      block->duration_regularization * options.regularization_factor, options.min_regularization);
  if (block->regularization <= options.max_regularization) return true;
  block->status = BlockStatus::kFailed;
  return false;
}

// After an accepted step: lowered only after a long one (crocoddyl's rule), so that it does not
// oscillate between a rejected and an accepted iteration.
inline void LowerRegularization(const SolveOptions& options, Block* block) {
  if (block->alpha < options.regularization_decrease_min_step) return;
  block->regularization =
      std::max(block->regularization / options.regularization_factor, options.min_regularization);
  block->duration_regularization = std::max(
      block->duration_regularization / options.regularization_factor, options.min_regularization);
}

// Once no block is active: converged, or failed naming the first segment that failed.
template <class Model>
SolveStatus BlocksStatus(const Problem<Model>& problem, const std::vector<Block>& blocks,
                         std::string* message) {
  for (const Block& block : blocks) {
    if (block.status != BlockStatus::kFailed) continue;
    *message = problem.shooting == ShootingMode::kContinuous
                   ? std::string(block.note)
                   : absl::StrCat("segment ", block.first, ": ", block.note);
    return SolveStatus::kFailed;
  }
  return SolveStatus::kConverged;
}

}  // namespace mspddp::ddp
