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

  // Once the inequalities' margins and the multipliers are set (Update keeps it so after): their
  // bounding discs (Inequality::BoundingDisc), so that a node far from a zone is passed over
  // inline, and which of them have a multiplier somewhere on the segment.
  void CacheBounds() {
    discs_.clear();
    for (const Inequality<Model>* inequality : *inequalities) {
      discs_.push_back(inequality->BoundingDisc());
    }
    const size_t n = inequalities->size();
    multiplied_.assign(n, 0);
    for (size_t j = 0; j < multipliers.size(); ++j) multiplied_[j % n] |= multipliers[j] != 0.0;
  }

  double Add(int node, const State& x, State* gradient, StateMatrix* hessian) const override {
    double total = 0.0;
    for (size_t i = 0; i < inequalities->size(); ++i) {
      if (!Zero(node, x, i)) total += Term(node, x, i, gradient, hessian);
    }
    return total;
  }

  // Only the inequalities that can be non-zero somewhere on the segment (a multiplier at one of
  // its nodes, or a bound over the nodes' box that is not negative) are visited, one at a time,
  // and of those without a multiplier on the segment only the runs of kRun nodes whose box they
  // can reach: each leg of a mission passes most zones far off, and comes near the others at a
  // few nodes.
  double AddSegment(const State* nodes, int steps, State* gradients, StateMatrix* hessians,
                    bool* active) const override {
    const Box all = Runs(steps, [&](int k) -> const State& { return nodes[k - 1]; });
    Live(all);
    double total = 0.0;
    bool any_derivative = false;
    for (size_t i : live_) {
      for (size_t r = 0; r < runs_.size(); ++r) {
        if (!multiplied_[i] && Zero(runs_[r], i)) continue;
        const int first = static_cast<int>(r) * kRun + 1;
        for (int k = first; k < std::min(first + kRun, steps + 1); ++k) {
          if (Zero(k, nodes[k - 1], i)) continue;
          State* gradient = gradients != nullptr ? &gradients[k - 1] : nullptr;
          StateMatrix* hessian = hessians != nullptr ? &hessians[k - 1] : nullptr;
          total += Term(k, nodes[k - 1], i, gradient, hessian, &any_derivative);
        }
      }
    }
    if (active != nullptr) *active = any_derivative;
    return total;
  }

  // mu = max(0, mu + rho c) at every node; returns the largest c where it is evaluated (the
  // violation where positive; an inequality without multipliers on the segment is not evaluated
  // where a box of nodes shows it negative, as AddSegment, nor are nodes whose UpperBound shows
  // them inactive). `node_state(k)` is the state at node k.
  template <class NodeState>
  double Update(int steps, const NodeState& node_state) {
    const size_t n = inequalities->size();
    Live(Runs(steps, node_state));
    double violation = -1e300;
    for (size_t i : live_) {
      bool multiplied = false;
      for (int k = 1; k <= steps; ++k) {
        // A run of nodes out of its reach: mu stays 0 there, and c < 0 raises no violation.
        if (!multiplied_[i] && (k - 1) % kRun == 0 && Zero(runs_[(k - 1) / kRun], i)) {
          k += kRun - 1;
          continue;
        }
        const State& x = node_state(k);
        double& mu = multipliers[(k - 1) * n + i];
        // Inactive and staying so: mu stays 0, and a negative c raises no violation.
        if (mu == 0.0 && (*inequalities)[i]->UpperBound(x) < 0.0) continue;
        const double c = (*inequalities)[i]->Evaluate(x, nullptr, nullptr);
        mu = std::max(0.0, mu + penalty * c);
        violation = std::max(violation, c);
        multiplied = multiplied || mu != 0.0;
      }
      multiplied_[i] = multiplied;
    }
    return violation;
  }

 private:
  static constexpr int kRun = 16;  // nodes a box is taken over (AddSegment, Update)
  struct Box {
    Eigen::Vector2d lo, hi;
  };

  // runs_: the boxes of the positions of nodes 1..kRun, kRun + 1..2 kRun, ... (`node_state(k)`
  // the state at node k); returns the box of them all.
  template <class NodeState>
  Box Runs(int steps, const NodeState& node_state) const {
    runs_.clear();
    for (int first = 1; first <= steps; first += kRun) {
      Box box{node_state(first).template head<2>(), node_state(first).template head<2>()};
      for (int k = first + 1; k < std::min(first + kRun, steps + 1); ++k) {
        box.lo = box.lo.cwiseMin(node_state(k).template head<2>());
        box.hi = box.hi.cwiseMax(node_state(k).template head<2>());
      }
      runs_.push_back(box);
    }
    Box all = runs_.front();
    for (const Box& run : runs_) all.lo = all.lo.cwiseMin(run.lo), all.hi = all.hi.cwiseMax(run.hi);
    return all;
  }

  // live_: the inequalities that can be non-zero at a node of the segment, whose nodes' positions
  // lie in `all`.
  void Live(const Box& all) const {
    live_.clear();
    for (size_t i = 0; i < inequalities->size(); ++i) {
      if (multiplied_[i] || !((*inequalities)[i]->UpperBoundOverBox(all.lo, all.hi) < 0.0)) {
        live_.push_back(i);
      }
    }
  }

  // Inequality i without multipliers is zero at every node in `box`: its bounding disc (inline)
  // or its bound over the box says so.
  bool Zero(const Box& box, size_t i) const {
    const typename Inequality<Model>::Disc& disc = discs_[i];
    if (disc.radius_m >= 0.0) {
      const Eigen::Vector2d nearest = disc.center_m.cwiseMax(box.lo).cwiseMin(box.hi);
      return (nearest - disc.center_m).squaredNorm() > disc.radius_m * disc.radius_m;
    }
    return (*inequalities)[i]->UpperBoundOverBox(box.lo, box.hi) < 0.0;
  }

  // Inequality i's term is zero at `node` (no multiplier, and outside its bound): said inline.
  bool Zero(int node, const State& x, size_t i) const {
    if (multipliers[(node - 1) * inequalities->size() + i] != 0.0) return false;
    const typename Inequality<Model>::Disc& disc = discs_[i];
    if (disc.radius_m >= 0.0) {
      return (x.template head<2>() - disc.center_m).squaredNorm() > disc.radius_m * disc.radius_m;
    }
    return (*inequalities)[i]->UpperBound(x) < 0.0;
  }

  // Inequality i's term at `node` (its derivatives added where asked for; *any_derivative set
  // where they are not zero).
  double Term(int node, const State& x, size_t i, State* gradient, StateMatrix* hessian,
              bool* any_derivative = nullptr) const {
    const double mu = multipliers[(node - 1) * inequalities->size() + i];
    State dc;
    const bool derivatives = gradient != nullptr;
    const double c = (*inequalities)[i]->Evaluate(x, derivatives ? &dc : nullptr, nullptr);
    const double shifted = std::max(0.0, mu + penalty * c);
    if (derivatives && shifted > 0.0) {
      *gradient += shifted * dc;
      *hessian += penalty * dc * dc.transpose();
      if (any_derivative != nullptr) *any_derivative = true;
    }
    return (shifted * shifted - mu * mu) / (2.0 * penalty);
  }

  std::vector<typename Inequality<Model>::Disc> discs_;
  std::vector<char> multiplied_;  // per inequality: a multiplier somewhere on the segment
  // Scratch of Live and AddSegment (a solve is single-threaded).
  mutable std::vector<size_t> live_;
  mutable std::vector<Box> runs_;
};

}  // namespace internal

}  // namespace mspddp
