#pragma once

// The merit function (eq. 18): each segment's cost (eq. 21), its defects, and the l1 norm of the
// shooting gaps weighted by mu; and the line search's acceptance test (eq. 19).

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/ddp/blocks.h"
#include "core/ddp/value.h"
#include "core/ddp/workspace.h"
#include "core/problem.h"

namespace mspddp::ddp {

struct Merit {
  double weight = 0.0;               // mu, on the l1 norm of the gaps; only grows (RaiseWeight)
  double sufficient_decrease = 0.0;  // Armijo's fraction of the predicted decrease
};

// Segment j's share of the cost (eq. 21, the running part weighted by dt) and its defects.
template <class Model>
void EvaluateSegment(const Problem<Model>& problem, const Layout& layout, int j,
                     Iterate<Model>* it) {
  using State = typename Model::State;
  const Segment<Model>& segment = problem.segments[j];
  const Model& model = problem.model;
  const bool state_cost = (problem.state_weight.array() != 0.0).any();
  const int sx = layout.state_offset[j], su = layout.control_offset[j];
  double running = 0.0;
  for (int k = 0; k < segment.steps; ++k) {
    const typename Model::Control& u = it->us[su + k];
    running += u.dot(problem.control_weight.cwiseProduct(u));
    if (state_cost) {
      const State e = model.Difference(it->xs[sx + k], segment.target);
      running += e.dot(problem.state_weight.cwiseProduct(e));
    }
  }
  const State& end = it->xs[sx + segment.steps];
  State& defect = it->end_defects[j];
  defect = model.Difference(end, segment.target);
  it->segment_costs[j] = 0.5 * running * it->durations_s[j] / segment.steps +
                         problem.time_weight * it->durations_s[j] +
                         0.5 * defect.dot(segment.endpoint_weight.cwiseProduct(defect)) +
                         segment.endpoint_multiplier.dot(defect);
  if (segment.end_cost != nullptr) {
    it->segment_costs[j] += segment.end_cost->Add(end, nullptr, nullptr);
  }
  if (segment.path_cost != nullptr) {
    it->segment_costs[j] +=
        segment.path_cost->AddSegment(&it->xs[sx + 1], segment.steps, nullptr, nullptr, nullptr);
  }
  if (problem.shooting == ShootingMode::kContinuous && j > 0) {
    it->gaps[j] = model.Difference(it->xs[sx - 1], it->xs[sx]);
  } else {
    it->gaps[j].setZero();
  }
}

// Totals of an iterate whose segments are evaluated: cost, merit, largest defect.
template <class Model>
void Summarize(const Merit& merit, Iterate<Model>* it) {
  double cost = 0.0, gap_norm = 0.0, max_defect = 0.0;
  for (size_t j = 0; j < it->segment_costs.size(); ++j) {
    cost += it->segment_costs[j];
    gap_norm += it->gaps[j].template lpNorm<1>();
    max_defect = std::max({max_defect, it->end_defects[j].template lpNorm<Eigen::Infinity>(),
                           it->gaps[j].template lpNorm<Eigen::Infinity>()});
  }
  it->cost = cost;
  it->merit = cost + merit.weight * gap_norm;
  it->max_defect = max_defect;
}

template <class Model>
void Evaluate(const Problem<Model>& problem, const Layout& layout, const Merit& merit,
              Iterate<Model>* it) {
  for (int j = 0; j < static_cast<int>(problem.segments.size()); ++j) {
    EvaluateSegment(problem, layout, j, it);
  }
  Summarize(merit, it);
}

// The merit of one block of an iterate: its segments' costs and its inner gaps.
template <class Model>
double BlockMerit(const Merit& merit, const Block& block, const Iterate<Model>& it) {
  double total = 0.0;
  for (int j = block.first; j < block.end; ++j) {
    total += it.segment_costs[j];
    if (j > block.first) total += merit.weight * it.gaps[j].template lpNorm<1>();
  }
  return total;
}

// Whether a block's rollout in `trial` (step size block.alpha) is kept: its merit decreases by at
// least merit.sufficient_decrease of the predicted decrease, or does not rise if `allow_equal`
// (the last, full Newton step).
template <class Model>
bool Acceptable(const Merit& merit, const Block& block, const Iterate<Model>& current,
                const Iterate<Model>& trial, bool allow_equal) {
  const double alpha = block.alpha;
  const double after = BlockMerit(merit, block, trial), before = BlockMerit(merit, block, current);
  if (!std::isfinite(after) || after > before || (after == before && !allow_equal)) return false;
  // Closing a fraction alpha of the gaps lowers the l1 term by alpha * mu * |gaps|.
  double gaps = 0.0;
  for (int j = block.first + 1; j < block.end; ++j) gaps += current.gaps[j].template lpNorm<1>();
  const double expected = alpha * (block.expected.linear - merit.weight * gaps) +
                          alpha * alpha * block.expected.quadratic;
  return allow_equal || !(expected < 0.0) ||
         !(after - before > merit.sufficient_decrease * expected);
}

// The l1 merit is an exact penalty only while its weight exceeds the multipliers of the gap
// constraints (the value gradients at the shooting nodes); below that, closing the gaps can raise
// the merit and the line search stalls. So mu only grows, to twice the largest multiplier.
template <class Model>
void RaiseWeight(const Problem<Model>& problem, const std::vector<NodeValue<Model>>& node_value,
                 Merit* merit, Iterate<Model>* current) {
  if (problem.shooting != ShootingMode::kContinuous) return;
  double multiplier = 0.0;
  for (size_t j = 1; j < node_value.size(); ++j) {
    multiplier = std::max(multiplier, node_value[j].s.template lpNorm<Eigen::Infinity>());
  }
  if (2.0 * multiplier > merit->weight) {
    merit->weight = 2.0 * multiplier;
    Summarize(*merit, current);
  }
}

}  // namespace mspddp::ddp
