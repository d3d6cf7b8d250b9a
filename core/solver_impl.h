#pragma once

// The MSPDDP solver (paper section 4), templated on the model so that every per-step call is
// inlined. Include this only where Solver<Model> is instantiated for a new model (solver.cc does
// it for PlanarUav); everyone else includes core/solver.h.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/box_qp.h"
#include "core/solver.h"

namespace mspddp {

// One iterate: every state, control and duration, plus the costs it was evaluated at.
template <class Model>
struct Iterate {
  using State = typename Model::State;
  using Control = typename Model::Control;
  std::vector<State> xs;     // segment j's states at [state_offset[j], state_offset[j] + N_j]
  std::vector<Control> us;   // segment j's controls at [control_offset[j], ... + N_j)
  std::vector<State> xdots;  // F(x_k, u_k), kept for the derivatives
  std::vector<double> durations_s;
  std::vector<State> end_defects;  // x_{j,N} - target_j
  std::vector<State> gaps;         // x_{j-1,N} - s_j at each shooting node (continuous mode)
  std::vector<double> segment_costs;
  double cost = 0.0;
  double merit = 0.0;
  double max_defect = 0.0;
};

template <class Model>
class SolverWorkspace {
 public:
  static constexpr int kNx = Model::kStateDim;
  static constexpr int kNu = Model::kControlDim;
  using State = typename Model::State;
  using Control = typename Model::Control;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;
  using ControlMatrix = typename Model::ControlMatrix;
  using Gain = Eigen::Matrix<double, kNu, kNx>;
  using StateRow = Eigen::Matrix<double, 1, kNx>;

  absl::Status Solve(const Problem<Model>& problem, const SolveOptions& options,
                     Result<Model>* result);

 private:
  void SolveOnce(const Problem<Model>& problem, const SolveOptions& options, Result<Model>* result);
  double ElapsedMs() const;
  // The value function's expansion at a shooting node, passed to the previous segment's end.
  struct NodeValue {
    State s = State::Zero();
    StateMatrix S = StateMatrix::Zero();
  };

  void Resize(const Problem<Model>& problem);
  void InitialIterate(const Problem<Model>& problem, Iterate<Model>* it) const;
  bool BackwardPass(const Problem<Model>& problem, bool second_order);
  void BackwardSegment(const Problem<Model>& problem, bool second_order, int j, State* s,
                       StateMatrix* S, StateRow* M, double* g, double* G);
  bool SolveDuration(const Problem<Model>& problem, int j, const State& s, const StateMatrix& S,
                     const StateRow& M, double g, double G);
  void RolloutSegment(const Problem<Model>& problem, int j, double alpha,
                      Iterate<Model>* out) const;
  void ForwardPass(const Problem<Model>& problem, double alpha, Iterate<Model>* out) const;
  void CopySegment(const Problem<Model>& problem, int j, const Iterate<Model>& from,
                   Iterate<Model>* to) const;
  double LineSearch(const Problem<Model>& problem, const SolveOptions& options,
                    bool* every_segment);
  void EvaluateSegment(const Problem<Model>& problem, int j, Iterate<Model>* it) const;
  void Summarize(Iterate<Model>* it) const;
  void Evaluate(const Problem<Model>& problem, Iterate<Model>* it) const;
  double StepNorm() const;
  void RaiseMeritWeight(const Problem<Model>& problem);
  void FillResult(const Problem<Model>& problem, Result<Model>* result) const;

  const Model* model_ = nullptr;
  std::vector<int> state_offset_, control_offset_;
  Iterate<Model> current_, trial_;
  std::vector<Control> k_;              // feedforward
  std::vector<Gain> K_;                 // feedback on the state
  std::vector<Control> K_theta_;        // feedback on the segment's duration step
  std::vector<double> node_k_theta_;    // duration step at each segment's node
  std::vector<StateRow> node_K_theta_;  // its feedback on the shooting state's step
  std::vector<double> node_gradient_;   // dJ/dtheta_j
  std::vector<NodeValue> node_value_;
  std::chrono::steady_clock::time_point started_;
  std::vector<int> loops_;    // extra full turns in each segment's initial guess
  int iteration_offset_ = 0;  // iterations of earlier attempts, so progress keeps counting up
  Result<Model> retry_result_;
  double merit_weight_ = 0.0;
  double regularization_ = 0.0;           // rho_mu, adapted
  double duration_regularization_ = 0.0;  // rho_nu, adapted alongside
  double expected_decrease_ = 0.0;
};

template <class Model>
void SolverWorkspace<Model>::Resize(const Problem<Model>& problem) {
  const int segments = static_cast<int>(problem.segments.size());
  state_offset_.resize(segments);
  control_offset_.resize(segments);
  int states = 0, controls = 0;
  for (int j = 0; j < segments; ++j) {
    state_offset_[j] = states;
    control_offset_[j] = controls;
    states += problem.segments[j].steps + 1;
    controls += problem.segments[j].steps;
  }
  for (Iterate<Model>* it : {&current_, &trial_}) {
    it->xs.resize(states);
    it->us.resize(controls);
    it->xdots.resize(controls);
    it->durations_s.resize(segments);
    it->end_defects.resize(segments);
    it->gaps.resize(segments);
    it->segment_costs.resize(segments);
  }
  k_.resize(controls);
  K_.resize(controls);
  K_theta_.resize(controls);
  node_k_theta_.resize(segments);
  node_K_theta_.resize(segments);
  node_gradient_.resize(segments);
  node_value_.resize(segments);
}

// Rolls out controls (zero or given) from each segment's initial shooting state: the start for the
// first, the previous waypoint for the others.
template <class Model>
void SolverWorkspace<Model>::InitialIterate(const Problem<Model>& problem,
                                            Iterate<Model>* it) const {
  const int segments = static_cast<int>(problem.segments.size());
  for (int j = 0; j < segments; ++j) {
    const Segment<Model>& segment = problem.segments[j];
    it->durations_s[j] = segment.initial_duration_s;
    const double dt_s = segment.initial_duration_s / segment.steps;
    const State segment_start = j == 0 ? problem.start : problem.segments[j - 1].target;
    State x = segment_start;
    for (int k = 0; k < segment.steps; ++k) {
      const int ku = control_offset_[j] + k;
      Control u = problem.initial_controls.empty() ? Control::Zero() : problem.initial_controls[ku];
      if (problem.initial_controls.empty() && problem.initial_guess == InitialGuess::kSteadyTurn) {
        u = model_->SteadyTurnControl(segment_start, segment.target, segment.initial_duration_s,
                                      loops_[j]);
      }
      u = u.cwiseMax(problem.control_min).cwiseMin(problem.control_max);
      it->xs[state_offset_[j] + k] = x;
      it->us[ku] = u;
      it->xdots[ku] = model_->Derivative(x, u);
      x += it->xdots[ku] * dt_s;
    }
    it->xs[state_offset_[j] + segment.steps] = x;
  }
  Evaluate(problem, it);
}

// Segment j's share of the cost (eq. 21, the running part weighted by dt) and its defects.
template <class Model>
void SolverWorkspace<Model>::EvaluateSegment(const Problem<Model>& problem, int j,
                                             Iterate<Model>* it) const {
  const Segment<Model>& segment = problem.segments[j];
  const bool state_cost = (problem.state_weight.array() != 0.0).any();
  double running = 0.0;
  for (int k = 0; k < segment.steps; ++k) {
    const Control& u = it->us[control_offset_[j] + k];
    running += u.dot(problem.control_weight.cwiseProduct(u));
    if (state_cost) {
      const State e = model_->Difference(it->xs[state_offset_[j] + k], segment.target);
      running += e.dot(problem.state_weight.cwiseProduct(e));
    }
  }
  const State& end = it->xs[state_offset_[j] + segment.steps];
  State& defect = it->end_defects[j];
  defect = model_->Difference(end, segment.target);
  it->segment_costs[j] = 0.5 * running * it->durations_s[j] / segment.steps +
                         0.5 * defect.dot(segment.endpoint_weight.cwiseProduct(defect));
  if (problem.shooting == ShootingMode::kContinuous && j > 0) {
    it->gaps[j] = model_->Difference(it->xs[state_offset_[j] - 1], it->xs[state_offset_[j]]);
  } else {
    it->gaps[j].setZero();
  }
}

// Totals of an iterate whose segments are evaluated: cost, merit (eq. 18), largest defect.
template <class Model>
void SolverWorkspace<Model>::Summarize(Iterate<Model>* it) const {
  double cost = 0.0, gap_norm = 0.0, max_defect = 0.0;
  for (size_t j = 0; j < it->segment_costs.size(); ++j) {
    cost += it->segment_costs[j];
    gap_norm += it->gaps[j].template lpNorm<1>();
    max_defect = std::max({max_defect, it->end_defects[j].template lpNorm<Eigen::Infinity>(),
                           it->gaps[j].template lpNorm<Eigen::Infinity>()});
  }
  it->cost = cost;
  it->merit = cost + merit_weight_ * gap_norm;
  it->max_defect = max_defect;
}

template <class Model>
void SolverWorkspace<Model>::Evaluate(const Problem<Model>& problem, Iterate<Model>* it) const {
  for (int j = 0; j < static_cast<int>(problem.segments.size()); ++j) {
    EvaluateSegment(problem, j, it);
  }
  Summarize(it);
}

// Eqs. 12-16 over every segment, last to first, with the duration theta_j as the segment's
// parameter (Remark 1). False when a factorisation fails (the caller raises the regularisation).
template <class Model>
bool SolverWorkspace<Model>::BackwardPass(const Problem<Model>& problem, bool second_order) {
  const bool continuous = problem.shooting == ShootingMode::kContinuous;
  expected_decrease_ = 0.0;
  for (int j = static_cast<int>(problem.segments.size()) - 1; j >= 0; --j) {
    const Segment<Model>& segment = problem.segments[j];
    // Terminal expansion at the segment's end: its waypoint penalty, and in the continuous mode
    // the next segment's value reached through the gap d (delta s = delta x_end + d).
    const State& e = current_.end_defects[j];
    State s = segment.endpoint_weight.cwiseProduct(e);
    StateMatrix S = segment.endpoint_weight.asDiagonal();
    if (continuous && j + 1 < static_cast<int>(problem.segments.size())) {
      const NodeValue& next = node_value_[j + 1];
      s += next.s + next.S * current_.gaps[j + 1];
      S += next.S;
    }
    StateRow M = StateRow::Zero();
    double g = 0.0, G = 0.0;
    BackwardSegment(problem, second_order, j, &s, &S, &M, &g, &G);
    if (!std::isfinite(g) || !std::isfinite(G) || !s.allFinite()) return false;
    if (!SolveDuration(problem, j, s, S, M, g, G)) return false;
  }
  return true;
}

template <class Model>
void SolverWorkspace<Model>::BackwardSegment(const Problem<Model>& problem, bool second_order,
                                             int j, State* s_io, StateMatrix* S_io, StateRow* M_io,
                                             double* g_io, double* G_io) {
  const Segment<Model>& segment = problem.segments[j];
  const double theta_s = current_.durations_s[j];
  const double inv_steps = 1.0 / segment.steps;
  const double dt_s = theta_s * inv_steps;
  const bool state_cost = (problem.state_weight.array() != 0.0).any();
  const Control R = problem.control_weight;
  State s = *s_io;
  StateMatrix S = *S_io;
  StateRow M = *M_io;
  double g = *g_io, G = *G_io;
  const ControlMatrix luu = (R * dt_s).asDiagonal();
  BoxQp<kNu> qp;
  for (int k = segment.steps - 1; k >= 0; --k) {
    const int ku = control_offset_[j] + k;
    const State& x = current_.xs[state_offset_[j] + k];
    const Control& u = current_.us[ku];
    const State& xdot = current_.xdots[ku];
    StateMatrix f_x;
    InputMatrix f_u;
    model_->Jacobians(x, u, xdot, &f_x, &f_u);
    const StateMatrix Phi = StateMatrix::Identity() + f_x * dt_s;
    const InputMatrix beta = f_u * dt_s;
    const State gamma = xdot * inv_steps;  // f_theta: d x_{k+1} / d theta

    const Control Ru = R.cwiseProduct(u);
    State lx = State::Zero(), lxtheta = State::Zero();
    StateMatrix lxx = StateMatrix::Zero();
    double ltheta = 0.5 * u.dot(Ru) * inv_steps;
    if (state_cost) {
      const State e = model_->Difference(x, segment.target);
      const State Qe = problem.state_weight.cwiseProduct(e);
      lx = Qe * dt_s;
      lxx = (problem.state_weight * dt_s).asDiagonal();
      lxtheta = Qe * inv_steps;
      ltheta += 0.5 * e.dot(Qe) * inv_steps;
    }

    const StateMatrix SPhi = S * Phi;
    const InputMatrix Sbeta = S * beta;
    const State SgammaM = S * gamma + M.transpose();
    const State Qx = lx + Phi.transpose() * s;
    const Control Qu = Ru * dt_s + beta.transpose() * s;
    const double Qtheta = ltheta + gamma.dot(s) + g;
    StateMatrix Qxx = lxx + Phi.transpose() * SPhi;
    ControlMatrix Quu = luu + beta.transpose() * Sbeta;
    Gain Qux = beta.transpose() * SPhi;
    State Qxtheta = lxtheta + Phi.transpose() * SgammaM;
    Control Qutheta = Ru * inv_steps + beta.transpose() * SgammaM;
    const double Qthetatheta = G + gamma.dot(S * gamma) + 2.0 * M.dot(gamma);
    if (second_order) {
      // lambda^T d2f with f = x + F theta / N: the Hessians of F times dt, and d2f/dx dtheta = F_x
      // / N.
      StateMatrix h_xx = StateMatrix::Zero();
      InputMatrix h_xu = InputMatrix::Zero();
      ControlMatrix h_uu = ControlMatrix::Zero();
      model_->AddHessianContraction(x, u, xdot, s, &h_xx, &h_xu, &h_uu);
      Qxx += h_xx * dt_s;
      Qux += h_xu.transpose() * dt_s;
      Quu += h_uu * dt_s;
      Qxtheta += f_x.transpose() * s * inv_steps;
      Qutheta += f_u.transpose() * s * inv_steps;
    }

    const ControlMatrix Quu_reg = Quu + regularization_ * ControlMatrix::Identity();
    if (!qp.Solve(Quu_reg, Qu, problem.control_min - u, problem.control_max - u)) {
      *g_io = std::numeric_limits<double>::quiet_NaN();  // signals the failed factorisation
      return;
    }
    const Control& kff = qp.x;
    const Gain K = -qp.free_inverse * Qux;
    const Control Ktheta = -qp.free_inverse * Qutheta;
    k_[ku] = kff;
    K_[ku] = K;
    K_theta_[ku] = Ktheta;
    expected_decrease_ += kff.dot(Qu) + 0.5 * kff.dot(Quu * kff);

    // Value update, exact for a clamped (non-stationary) feedforward.
    const Gain QuuK = Quu * K;
    const Control QuuKtheta = Quu * Ktheta;
    s = Qx + K.transpose() * (Quu * kff + Qu) + Qux.transpose() * kff;
    S = Qxx + K.transpose() * QuuK + K.transpose() * Qux + Qux.transpose() * K;
    S = 0.5 * (S + S.transpose()).eval();
    S.diagonal().array() += regularization_;  // eq. 17
    M = (Qxtheta + K.transpose() * (QuuKtheta + Qutheta) + Qux.transpose() * Ktheta).transpose();
    g = Qtheta + Ktheta.dot(Quu * kff + Qu) + Qutheta.dot(kff);
    G = Qthetatheta + Ktheta.dot(QuuKtheta) + 2.0 * Ktheta.dot(Qutheta);
  }
  *s_io = s;
  *S_io = S;
  *M_io = M;
  *g_io = g;
  *G_io = G;
}

// At the segment's node: the duration step (clamped to its bounds), and the value function in the
// shooting state alone once the duration is minimised out, for the previous segment.
template <class Model>
bool SolverWorkspace<Model>::SolveDuration(const Problem<Model>& problem, int j, const State& s,
                                           const StateMatrix& S, const StateRow& M, double g,
                                           double G) {
  const Segment<Model>& segment = problem.segments[j];
  node_gradient_[j] = g;
  double k_theta = 0.0;
  StateRow K_theta = StateRow::Zero();
  if (segment.duration_free) {
    const double G_reg = G + duration_regularization_;
    if (!(G_reg > 0.0)) return false;
    const double theta_s = current_.durations_s[j];
    k_theta = -g / G_reg;
    const double lo = segment.min_duration_s - theta_s, hi = segment.max_duration_s - theta_s;
    if (k_theta <= lo || k_theta >= hi) {
      k_theta = std::clamp(k_theta, lo, hi);  // at a bound: no feedback on the duration
    } else {
      K_theta = -M / G_reg;
    }
    expected_decrease_ += k_theta * g + 0.5 * G * k_theta * k_theta;
  }
  node_k_theta_[j] = k_theta;
  node_K_theta_[j] = K_theta;
  NodeValue& node = node_value_[j];
  node.s = s + M.transpose() * k_theta + K_theta.transpose() * (g + G * k_theta);
  node.S =
      S + M.transpose() * K_theta + K_theta.transpose() * M + G * K_theta.transpose() * K_theta;
  return true;
}

// The nonlinear rollout of segment j for a step of size alpha: the duration first (at its node),
// then the controls with their feedback on the state and duration steps. In the continuous mode
// the segment starts a fraction (1 - alpha) of its gap away from the previous segment's new end,
// so alpha = 1 closes every gap.
template <class Model>
void SolverWorkspace<Model>::RolloutSegment(const Problem<Model>& problem, int j, double alpha,
                                            Iterate<Model>* out) const {
  const Segment<Model>& segment = problem.segments[j];
  const int sx = state_offset_[j];
  State x = current_.xs[sx];
  if (problem.shooting == ShootingMode::kContinuous && j > 0) {
    x = out->xs[sx - 1] - (1.0 - alpha) * current_.gaps[j];
  }
  const State dx_node = model_->Difference(x, current_.xs[sx]);
  double theta_s = current_.durations_s[j];
  if (segment.duration_free) {
    theta_s = std::clamp(theta_s + alpha * node_k_theta_[j] + node_K_theta_[j].dot(dx_node),
                         segment.min_duration_s, segment.max_duration_s);
  }
  const double dtheta_s = theta_s - current_.durations_s[j];
  const double dt_s = theta_s / segment.steps;
  out->durations_s[j] = theta_s;
  for (int k = 0; k < segment.steps; ++k) {
    const int ku = control_offset_[j] + k;
    const State dx = x - current_.xs[sx + k];
    Control u = current_.us[ku] + alpha * k_[ku] + K_[ku] * dx + K_theta_[ku] * dtheta_s;
    u = u.cwiseMax(problem.control_min).cwiseMin(problem.control_max);
    out->xs[sx + k] = x;
    out->us[ku] = u;
    out->xdots[ku] = model_->Derivative(x, u);
    x += out->xdots[ku] * dt_s;
  }
  out->xs[sx + segment.steps] = x;
  EvaluateSegment(problem, j, out);
}

template <class Model>
void SolverWorkspace<Model>::ForwardPass(const Problem<Model>& problem, double alpha,
                                         Iterate<Model>* out) const {
  for (int j = 0; j < static_cast<int>(problem.segments.size()); ++j) {
    RolloutSegment(problem, j, alpha, out);
  }
  Summarize(out);
}

// Copies segment j of `from` into `to` (the segment keeps its current iterate).
template <class Model>
void SolverWorkspace<Model>::CopySegment(const Problem<Model>& problem, int j,
                                         const Iterate<Model>& from, Iterate<Model>* to) const {
  const int steps = problem.segments[j].steps;
  std::copy_n(from.xs.begin() + state_offset_[j], steps + 1, to->xs.begin() + state_offset_[j]);
  std::copy_n(from.us.begin() + control_offset_[j], steps, to->us.begin() + control_offset_[j]);
  std::copy_n(from.xdots.begin() + control_offset_[j], steps,
              to->xdots.begin() + control_offset_[j]);
  to->durations_s[j] = from.durations_s[j];
  to->end_defects[j] = from.end_defects[j];
  to->gaps[j] = from.gaps[j];
  to->segment_costs[j] = from.segment_costs[j];
}

// Line search on the merit (eqs. 18-19). In the paper's pinned mode the segments are independent,
// so each takes its own step size: one hard segment does not hold the others back. Returns the
// smallest accepted step size (0 when nothing decreased) and whether every segment decreased.
template <class Model>
double SolverWorkspace<Model>::LineSearch(const Problem<Model>& problem,
                                          const SolveOptions& options, bool* every_segment) {
  *every_segment = true;
  if (problem.shooting == ShootingMode::kContinuous) {
    double alpha = 1.0;
    for (int trial = 0; trial < options.max_line_search_trials; ++trial) {
      ForwardPass(problem, alpha, &trial_);
      if (std::isfinite(trial_.merit) && trial_.merit < current_.merit) return alpha;  // eq. 19
      alpha *= options.line_search_factor;
    }
    *every_segment = false;
    return 0.0;
  }
  double smallest = 1.0;
  bool any = false;
  for (int j = 0; j < static_cast<int>(problem.segments.size()); ++j) {
    double alpha = 1.0;
    bool accepted = false;
    for (int trial = 0; trial < options.max_line_search_trials && !accepted; ++trial) {
      RolloutSegment(problem, j, alpha, &trial_);
      accepted = std::isfinite(trial_.segment_costs[j]) &&
                 trial_.segment_costs[j] < current_.segment_costs[j];
      if (!accepted) alpha *= options.line_search_factor;
    }
    if (accepted) {
      smallest = std::min(smallest, alpha);
      any = true;
    } else {
      CopySegment(problem, j, current_, &trial_);
      *every_segment = false;
    }
  }
  Summarize(&trial_);
  return any ? smallest : 0.0;
}

// The l1 merit is an exact penalty only while its weight exceeds the multipliers of the gap
// constraints (the value gradients at the shooting nodes); below that, closing the gaps can raise
// the merit and the line search stalls. So mu only grows, to twice the largest multiplier.
template <class Model>
void SolverWorkspace<Model>::RaiseMeritWeight(const Problem<Model>& problem) {
  if (problem.shooting != ShootingMode::kContinuous) return;
  double multiplier = 0.0;
  for (size_t j = 1; j < node_value_.size(); ++j) {
    multiplier = std::max(multiplier, node_value_[j].s.template lpNorm<Eigen::Infinity>());
  }
  if (2.0 * multiplier > merit_weight_) {
    merit_weight_ = 2.0 * multiplier;
    Summarize(&current_);
  }
}

// The size of the full step the backward pass proposes: the stopping measure.
template <class Model>
double SolverWorkspace<Model>::StepNorm() const {
  double norm = 0.0;
  for (const Control& k : k_) norm = std::max(norm, k.template lpNorm<Eigen::Infinity>());
  for (double k_theta : node_k_theta_) norm = std::max(norm, std::abs(k_theta));
  for (const State& gap : current_.gaps) {
    norm = std::max(norm, gap.template lpNorm<Eigen::Infinity>());
  }
  return norm;
}

// Solves, and when the optimum found misses a target by more than options.retry_defect (a local
// optimum that turns the short way where the target needs a loop, e.g. a waypoint behind the
// vehicle), solves again from initial guesses looping once left and once right on the segments
// that missed, and keeps the cheapest result.
template <class Model>
absl::Status SolverWorkspace<Model>::Solve(const Problem<Model>& problem,
                                           const SolveOptions& options, Result<Model>* result) {
  started_ = std::chrono::steady_clock::now();
  const int segments = static_cast<int>(problem.segments.size());
  loops_.assign(segments, 0);
  iteration_offset_ = 0;
  SolveOnce(problem, options, result);
  if (!(options.retry_defect > 0.0) || problem.initial_guess != InitialGuess::kSteadyTurn ||
      !problem.initial_controls.empty() || result->status != SolveStatus::kConverged) {
    return absl::OkStatus();
  }
  std::vector<int> missed;
  for (int j = 0; j < segments; ++j) {
    if (result->segments[j].end_defect.template lpNorm<Eigen::Infinity>() > options.retry_defect) {
      missed.push_back(j);
    }
  }
  int total_iterations = result->iterations;
  for (int turn : {1, -1}) {
    if (missed.empty() || result->status == SolveStatus::kStopped) break;
    loops_.assign(segments, 0);
    for (int j : missed) loops_[j] = turn;
    iteration_offset_ = total_iterations;
    SolveOnce(problem, options, &retry_result_);
    total_iterations += retry_result_.iterations;
    const bool better =
        retry_result_.status != SolveStatus::kFailed &&
        (retry_result_.cost < result->cost || result->status == SolveStatus::kFailed);
    if (better || retry_result_.status == SolveStatus::kStopped) std::swap(*result, retry_result_);
  }
  result->iterations = total_iterations;
  result->solve_time_ms = ElapsedMs();
  return absl::OkStatus();
}

template <class Model>
double SolverWorkspace<Model>::ElapsedMs() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_)
      .count();
}

template <class Model>
void SolverWorkspace<Model>::SolveOnce(const Problem<Model>& problem, const SolveOptions& options,
                                       Result<Model>* result) {
  using Clock = std::chrono::steady_clock;
  const auto elapsed_ms = [&] { return ElapsedMs(); };
  model_ = &problem.model;
  merit_weight_ = options.merit_weight;
  regularization_ = options.state_regularization;
  duration_regularization_ = options.duration_regularization;
  Resize(problem);
  InitialIterate(problem, &current_);

  const auto raise_regularization = [&] {
    regularization_ =
        std::max(regularization_ * options.regularization_factor, options.min_regularization);
    duration_regularization_ = std::max(duration_regularization_ * options.regularization_factor,
                                        options.min_regularization);
    return regularization_ <= options.max_regularization;
  };
  SolveStatus status = SolveStatus::kMaxIterations;
  std::string message;
  int iteration = 0;  // accepted steps
  int passes = 0;     // backward passes, bounded by max_iterations as well
  if (!std::isfinite(current_.merit)) {
    status = SolveStatus::kFailed;
    message = "the initial guess evaluates to a non-finite cost";
  }
  while (status == SolveStatus::kMaxIterations && iteration < options.max_iterations &&
         passes < 2 * options.max_iterations) {
    if ((options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed)) ||
        (options.deadline && Clock::now() >= *options.deadline)) {
      status = SolveStatus::kStopped;
      message =
          options.cancel != nullptr && options.cancel->load() ? "cancelled" : "deadline passed";
      break;
    }
    ++passes;
    bool backward_ok = BackwardPass(problem, options.second_order);
    if (!backward_ok && options.second_order && options.gauss_newton_fallback) {
      // Far from a minimum the dynamics' curvature can make the full-DDP Hessian indefinite: take
      // a Gauss-Newton step now, and try full DDP again next time with more regularisation.
      raise_regularization();
      backward_ok = BackwardPass(problem, /*second_order=*/false);
    }
    if (!backward_ok) {
      if (!raise_regularization()) {
        status = SolveStatus::kFailed;
        message = "regularisation limit reached: the Hessian is not positive definite";
      }
      continue;
    }
    RaiseMeritWeight(problem);
    if (StepNorm() < options.tolerance) {
      // Within the tolerance of a minimiser: one last full (Newton) step, not counted as an
      // iteration, makes the answer accurate well past the tolerance where it lowers the merit.
      ForwardPass(problem, 1.0, &trial_);
      if (std::isfinite(trial_.merit) && trial_.merit <= current_.merit) {
        std::swap(current_, trial_);
      }
      status = SolveStatus::kConverged;
      break;
    }
    bool every_segment = false;
    const double alpha = LineSearch(problem, options, &every_segment);
    if (alpha == 0.0) {
      // No decrease left to find at this precision: the iterate is a minimiser.
      if (std::abs(expected_decrease_) < 1e-13 * (1.0 + std::abs(current_.merit))) {
        status = SolveStatus::kConverged;
        message = "no further decrease at machine precision";
      } else if (!raise_regularization()) {
        status = SolveStatus::kFailed;
        message = "line search found no decrease of the merit function";
      }
      continue;
    }
    std::swap(current_, trial_);
    ++iteration;
    if (!every_segment) {
      raise_regularization();
    } else if (alpha >= options.regularization_decrease_min_step) {
      regularization_ =
          std::max(regularization_ / options.regularization_factor, options.min_regularization);
      duration_regularization_ = std::max(duration_regularization_ / options.regularization_factor,
                                          options.min_regularization);
    }
    if (options.on_iteration) {
      options.on_iteration(IterationInfo{iteration_offset_ + iteration, current_.cost,
                                         current_.merit, current_.max_defect, current_.durations_s,
                                         alpha, regularization_, elapsed_ms()});
    }
  }
  if (status == SolveStatus::kMaxIterations) {
    message = absl::StrCat("iteration limit ", options.max_iterations, " reached");
  }
  result->status = status;
  result->message = message;
  result->iterations = iteration;
  FillResult(problem, result);
  result->solve_time_ms = elapsed_ms();
}

template <class Model>
void SolverWorkspace<Model>::FillResult(const Problem<Model>& problem,
                                        Result<Model>* result) const {
  const int segments = static_cast<int>(problem.segments.size());
  result->cost = current_.cost;
  result->merit = current_.merit;
  result->max_defect = current_.max_defect;
  result->segments.resize(segments);
  const int points = problem.TotalSteps() + 1;
  result->times_s.resize(points);
  result->states.resize(points);
  result->controls.resize(points);
  result->segment_of_point.resize(points);
  double t_s = 0.0;
  int point = 0;
  for (int j = 0; j < segments; ++j) {
    const Segment<Model>& segment = problem.segments[j];
    SegmentResult<Model>& out = result->segments[j];
    out.duration_s = current_.durations_s[j];
    out.end_defect = current_.end_defects[j];
    out.start_gap = current_.gaps[j];
    out.cost_gradient_per_s = node_gradient_[j];
    const double dt_s = out.duration_s / segment.steps;
    for (int k = 0; k < segment.steps; ++k, ++point) {
      result->times_s[point] = t_s + k * dt_s;
      result->states[point] = current_.xs[state_offset_[j] + k];
      result->controls[point] = current_.us[control_offset_[j] + k];
      result->segment_of_point[point] = j;
    }
    t_s += out.duration_s;
  }
  result->times_s[point] = t_s;
  result->states[point] = current_.xs.back();
  result->controls[point] = current_.us.back();
  result->segment_of_point[point] = segments - 1;
}

template <class Model>
absl::Status ValidateProblem(const Problem<Model>& problem) {
  const auto finite = [](const auto& v) { return v.allFinite(); };
  if (problem.segments.empty()) return absl::InvalidArgumentError("segments: at least one needed");
  if (!finite(problem.start)) return absl::InvalidArgumentError("start: not finite");
  if (!finite(problem.control_weight) || (problem.control_weight.array() <= 0.0).any()) {
    return absl::InvalidArgumentError("control_weight: must be finite and positive");
  }
  if (!finite(problem.state_weight) || (problem.state_weight.array() < 0.0).any()) {
    return absl::InvalidArgumentError("state_weight: must be finite and non-negative");
  }
  if (problem.control_min.hasNaN() || problem.control_max.hasNaN() ||
      (problem.control_min.array() > problem.control_max.array()).any()) {
    return absl::InvalidArgumentError("control_min/control_max: need control_min <= control_max");
  }
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    const Segment<Model>& segment = problem.segments[j];
    const std::string field = absl::StrCat("segments[", j, "].");
    if (segment.steps < 1) return absl::InvalidArgumentError(field + "steps: must be >= 1");
    if (!finite(segment.target)) return absl::InvalidArgumentError(field + "target: not finite");
    if (!finite(segment.endpoint_weight) || (segment.endpoint_weight.array() < 0.0).any()) {
      return absl::InvalidArgumentError(field + "endpoint_weight: must be finite and >= 0");
    }
    if (!std::isfinite(segment.min_duration_s) || !(segment.min_duration_s > 0.0)) {
      return absl::InvalidArgumentError(field + "min_duration_s: must be finite and positive");
    }
    if (!std::isfinite(segment.max_duration_s) || segment.max_duration_s < segment.min_duration_s) {
      return absl::InvalidArgumentError(field + "max_duration_s: must be >= min_duration_s");
    }
    if (!(segment.initial_duration_s >= segment.min_duration_s &&
          segment.initial_duration_s <= segment.max_duration_s)) {
      return absl::InvalidArgumentError(field + "initial_duration_s: must lie within the bounds");
    }
  }
  if (!problem.initial_controls.empty() &&
      static_cast<int>(problem.initial_controls.size()) != problem.TotalSteps()) {
    return absl::InvalidArgumentError("initial_controls: need one per step, or none");
  }
  return absl::OkStatus();
}

template <class Model>
Solver<Model>::Solver() : workspace_(std::make_unique<SolverWorkspace<Model>>()) {}
template <class Model>
Solver<Model>::~Solver() = default;
template <class Model>
Solver<Model>::Solver(Solver&&) noexcept = default;
template <class Model>
Solver<Model>& Solver<Model>::operator=(Solver&&) noexcept = default;

template <class Model>
absl::Status Solver<Model>::Solve(const Problem<Model>& problem, const SolveOptions& options,
                                  Result<Model>* result) {
  if (absl::Status valid = ValidateProblem(problem); !valid.ok()) return valid;
  if (options.max_iterations < 0 || !(options.tolerance > 0.0) || !(options.merit_weight >= 0.0) ||
      !(options.line_search_factor > 0.0 && options.line_search_factor < 1.0)) {
    return absl::InvalidArgumentError(
        "options: need max_iterations >= 0, tolerance > 0, merit_weight >= 0, "
        "0 < line_search_factor < 1");
  }
  return workspace_->Solve(problem, options, result);
}

template <class Model>
absl::StatusOr<Result<Model>> Solver<Model>::Solve(const Problem<Model>& problem,
                                                   const SolveOptions& options) {
  Result<Model> result;
  if (absl::Status status = Solve(problem, options, &result); !status.ok()) return status;
  return result;
}

}  // namespace mspddp
