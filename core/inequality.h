#pragma once

// Inequality constraints c(x) <= 0 on one state, smooth, with their derivatives: what the
// augmented Lagrangian (core/augmented_lagrangian.h) keeps at a segment's end. A model's first
// components are its position (x_m, y_m, ...), as in PlanarUav.

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace mspddp {

template <class Model>
class Inequality {
 public:
  virtual ~Inequality() = default;
  // c(x); with non-null pointers also its gradient and Hessian (overwritten).
  virtual double Evaluate(const typename Model::State& x, typename Model::State* gradient,
                          typename Model::StateMatrix* hessian) const = 0;
  // A cheap bound c(x) <= UpperBound(x): where it is negative and the multiplier zero, the
  // augmented Lagrangian's term is zero and c need not be evaluated (a zone far from the node).
  virtual double UpperBound(const typename Model::State& /*x*/) const {
    return std::numeric_limits<double>::infinity();
  }
  // The same bound over every position in the box [lo, hi] (x-y): negative where the whole box
  // keeps the constraint inactive (a segment far from a zone).
  virtual double UpperBoundOverBox(const Eigen::Vector2d& /*lo*/,
                                   const Eigen::Vector2d& /*hi*/) const {
    return std::numeric_limits<double>::infinity();
  }
  // Where UpperBound is `radius_m - |position - center_m|` (a keep-out zone's bounding disc grown
  // by its margin), that disc, so that callers can test it inline without a square root; a
  // negative radius_m where there is none.
  struct Disc {
    Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
    double radius_m = -1.0;
  };
  virtual Disc BoundingDisc() const { return {}; }
};

// The position (the first `Dims` components) within radius_m of a centre: an acceptance radius.
// c = (|p - centre|^2 - r^2) / (2 r): smooth everywhere (|p - centre| - r is not at the centre),
// equal to the distance outside the circle to first order, and with a unit gradient on it.
template <class Model, int Dims = 2>
class WithinRadius final : public Inequality<Model> {
 public:
  using State = typename Model::State;
  WithinRadius(const Eigen::Matrix<double, Dims, 1>& centre, double radius_m)
      : centre_(centre), radius_m_(radius_m) {}

  double Evaluate(const State& x, State* gradient,
                  typename Model::StateMatrix* hessian) const override {
    const Eigen::Matrix<double, Dims, 1> d = x.template head<Dims>() - centre_;
    if (gradient != nullptr) {
      gradient->setZero();
      gradient->template head<Dims>() = d / radius_m_;
    }
    if (hessian != nullptr) {
      hessian->setZero();
      hessian->template topLeftCorner<Dims, Dims>().diagonal().setConstant(1.0 / radius_m_);
    }
    return (d.squaredNorm() - radius_m_ * radius_m_) / (2.0 * radius_m_);
  }

 private:
  Eigen::Matrix<double, Dims, 1> centre_;
  double radius_m_;
};

}  // namespace mspddp
