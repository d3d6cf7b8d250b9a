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
    const size_t n = inequalities->size();
    const bool cached = discs_.size() == n;
    const Eigen::Vector2d p = x.template head<2>();
    double total = 0.0;
    State dc;
    const bool derivatives = gradient != nullptr;
    for (size_t i = 0; i < n; ++i) {
      const double mu = multipliers[(node - 1) * n + i];
      const Inequality<Model>& inequality = *(*inequalities)[i];
      if (mu == 0.0) {  // inactive where the bound says so: the term is zero
        if (cached && discs_[i].radius_m >= 0.0) {
          const double r = discs_[i].radius_m;
          if ((p - discs_[i].center_m).squaredNorm() > r * r) continue;
        } else if (inequality.UpperBound(x) < 0.0) {
          continue;
        }
      }
      const double c = inequality.Evaluate(x, derivatives ? &dc : nullptr, nullptr);
      const double shifted = std::max(0.0, mu + penalty * c);
      total += (shifted * shifted - mu * mu) / (2.0 * penalty);
      if (derivatives && shifted > 0.0) {
        *gradient += shifted * dc;
        *hessian += penalty * dc * dc.transpose();
      }
    }
    return total;
  }

  bool Inactive(const State* nodes, int steps) const override {
    const size_t n = inequalities->size();
    for (size_t m = 0; m < static_cast<size_t>(steps) * n; ++m) {
      if (multipliers[m] != 0.0) return false;
    }
    Eigen::Vector2d lo = nodes[0].template head<2>(), hi = lo;
    for (int k = 1; k < steps; ++k) {
      lo = lo.cwiseMin(nodes[k].template head<2>());
      hi = hi.cwiseMax(nodes[k].template head<2>());
    }
    for (const Inequality<Model>* inequality : *inequalities) {
      if (!(inequality->UpperBoundOverBox(lo, hi) < 0.0)) return false;
    }
    return true;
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
  std::vector<typename Inequality<Model>::Disc> discs_;
};

}  // namespace internal

}  // namespace mspddp
