#pragma once

// The line search (eqs. 18-19) of the blocks that took a backward pass, all at once: every trial
// rolls out the blocks still searching together (independent blocks interleave), each with its
// own step size, halved (options.line_search_factor) per rejected trial.

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/ddp/blocks.h"
#include "core/ddp/forward_pass.h"
#include "core/ddp/merit.h"
#include "core/ddp/workspace.h"
#include "core/solver.h"

namespace mspddp::ddp {

// Moves the accepted blocks' rollouts from ws->trial into ws->current: by swapping the two
// iterates when every block rolled out and was accepted (the common case near the optimum), else
// by copying their segments.
template <class Model>
void CommitTrials(const Problem<Model>& problem, Block* const* searching, const char* accepted,
                  int count, int total_blocks, Workspace<Model>* ws) {
  if (count == total_blocks &&
      std::all_of(accepted, accepted + count, [](char a) { return a != 0; })) {
    std::swap(ws->current, ws->trial);
    return;
  }
  for (int b = 0; b < count; ++b) {
    if (!accepted[b]) continue;
    for (int j = searching[b]->first; j < searching[b]->end; ++j) {
      CopySegment(problem, ws->layout, j, ws->trial, &ws->current);
    }
  }
}

// Searches the blocks in *searching (and empties it). A block that takes a step is marked
// `stepped`; one that finds none is converged (when no decrease is left to find at this
// precision) or gets more regularisation.
template <class Model>
void LineSearch(const Problem<Model>& problem, const SolveOptions& options, const Merit& merit,
                int total_blocks, std::vector<Block*>* searching, std::vector<char>* accepted,
                Workspace<Model>* ws) {
  int count = static_cast<int>(searching->size());
  accepted->assign(total_blocks, false);
  for (int trial = 0; trial < options.max_line_search_trials && count > 0; ++trial) {
    RolloutBlocks(problem, searching->data(), count, ws);
    for (int b = 0; b < count; ++b) {
      (*accepted)[b] = Acceptable(merit, *(*searching)[b], ws->current, ws->trial,
                                  /*allow_equal=*/false);
    }
    CommitTrials(problem, searching->data(), accepted->data(), count, total_blocks, ws);
    int still = 0;
    for (int b = 0; b < count; ++b) {
      Block* block = (*searching)[b];
      if (!(*accepted)[b]) {
        block->alpha *= options.line_search_factor;
        (*searching)[still++] = block;
        continue;
      }
      block->stepped = true;
      LowerRegularization(options, block);
    }
    count = still;
  }
  for (int b = 0; b < count; ++b) {
    Block* block = (*searching)[b];
    if (std::abs(block->expected.linear + block->expected.quadratic) <
        1e-13 * (1.0 + std::abs(BlockMerit(merit, *block, ws->current)))) {
      block->status = BlockStatus::kConverged;  // no decrease left to find at this precision
    } else if (!RaiseRegularization(options, block)) {
      block->note = "line search found no decrease of the merit function";
    }
  }
  searching->clear();
}

}  // namespace mspddp::ddp
