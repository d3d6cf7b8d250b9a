#pragma once

// The backward pass (eqs. 12-17) over a block's segments, last to first, with each segment's
// duration theta_j as its parameter, minimised at the segment's node (Remark 1). Each phase is
// its own function: one step's Q expansion (ExpandStep), the box QP and the value one step earlier
// (StepBack), a segment (BackwardSegment, or the model's own SegmentBackward), the duration at the
// node (SolveDuration), and the block (BackwardBlock).

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/box_qp.h"
#include "core/ddp/blocks.h"
#include "core/ddp/value.h"
#include "core/ddp/workspace.h"
#include "core/model_hooks.h"
#include "core/problem.h"

namespace mspddp::ddp {

// A factorisation that failed (Quu + rho I or G + rho_nu not positive definite, or a value that is
// not finite). Code only: a status without a message allocates nothing, and it happens in the
// iteration (far from a minimum), where the caller raises the regularisation.
inline absl::Status NotPositiveDefinite() {
  return absl::Status(absl::StatusCode::kFailedPrecondition, "");
}

// The expansion of step k's cost-to-go (eqs. 12-14) from the value at step k + 1, `next`, with
// `step` linearised at (x, u, xdot): f = x + F(x, u) theta / N, running cost
// 1/2 (u^T R u + e^T Q_s e) theta / N. With second_order, the dynamics' Hessians contracted with
// the value gradient (full DDP); without, Gauss-Newton.
template <class Model, class LinearStep>
QExpansion<Model> ExpandStep(const Problem<Model>& problem, const Segment<Model>& segment,
                             const LinearStep& step, const typename Model::State& x,
                             const typename Model::Control& u, const typename Model::State& xdot,
                             const ValueExpansion<Model>& next, double dt_s, double inv_steps,
                             bool second_order) {
  using State = typename Model::State;
  using Control = typename Model::Control;
  const State& s = next.s;
  const auto& S = next.S;
  const auto& M = next.M;
  const State gamma = xdot * inv_steps;  // f_theta: d x_{k+1} / d theta
  const Control Ru = problem.control_weight.cwiseProduct(u);
  const typename Model::InputMatrix Sbeta = step.TimesBeta(S);
  const State Sgamma = S * gamma;
  const State SgammaM = Sgamma + M.transpose();
  QExpansion<Model> q;
  double ltheta = 0.5 * u.dot(Ru) * inv_steps;
  q.Qx = step.PhiTransposeTimes(s);
  q.Qu = Ru * dt_s + step.BetaTransposeTimes(s);
  q.Qxx = step.Congruence(S);
  q.Quu = (problem.control_weight * dt_s).asDiagonal();
  q.Quu += step.BetaTransposeTimes(Sbeta);
  q.Qux = step.PhiTransposeTimes(Sbeta).transpose();
  q.Qxtheta = step.PhiTransposeTimes(SgammaM);
  q.Qutheta = Ru * inv_steps + step.BetaTransposeTimes(SgammaM);
  q.Qthetatheta = next.G + gamma.dot(Sgamma) + 2.0 * M.dot(gamma);
  if ((problem.state_weight.array() != 0.0).any()) {
    const State e = problem.model.Difference(x, segment.target);
    const State Qe = problem.state_weight.cwiseProduct(e);
    q.Qx += Qe * dt_s;
    q.Qxx.diagonal() += problem.state_weight * dt_s;
    q.Qxtheta += Qe * inv_steps;
    ltheta += 0.5 * e.dot(Qe) * inv_steps;
  }
  q.Qtheta = ltheta + gamma.dot(s) + next.g;
  if (second_order) {
    // lambda^T d2f with f = x + F theta / N: the Hessians of F times dt (the contraction is
    // linear in lambda, so dt goes in there), and d2f/dx dtheta = F_x / N. The sums start at
    // -0.0, which adds nothing, so that the entries the model leaves alone compile away.
    auto h_xx = Model::StateMatrix::Constant(-0.0).eval();
    auto h_xu = Model::InputMatrix::Constant(-0.0).eval();
    auto h_uu = Model::ControlMatrix::Constant(-0.0).eval();
    problem.model.AddHessianContraction(x, u, xdot, s * dt_s, &h_xx, &h_xu, &h_uu);
    q.Qxx += h_xx;
    q.Qux += h_xu.transpose();
    q.Quu += h_uu;
    q.Qxtheta += step.FxTransposeTimes(s) * inv_steps;
    q.Qutheta += step.FuTransposeTimes(s) * inv_steps;
  }
  return q;
}

// S = Qxx - K^T CK from the upper triangles, so that S stays exactly symmetric (LinearStep's
// products assume it is).
template <class StateMatrix, class Gain>
StateMatrix SymmetricDowndate(const StateMatrix& Qxx, const Gain& K, const Gain& CK) {
  StateMatrix S;
  for (int c = 0; c < S.cols(); ++c) {
    for (int r = 0; r <= c; ++r) {
      double value = Qxx(r, c);
      for (int a = 0; a < K.rows(); ++a) value -= K(a, r) * CK(a, c);
      S(r, c) = value;
      S(c, r) = value;
    }
  }
  return S;
}

// Step k's box QP (the control limits) on Q and the value at step k: the gains go to k, K,
// K_theta. NotPositiveDefinite when Quu + rho I is not.
template <class Model>
absl::Status StepBack(const Problem<Model>& problem, const QExpansion<Model>& q,
                      const typename Model::Control& u, double rho, BoxQp<Model::kControlDim>* qp,
                      typename Model::Control* k_out, typename SegmentPass<Model>::Gain* K_out,
                      typename Model::Control* K_theta_out, ValueExpansion<Model>* value,
                      ExpectedDecrease* expected) {
  using Control = typename Model::Control;
  using ControlMatrix = typename Model::ControlMatrix;
  using Gain = typename SegmentPass<Model>::Gain;
  const ControlMatrix Quu_reg = q.Quu + rho * ControlMatrix::Identity();
  if (!qp->Solve(Quu_reg, q.Qu, problem.control_min - u, problem.control_max - u)) {
    return NotPositiveDefinite();
  }
  const Control& kff = qp->x;
  const Gain K = -qp->free_inverse * q.Qux;
  const Control Ktheta = -qp->free_inverse * q.Qutheta;
  *k_out = kff;
  *K_out = K;
  *K_theta_out = Ktheta;
  const Control Quu_kff = q.Quu * kff;
  expected->linear += kff.dot(q.Qu);
  expected->quadratic += 0.5 * kff.dot(Quu_kff);

  // Value update, exact for a clamped (non-stationary) feedforward:
  //   s = Qx + K^T (Quu kff + Qu) + Qux^T kff,  g likewise,
  //   S = Qxx + K^T Quu K + K^T Qux + Qux^T K = Qxx - K^T C K,  M and G likewise,
  // with C = Quu + 2 rho I, since K = -H_F^-1 Qux and Ktheta = -H_F^-1 Qutheta on the QP's
  // free set F (H = Quu + rho I) and K, Ktheta vanish on the clamped controls.
  const Control kff_step = Quu_kff + q.Qu;
  const ControlMatrix C = q.Quu + 2.0 * rho * ControlMatrix::Identity();
  const Gain CK = C * K;
  const Control CKtheta = C * Ktheta;
  value->s = q.Qx + K.transpose() * kff_step + q.Qux.transpose() * kff;
  value->S = SymmetricDowndate(q.Qxx, K, CK);
  value->S.diagonal().array() += rho;  // eq. 17
  value->M = (q.Qxtheta - CK.transpose() * Ktheta).transpose();
  value->g = q.Qtheta + Ktheta.dot(kff_step) + q.Qutheta.dot(kff);
  value->G = q.Qthetatheta - Ktheta.dot(CKtheta);
  return absl::OkStatus();
}

// A segment's steps, last to first: from the value at its end to the value at its start.
template <class Model>
absl::Status BackwardSegment(const Problem<Model>& problem, const Segment<Model>& segment,
                             const SegmentPass<Model>& pass, ValueExpansion<Model>* value,
                             ExpectedDecrease* expected) {
  if constexpr (SegmentBackward<Model>::kAvailable) {
    if ((problem.state_weight.array() == 0.0).all() &&
        (pass.path_gradients == nullptr || SegmentBackward<Model>::kTakesPathCost) &&
        SegmentBackward<Model>::Applies(*value)) {
      return SegmentBackward<Model>::Run(problem, pass, value, expected) ? absl::OkStatus()
                                                                         : NotPositiveDefinite();
    }
  }
  typename LinearStepOf<Model>::type step(problem.model, pass.dt_s);
  BoxQp<Model::kControlDim> qp;
  for (int k = pass.steps - 1; k >= 0; --k) {
    step.Linearize(pass.xs[k], pass.us[k], pass.xdots[k]);
    QExpansion<Model> q = ExpandStep(problem, segment, step, pass.xs[k], pass.us[k], pass.xdots[k],
                                     *value, pass.dt_s, pass.inv_steps, pass.second_order);
    if (pass.path_gradients != nullptr && k > 0) {
      q.Qx += pass.path_gradients[k - 1];
      q.Qxx += pass.path_hessians[k - 1];
    }
    if (absl::Status status =
            StepBack(problem, q, pass.us[k], pass.regularization, &qp, &pass.ks[k], &pass.Ks[k],
                     &pass.K_thetas[k], value, expected);
        !status.ok()) {
      return status;
    }
  }
  return absl::OkStatus();
}

// At segment j's node: the duration step (clamped to its bounds), and the value in the shooting
// state alone once the duration is minimised out, for the previous segment.
template <class Model>
absl::Status SolveDuration(const Segment<Model>& segment, double theta_s, double regularization,
                           const ValueExpansion<Model>& value, int j, Workspace<Model>* ws,
                           ExpectedDecrease* expected) {
  using StateRow = typename Workspace<Model>::StateRow;
  const double g = value.g, G = value.G;
  const auto& s = value.s;
  const auto& S = value.S;
  const StateRow& M = value.M;
  ws->node_gradient[j] = g;
  double k_theta = 0.0;
  StateRow K_theta = StateRow::Zero();
  if (segment.duration_free) {
    const double G_reg = G + regularization;
    if (!(G_reg > 0.0)) return NotPositiveDefinite();
    k_theta = -g / G_reg;
    const double lo = segment.min_duration_s - theta_s, hi = segment.max_duration_s - theta_s;
    if (k_theta <= lo || k_theta >= hi) {
      k_theta = std::clamp(k_theta, lo, hi);  // at a bound: no feedback on the duration
    } else {
      K_theta = -M / G_reg;
    }
    expected->linear += k_theta * g;
    expected->quadratic += 0.5 * G * k_theta * k_theta;
  }
  ws->node_k_theta[j] = k_theta;
  ws->node_K_theta[j] = K_theta;
  NodeValue<Model>& node = ws->node_value[j];
  node.s = s + M.transpose() * k_theta + K_theta.transpose() * (g + G * k_theta);
  node.S =
      S + M.transpose() * K_theta + K_theta.transpose() * M + G * K_theta.transpose() * K_theta;
  return absl::OkStatus();
}

// The block's backward pass at ws->current: every gain, and the predicted merit change.
template <class Model>
absl::StatusOr<ExpectedDecrease> BackwardBlock(const Problem<Model>& problem, const Block& block,
                                               bool second_order, Workspace<Model>* ws) {
  const bool continuous = problem.shooting == ShootingMode::kContinuous;
  const Iterate<Model>& current = ws->current;
  ExpectedDecrease expected;
  for (int j = block.end - 1; j >= block.first; --j) {
    const Segment<Model>& segment = problem.segments[j];
    // Terminal expansion at the segment's end: its waypoint penalty, its further end cost, the
    // time cost's slope in the duration, and in the continuous mode the next segment's value
    // reached through the gap d (delta s = delta x_end + d).
    const int sx = ws->layout.state_offset[j], su = ws->layout.control_offset[j];
    ValueExpansion<Model> value;
    value.s =
        segment.endpoint_weight.cwiseProduct(current.end_defects[j]) + segment.endpoint_multiplier;
    value.S = segment.endpoint_weight.asDiagonal();
    value.g = problem.time_weight;
    if (segment.end_cost != nullptr) {
      segment.end_cost->Add(current.xs[sx + segment.steps], &value.s, &value.S);
    }
    // The path cost's derivatives at every node, ahead of the sweep; one zero along the whole
    // segment is left out (and the fast pass can run).
    bool path_active = false;
    if (segment.path_cost != nullptr) {
      ws->path_gradients.assign(segment.steps, Model::State::Zero());
      ws->path_hessians.assign(segment.steps, Model::StateMatrix::Zero());
      segment.path_cost->AddSegment(current.xs.data() + sx + 1, segment.steps,
                                    ws->path_gradients.data(), ws->path_hessians.data(),
                                    &path_active);
    }
    if (path_active) {
      value.s += ws->path_gradients[segment.steps - 1];
      value.S += ws->path_hessians[segment.steps - 1];
    }
    if (continuous && j + 1 < block.end) {
      const NodeValue<Model>& next = ws->node_value[j + 1];
      value.s += next.s + next.S * current.gaps[j + 1];
      value.S += next.S;
    }
    SegmentPass<Model> pass;
    pass.steps = segment.steps;
    pass.inv_steps = 1.0 / segment.steps;
    pass.dt_s = current.durations_s[j] * pass.inv_steps;
    pass.regularization = block.regularization;
    pass.second_order = second_order;
    pass.path_gradients = path_active ? ws->path_gradients.data() : nullptr;
    pass.path_hessians = path_active ? ws->path_hessians.data() : nullptr;
    pass.xs = current.xs.data() + sx;
    pass.us = current.us.data() + su;
    pass.xdots = current.xdots.data() + su;
    pass.ks = ws->k.data() + su;
    pass.Ks = ws->K.data() + su;
    pass.K_thetas = ws->K_theta.data() + su;
    if (absl::Status status = BackwardSegment(problem, segment, pass, &value, &expected);
        !status.ok()) {
      return status;
    }
    if (!std::isfinite(value.g) || !std::isfinite(value.G) || !value.s.allFinite()) {
      return NotPositiveDefinite();
    }
    if (absl::Status status = SolveDuration(segment, current.durations_s[j],
                                            block.duration_regularization, value, j, ws, &expected);
        !status.ok()) {
      return status;
    }
  }
  return expected;
}

}  // namespace mspddp::ddp
