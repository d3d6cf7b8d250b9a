#pragma once

// The quadratic expansions the backward pass carries: the value function's, and the Q function's
// at one step. Plain data.

#include <Eigen/Core>

namespace mspddp::ddp {

// The value function's expansion in the state step dx and the segment's duration step dtheta:
//   V ~ s^T dx + 1/2 dx^T S dx + dtheta M dx + g dtheta + 1/2 G dtheta^2,  S symmetric.
template <class Model>
struct ValueExpansion {
  using State = typename Model::State;
  using StateMatrix = typename Model::StateMatrix;
  using StateRow = Eigen::Matrix<double, 1, Model::kStateDim>;
  State s = State::Zero();
  StateMatrix S = StateMatrix::Zero();
  StateRow M = StateRow::Zero();
  double g = 0.0;
  double G = 0.0;
};

// The value at a shooting node in the state alone, once the duration is minimised out: what the
// previous segment's end sees.
template <class Model>
struct NodeValue {
  typename Model::State s = Model::State::Zero();
  typename Model::StateMatrix S = Model::StateMatrix::Zero();
};

// The expansion of one step's cost-to-go Q(dx, du, dtheta) (eqs. 12-14), first and second order.
template <class Model>
struct QExpansion {
  using State = typename Model::State;
  using Control = typename Model::Control;
  State Qx;
  Control Qu;
  typename Model::StateMatrix Qxx;
  typename Model::ControlMatrix Quu;
  Eigen::Matrix<double, Model::kControlDim, Model::kStateDim> Qux;
  State Qxtheta;
  Control Qutheta;
  double Qtheta = 0.0;
  double Qthetatheta = 0.0;
};

// The merit change the backward pass predicts for a step of size alpha (negative: a decrease).
struct ExpectedDecrease {
  double linear = 0.0;
  double quadratic = 0.0;

  double At(double alpha) const { return alpha * linear + alpha * alpha * quadratic; }
  ExpectedDecrease& operator+=(const ExpectedDecrease& other) {
    linear += other.linear;
    quadratic += other.quadratic;
    return *this;
  }
};

// What a segment's backward pass reads and writes besides the value: the step counts, weights and
// bounds, and the segment's slices of the iterate (in) and of the gains (out).
template <class Model>
struct SegmentPass {
  using Control = typename Model::Control;
  using State = typename Model::State;
  using Gain = Eigen::Matrix<double, Model::kControlDim, Model::kStateDim>;
  int steps = 0;
  double dt_s = 0.0;
  double inv_steps = 0.0;
  double regularization = 0.0;  // rho_mu, added to Quu and S (eq. 17)
  bool second_order = false;    // full DDP (the dynamics' curvature) or Gauss-Newton
  // The path cost's derivatives at nodes 1..steps (PathCost::AddSegment), where it has one that
  // is not zero along the segment.
  const State* path_gradients = nullptr;
  const typename Model::StateMatrix* path_hessians = nullptr;
  const State* xs = nullptr;
  const Control* us = nullptr;
  const State* xdots = nullptr;  // F(x_k, u_k)
  Control* ks = nullptr;         // out: feedforward
  Gain* Ks = nullptr;            // out: feedback on the state
  Control* K_thetas = nullptr;   // out: feedback on the duration step
};

}  // namespace mspddp::ddp
