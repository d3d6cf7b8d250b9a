#pragma once

// What a vehicle model must provide for the solver: the solver is written against this concept
// alone, so a second model (3D, wind) is a new file with these members and nothing else.

#include <Eigen/Core>
#include <concepts>

namespace mspddp {

// A model of a vehicle's continuous-time dynamics xdot = F(x, u), flown by forward Euler.
//   kStateDim, kControlDim                    the sizes, and the Eigen types below of those sizes
//   Derivative(x, u)                          xdot = F(x, u)
//   Jacobians(x, u, xdot, &F_x, &F_u)         given the xdot already computed for (x, u)
//   AddHessianContraction(x, u, xdot, lambda, &H_xx, &H_xu, &H_uu)
//                                              adds sum_i lambda_i d2F_i (full, second-order DDP)
//   Difference(a, b)                          a - b on the state manifold (angles wrapped)
//   SteadyTurnControl(from, to, duration_s, loops)  a constant control for the first iterate
// Optional faster forms of what the solver otherwise builds from these (core/model_hooks.h):
// Model::LinearStep, Model::Rollout, Model::PathGuess, and a SegmentBackward<Model>
// specialisation (a whole segment's backward pass).
template <class M>
concept VehicleModel = requires(const M model, const typename M::State x,
                                const typename M::Control u, typename M::StateMatrix* state_matrix,
                                typename M::InputMatrix* input_matrix,
                                typename M::ControlMatrix* control_matrix, double duration_s,
                                int loops) {
  { M::kStateDim } -> std::convertible_to<int>;
  { M::kControlDim } -> std::convertible_to<int>;
  requires std::same_as<typename M::State, Eigen::Matrix<double, M::kStateDim, 1>>;
  requires std::same_as<typename M::Control, Eigen::Matrix<double, M::kControlDim, 1>>;
  requires std::same_as<typename M::StateMatrix, Eigen::Matrix<double, M::kStateDim, M::kStateDim>>;
  requires std::same_as<typename M::InputMatrix,
                        Eigen::Matrix<double, M::kStateDim, M::kControlDim>>;
  requires std::same_as<typename M::ControlMatrix,
                        Eigen::Matrix<double, M::kControlDim, M::kControlDim>>;
  { model.Derivative(x, u) } -> std::same_as<typename M::State>;
  model.Jacobians(x, u, x, state_matrix, input_matrix);
  model.AddHessianContraction(x, u, x, x, state_matrix, input_matrix, control_matrix);
  { model.Difference(x, x) } -> std::same_as<typename M::State>;
  { model.SteadyTurnControl(x, x, duration_s, loops) } -> std::same_as<typename M::Control>;
};

}  // namespace mspddp
