#pragma once

// The zones as inequality constraints c(x) <= 0 on a state's position (its first two components,
// as in PlanarUav), for the augmented Lagrangian's path terms (EndConstraints::along) and the
// Ipopt peer: one per exclusion zone, and one for the union of the inclusion zones (PX4's rule:
// inside at least one of them).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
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
  explicit KeepZone(std::vector<const Zone*> zones) : zones_(std::move(zones)) {
    if (zones_.front()->inclusion) {
      for (const Zone* zone : zones_) fence_bounds_.emplace_back(*zone);
      return;
    }
    const Zone& zone = *zones_[0];
    if (zone.shape == Zone::Shape::kCircle) {
      bound_center_m_ = zone.center_m, bound_radius_m_ = zone.radius_m;
      return;
    }
    bound_center_m_.setZero();
    for (const auto& v : zone.vertices_m) bound_center_m_ += v;
    bound_center_m_ /= static_cast<double>(zone.vertices_m.size());
    bound_radius_m_ = 0.0;
    for (const auto& v : zone.vertices_m) {
      bound_radius_m_ = std::max(bound_radius_m_, (v - bound_center_m_).norm());
    }
  }

  // Metres added to every margin: what the chord check tightens by where the path between nodes
  // comes closer than the nodes (core/zone_solve.h).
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

  // An exclusion zone's clearance is at least the distance to a disc round it (the circle
  // itself, a polygon's vertices' bounding disc); a fence's, FenceBound's.
  double UpperBound(const State& x) const override {
    if (!fence_bounds_.empty()) {
      double best = -std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < fence_bounds_.size(); ++i) {
        best = std::max(best, fence_bounds_[i](x.template head<2>()) - zones_[i]->margin_m);
      }
      return std::isinf(best) ? std::numeric_limits<double>::infinity() : extra_m - best;
    }
    if (bound_radius_m_ < 0.0) return std::numeric_limits<double>::infinity();
    const double clearance_m = (x.template head<2>() - bound_center_m_).norm() - bound_radius_m_;
    return zones_[0]->margin_m + extra_m - clearance_m;
  }

  double UpperBoundOverBox(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const override {
    if (!fence_bounds_.empty()) {
      double best = -std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < fence_bounds_.size(); ++i) {
        best = std::max(best, fence_bounds_[i].OverBox(lo, hi) - zones_[i]->margin_m);
      }
      return std::isinf(best) ? std::numeric_limits<double>::infinity() : extra_m - best;
    }
    if (bound_radius_m_ < 0.0) return std::numeric_limits<double>::infinity();
    // The box's nearest point to the disc's centre.
    const Eigen::Vector2d nearest = bound_center_m_.cwiseMax(lo).cwiseMin(hi);
    const double clearance_m = (nearest - bound_center_m_).norm() - bound_radius_m_;
    return zones_[0]->margin_m + extra_m - clearance_m;
  }

  typename Inequality<Model>::Disc BoundingDisc() const override {
    if (!fence_bounds_.empty() || bound_radius_m_ < 0.0) return {};
    return {bound_center_m_, bound_radius_m_ + zones_[0]->margin_m + extra_m};
  }

 private:
  std::vector<const Zone*> zones_;
  Eigen::Vector2d bound_center_m_ = Eigen::Vector2d::Zero();
  double bound_radius_m_ = -1.0;          // < 0: no bound
  std::vector<FenceBound> fence_bounds_;  // the fences', one per zone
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
