#pragma once

// What the solver needs of a model beyond its basic functions (core/vehicle_model.h), with
// defaults built from those; a model may provide faster versions of its own. The solver stays
// generic: it reaches a model only through these.

#include <Eigen/Core>

namespace mspddp {

// The linearised forward-Euler step x_{k+1} = x_k + F(x_k, u_k) dt of a model:
// Phi = I + F_x dt and beta = F_u dt, and the products of them the backward pass needs. This
// dense version works for any model; a model whose Jacobians are sparse provides its own
// `Model::LinearStep` with the same constructor and members (see PlanarUav::LinearStep), which
// the solver then uses instead (LinearStepOf below). One is made per segment (dt is fixed there)
// and linearised at every step.
template <class Model>
class DenseLinearStep {
 public:
  static constexpr int kNx = Model::kStateDim;
  static constexpr int kNu = Model::kControlDim;
  using State = typename Model::State;
  using Control = typename Model::Control;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;

  DenseLinearStep(const Model& model, double dt_s) : model_(model), dt_s_(dt_s) {}

  // At (x, u), with xdot = F(x, u) already computed.
  void Linearize(const State& x, const Control& u, const State& xdot) {
    model_.Jacobians(x, u, xdot, &f_x_, &f_u_);
    phi_ = StateMatrix::Identity() + f_x_ * dt_s_;
    beta_ = f_u_ * dt_s_;
  }

  // Phi^T v, for a vector or a matrix v with kNx rows.
  template <class Derived>
  Eigen::Matrix<double, kNx, Derived::ColsAtCompileTime> PhiTransposeTimes(
      const Eigen::MatrixBase<Derived>& v) const {
    return phi_.transpose() * v;
  }
  // beta^T v.
  template <class Derived>
  Eigen::Matrix<double, kNu, Derived::ColsAtCompileTime> BetaTransposeTimes(
      const Eigen::MatrixBase<Derived>& v) const {
    return beta_.transpose() * v;
  }
  State FxTransposeTimes(const State& v) const { return f_x_.transpose() * v; }
  Control FuTransposeTimes(const State& v) const { return f_u_.transpose() * v; }
  // S beta, for a kNx x kNx S (a StateMatrix or a block of a padded one).
  template <class Derived>
  InputMatrix TimesBeta(const Eigen::MatrixBase<Derived>& s) const {
    return s * beta_;
  }
  // Phi^T S Phi for a symmetric S.
  template <class Derived>
  StateMatrix Congruence(const Eigen::MatrixBase<Derived>& s) const {
    return phi_.transpose() * (s * phi_);
  }

 private:
  const Model& model_;
  double dt_s_;
  StateMatrix f_x_, phi_;
  InputMatrix f_u_, beta_;
};

// A forward-Euler rollout x_{k+1} = x_k + F(x_k, u_k) dt from a start state. A model whose
// derivative can be updated more cheaply along a trajectory than evaluated afresh (e.g. the
// trigonometry of a heading that changes by small steps) provides its own `Model::Rollout` with
// the same constructor and members.
template <class Model>
class EulerRollout {
 public:
  using State = typename Model::State;
  using Control = typename Model::Control;

  EulerRollout(const Model& model, const State& start) : model_(model), x_(start) {}

  const State& state() const { return x_; }
  // Returns F(x, u) at the current state x and moves on to x + F(x, u) dt.
  State Step(const Control& u, double dt_s) {
    const State xdot = model_.Derivative(x_, u);
    x_ += xdot * dt_s;
    return xdot;
  }

 private:
  const Model& model_;
  State x_;
};

// The controls of a segment's first iterate: a steady turn from the segment's start pose to its
// target (Model::SteadyTurnControl), the same at every step. A model with a better guess of the
// path (e.g. one that also meets the target's position) provides its own `Model::PathGuess` with
// the same constructor and members.
template <class Model>
class SteadyTurnGuess {
 public:
  using State = typename Model::State;
  using Control = typename Model::Control;

  SteadyTurnGuess(const Model& model, const State& from, const State& to, double duration_s,
                  int loops)
      : u_(model.SteadyTurnControl(from, to, duration_s, loops)) {}

  // The control a fraction (in [0, 1]) of the way through the segment's duration.
  Control At(double /*fraction*/) const { return u_; }

 private:
  Control u_;
};

// A model may supply the whole backward pass of a segment, faster than the solver's generic one,
// by specialising this with kAvailable = true and the members of SegmentBackward<PlanarUav>
// (core/planar_backward.h); the solver uses it where the problem has no running state cost, the
// segment no path cost unless kTakesPathCost, and the specialisation's Applies(value at the
// segment's end) holds.
template <class Model>
struct SegmentBackward {
  static constexpr bool kAvailable = false;
};

// Own<Model> where the model has it, Default otherwise.
template <template <class> class Own, class Default, class Model>
struct PickHook {
  using type = Default;
};
template <template <class> class Own, class Default, class Model>
requires requires { typename Own<Model>; }
struct PickHook<Own, Default, Model> {
  using type = Own<Model>;
};
template <class Model>
using OwnLinearStep = typename Model::LinearStep;
template <class Model>
using OwnRollout = typename Model::Rollout;
template <class Model>
using OwnPathGuess = typename Model::PathGuess;

// The model's own LinearStep, Rollout and PathGuess where it has them, the generic ones above
// otherwise (as ::type).
template <class Model>
using LinearStepOf = PickHook<OwnLinearStep, DenseLinearStep<Model>, Model>;
template <class Model>
using RolloutOf = PickHook<OwnRollout, EulerRollout<Model>, Model>;
template <class Model>
using PathGuessOf = PickHook<OwnPathGuess, SteadyTurnGuess<Model>, Model>;

}  // namespace mspddp
