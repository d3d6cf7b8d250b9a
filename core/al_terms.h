#pragma once

// The augmented-Lagrangian terms core/augmented_lagrangian.h hands the solver for inequalities
// c(x) <= 0 with projected multipliers mu >= 0: (max(0, mu + rho c)^2 - mu^2) / (2 rho) each,
// at a segment's end (InequalityTerms) or at every node along it (PathTerms).

#include <algorithm>
#include <vector>

#include "core/inequality.h"
#include "core/problem.h"

namespace mspddp {
namespace internal {

// The inequalities' augmented-Lagrangian terms at one segment's end, as the solver's end cost.
template <class Model>
class InequalityTerms final : public StateCost<Model> {
 public:
  using State = typename Model::State;
  using StateMatrix = typename Model::StateMatrix;

  const std::vector<const Inequality<Model>*>* inequalities = nullptr;
  const std::vector<double>* multipliers = nullptr;
  double penalty = 1.0;

  double Add(const State& x, State* gradient, StateMatrix* hessian) const override {
    double total = 0.0;
    State dc;
    StateMatrix d2c;
    const bool derivatives = gradient != nullptr;
    for (size_t i = 0; i < inequalities->size(); ++i) {
      const double mu = (*multipliers)[i];
      const double c = (*inequalities)[i]->Evaluate(x, derivatives ? &dc : nullptr,
                                                    derivatives ? &d2c : nullptr);
      const double shifted = std::max(0.0, mu + penalty * c);
      total += (shifted * shifted - mu * mu) / (2.0 * penalty);
      if (derivatives && shifted > 0.0) {
        *gradient += shifted * dc;
        // Positive semidefinite for a convex c (the acceptance radius): rho dc dc^T + shifted d2c.
        *hessian += penalty * dc * dc.transpose() + shifted * d2c;
      }
    }
    return total;
  }
};

// The inequalities' terms at every node k = 1..steps of one segment, as the solver's path cost:
// multipliers[(k - 1) * n + i] for inequality i of n. Gauss-Newton: the Hessian is rho dc dc^T
// alone, positive semidefinite whatever the curvature of c (a keep-out zone's is concave).
template <class Model>
class PathTerms final : public PathCost<Model> {
 public:
  using State = typename Model::State;
  using StateMatrix = typename Model::StateMatrix;

  const std::vector<const Inequality<Model>*>* inequalities = nullptr;
  std::vector<double> multipliers;
  double penalty = 1.0;

  // The inequalities' bounding discs (Inequality::BoundingDisc), read once their margins are
  // set: a node far from a zone is then passed over inline.
  void CacheBounds() {
    discs_.clear();
    for (const Inequality<Model>* inequality : *inequalities) {
      discs_.push_back(inequality->BoundingDisc());
    }
  }

  double Add(int node, const State& x, State* gradient, StateMatrix* hessian) const override {
    double total = 0.0;
    for (size_t i = 0; i < inequalities->size(); ++i) total += Term(node, x, i, gradient, hessian);
    return total;
  }

  // Only the inequalities that can be non-zero somewhere on the segment (a multiplier at one of
  // its nodes, or a bound over the nodes' box that is not negative) are visited at its nodes:
  // each leg of a mission passes most zones far off.
  double AddSegment(const State* nodes, int steps, State* gradients, StateMatrix* hessians,
                    bool* active) const override {
    const size_t n = inequalities->size();
    Eigen::Vector2d lo = nodes[0].template head<2>(), hi = lo;
    for (int k = 1; k < steps; ++k) {
      lo = lo.cwiseMin(nodes[k].template head<2>());
      hi = hi.cwiseMax(nodes[k].template head<2>());
    }
    live_.clear();
    for (size_t i = 0; i < n; ++i) {
      bool live = !((*inequalities)[i]->UpperBoundOverBox(lo, hi) < 0.0);
      for (int k = 0; !live && k < steps; ++k) live = multipliers[k * n + i] != 0.0;
      if (live) live_.push_back(i);
    }
    if (active != nullptr) *active = !live_.empty();
    double total = 0.0;
    if (live_.empty()) return total;
    for (int k = 1; k <= steps; ++k) {
      State* gradient = gradients != nullptr ? &gradients[k - 1] : nullptr;
      StateMatrix* hessian = hessians != nullptr ? &hessians[k - 1] : nullptr;
      for (size_t i : live_) total += Term(k, nodes[k - 1], i, gradient, hessian);
    }
    return total;
  }

  // mu = max(0, mu + rho c) at every node; returns the largest c where it is evaluated (the
  // violation where positive; nodes whose UpperBound shows them inactive are not evaluated).
  // `node_state(k)` is the state at node k.
  template <class NodeState>
  double Update(int steps, const NodeState& node_state) {
    const size_t n = inequalities->size();
    double violation = -1e300;
    for (int k = 1; k <= steps; ++k) {
      const State x = node_state(k);
      for (size_t i = 0; i < n; ++i) {
        double& mu = multipliers[(k - 1) * n + i];
        // Inactive and staying so: mu stays 0, and a negative c raises no violation.
        if (mu == 0.0 && (*inequalities)[i]->UpperBound(x) < 0.0) continue;
        const double c = (*inequalities)[i]->Evaluate(x, nullptr, nullptr);
        mu = std::max(0.0, mu + penalty * c);
        violation = std::max(violation, c);
      }
    }
    return violation;
  }

 private:
  // Inequality i's term at `node` (its derivatives added where asked for).
  double Term(int node, const State& x, size_t i, State* gradient, StateMatrix* hessian) const {
    const size_t n = inequalities->size();
    const double mu = multipliers[(node - 1) * n + i];
    const Inequality<Model>& inequality = *(*inequalities)[i];
    if (mu == 0.0) {  // inactive where the bound says so: the term is zero
      if (discs_.size() == n && discs_[i].radius_m >= 0.0) {
        const double r = discs_[i].radius_m;
        if ((x.template head<2>() - discs_[i].center_m).squaredNorm() > r * r) return 0.0;
      } else if (inequality.UpperBound(x) < 0.0) {
        return 0.0;
      }
    }
    State dc;
    const bool derivatives = gradient != nullptr;
    const double c = inequality.Evaluate(x, derivatives ? &dc : nullptr, nullptr);
    const double shifted = std::max(0.0, mu + penalty * c);
    if (derivatives && shifted > 0.0) {
      *gradient += shifted * dc;
      *hessian += penalty * dc * dc.transpose();
    }
    return (shifted * shifted - mu * mu) / (2.0 * penalty);
  }

  std::vector<typename Inequality<Model>::Disc> discs_;
  mutable std::vector<size_t> live_;  // AddSegment's scratch (a solve is single-threaded)
};

}  // namespace internal

}  // namespace mspddp
