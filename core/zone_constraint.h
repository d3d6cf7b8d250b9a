#pragma once

// The zones as inequality constraints c(x) <= 0 on a state's position (its first two components,
// as in PlanarUav), for the augmented Lagrangian's path terms (EndConstraints::along) and the
// Ipopt peer: one per exclusion zone, and one for the union of the inclusion zones (PX4's rule:
// inside at least one of them).

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "core/inequality.h"
#include "core/zone.h"

namespace mspddp {

template <class Model>
class KeepZone final : public Inequality<Model> {
 public:
  using State = typename Model::State;
  using StateMatrix = typename Model::StateMatrix;

  // Exclusion: c = margin + extra_m - Clearance. Inclusion (several zones): c = extra_m -
  // max over the zones of (Clearance - margin), the zone that holds the point best deciding.
  explicit KeepZone(std::vector<const Zone*> zones) : zones_(std::move(zones)) {}

  // Metres added to every margin: what the chord check tightens by where the path between nodes
  // comes closer than the nodes (core/zone_guard.h).
  double extra_m = 0.0;

  const std::vector<const Zone*>& zones() const { return zones_; }

  double Evaluate(const State& x, State* gradient, StateMatrix* hessian) const override {
    const Eigen::Vector2d p = x.template head<2>();
    double best = -std::numeric_limits<double>::infinity();
    Eigen::Vector2d best_gradient = Eigen::Vector2d::Zero();
    Eigen::Matrix2d best_hessian = Eigen::Matrix2d::Zero();
    for (const Zone* zone : zones_) {
      Eigen::Vector2d g;
      Eigen::Matrix2d h;
      const double c = Clearance(*zone, p, &g, hessian != nullptr ? &h : nullptr) - zone->margin_m;
      if (c > best)
        best = c, best_gradient = g, best_hessian = hessian != nullptr ? h : best_hessian;
    }
    if (gradient != nullptr) {
      gradient->setZero();
      gradient->template head<2>() = -best_gradient;
    }
    if (hessian != nullptr) {
      hessian->setZero();
      hessian->template topLeftCorner<2, 2>() = -best_hessian;
    }
    return extra_m - best;
  }

 private:
  std::vector<const Zone*> zones_;
};

// The constraints of `zones` (not owned: they must outlive the result): one per exclusion zone in
// their order, then one for all the inclusion zones together where there are any.
template <class Model>
std::vector<KeepZone<Model>> ZoneConstraints(const std::vector<Zone>& zones) {
  std::vector<KeepZone<Model>> out;
  std::vector<const Zone*> inclusion;
  for (const Zone& zone : zones) {
    if (zone.inclusion) {
      inclusion.push_back(&zone);
    } else {
      out.emplace_back(std::vector<const Zone*>{&zone});
    }
  }
  if (!inclusion.empty()) out.emplace_back(std::move(inclusion));
  return out;
}

}  // namespace mspddp
