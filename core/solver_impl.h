#pragma once

// The MSPDDP solver (paper section 4), templated on the model so that every per-step call is
// inlined. Include this only where Solver<Model> is instantiated for a new model (solver.cc does
// it for PlanarUav); everyone else includes core/solver.h.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/box_qp.h"
#include "core/model_hooks.h"
#include "core/planar_backward.h"  // SegmentBackward<PlanarUav>, before any instantiation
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
  std::vector<int> Missed(const Result<Model>& result, const SolveOptions& options) const;
  bool Retry(const Problem<Model>& problem, const SolveOptions& options, InitialGuess guess,
             int* total_iterations, Result<Model>* result);
  double ElapsedMs() const;
  // The value function's expansion at a shooting node, passed to the previous segment's end.
  struct NodeValue {
    State s = State::Zero();
    StateMatrix S = StateMatrix::Zero();
  };

  void Resize(const Problem<Model>& problem);
  double StartDuration(const Segment<Model>& segment) const;
  void InitialIterate(const Problem<Model>& problem, Iterate<Model>* it) const;
  enum class BlockStatus { kActive, kConverged, kFailed };
  // A block of segments coupled through their shooting states, solved as its own subproblem with
  // its own regularisation (rho_mu, rho_nu) and step size; see InitBlocks.
  struct Block {
    int first = 0;
    int end = 0;  // one past its last segment
    double regularization = 0.0;
    double duration_regularization = 0.0;
    BlockStatus status = BlockStatus::kActive;
    const char* note = nullptr;  // why it failed
    // This iteration's: the backward pass's predicted merit change for step size alpha,
    // alpha * expected_linear + alpha^2 * expected_quadratic, and the line search's state.
    double expected_linear = 0.0;
    double expected_quadratic = 0.0;
    double alpha = 1.0;
    bool in_pass = false;  // active when the iteration began
    bool stepped = false;
  };

  void InitBlocks(const Problem<Model>& problem, const SolveOptions& options);
  bool BeginStep(const Problem<Model>& problem, const SolveOptions& options, Block* block);
  void LineSearch(const Problem<Model>& problem, const SolveOptions& options);
  bool BackwardBlock(const Problem<Model>& problem, const Block& block, bool second_order);
  void RolloutBlocks(const Problem<Model>& problem, Block* const* blocks, int count);
  bool AcceptStep(const Problem<Model>& problem, const Block& block, bool allow_equal,
                  bool copy = true);
  void KeepTrials(const Problem<Model>& problem, const char* accepted, int count);
  double BlockMerit(const Block& block, const Iterate<Model>& it) const;
  double BlockStepNorm(const Problem<Model>& problem, const Block& block) const;
  bool RaiseRegularization(const SolveOptions& options, Block* block) const;
  SolveStatus BlocksStatus(const Problem<Model>& problem, std::string* message) const;
  void BackwardSegment(const Problem<Model>& problem, bool second_order, int j, State* s,
                       StateMatrix* S, StateRow* M, double* g, double* G);
  void ModelBackwardSegment(const Problem<Model>& problem, bool second_order, int j, State* s,
                            StateMatrix* S, StateRow* M, double* g, double* G);
  template <class Derived>
  static void SymmetricDowndate(const StateMatrix& Qxx, const Gain& K, const Gain& CK,
                                Eigen::MatrixBase<Derived>* S);
  bool SolveDuration(const Problem<Model>& problem, int j, const State& s, const StateMatrix& S,
                     const StateRow& M, double g, double G);
  class Lane;
  Lane MakeLane(const Problem<Model>& problem, int j, double alpha, Iterate<Model>* out) const;
  template <size_t... I>
  void RolloutLanes(const Problem<Model>& problem, const int* segments, const double* alphas,
                    std::index_sequence<I...>);
  void CopySegment(const Problem<Model>& problem, int j, const Iterate<Model>& from,
                   Iterate<Model>* to) const;
  void EvaluateSegment(const Problem<Model>& problem, int j, Iterate<Model>* it) const;
  void Summarize(Iterate<Model>* it) const;
  void Evaluate(const Problem<Model>& problem, Iterate<Model>* it) const;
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
  std::vector<int> loops_;                    // extra full turns in each segment's initial guess
  InitialGuess guess_ = InitialGuess::kPath;  // this attempt's (Solve's retries change it)
  bool path_retry_ = false;                   // a steady-turn attempt after a path guess
  double retry_duration_s_ = 18.0;
  int iteration_offset_ = 0;  // iterations of earlier attempts, so progress keeps counting up
  Result<Model> retry_result_;
  double merit_weight_ = 0.0;
  double sufficient_decrease_ = 0.0;
  std::vector<Block> blocks_;
  std::vector<Block*> searching_;         // the blocks in this iteration's line search
  std::vector<char> accepted_;            // this trial's verdict for each of searching_
  double regularization_ = 0.0;           // rho_mu of the block in the backward pass
  double duration_regularization_ = 0.0;  // rho_nu of the block in the backward pass
  // The backward pass's predicted merit change for step size alpha:
  // alpha * expected_linear_ + alpha^2 * expected_quadratic_ (negative: a decrease).
  double expected_linear_ = 0.0;
  double expected_quadratic_ = 0.0;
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
    const double duration_s = StartDuration(segment);
    it->durations_s[j] = duration_s;
    const double dt_s = duration_s / segment.steps;
    const State segment_start = j == 0 ? problem.start : problem.segments[j - 1].target;
    typename RolloutOf<Model>::type rollout(*model_, segment_start);
    const typename PathGuessOf<Model>::type path(*model_, segment_start, segment.target, duration_s,
                                                 loops_[j]);
    const SteadyTurnGuess<Model> turn(*model_, segment_start, segment.target, duration_s,
                                      loops_[j]);
    for (int k = 0; k < segment.steps; ++k) {
      const int ku = control_offset_[j] + k;
      const double fraction = (k + 0.5) / segment.steps;  // the step's midpoint
      Control u = Control::Zero();
      if (!problem.initial_controls.empty()) {
        u = problem.initial_controls[ku];
      } else if (guess_ == InitialGuess::kPath) {
        u = path.At(fraction);
      } else if (guess_ == InitialGuess::kSteadyTurn) {
        u = turn.At(fraction);
      }
      u = u.cwiseMax(problem.control_min).cwiseMin(problem.control_max);
      it->xs[state_offset_[j] + k] = rollout.state();
      it->us[ku] = u;
      it->xdots[ku] = rollout.Step(u, dt_s);
    }
    it->xs[state_offset_[j] + segment.steps] = rollout.state();
  }
  Evaluate(problem, it);
}

// A segment's first duration in this attempt: its initial one, except in the steady-turn retries
// after a path guess, which start from options.retry_duration_s (the path's flight time is what
// misled the first attempt: e.g. the 5 s lower bound for a short leg with a large turn).
template <class Model>
double SolverWorkspace<Model>::StartDuration(const Segment<Model>& segment) const {
  if (!path_retry_ || !segment.duration_free) return segment.initial_duration_s;
  return std::clamp(retry_duration_s_, segment.min_duration_s, segment.max_duration_s);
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
                         0.5 * defect.dot(segment.endpoint_weight.cwiseProduct(defect)) +
                         segment.endpoint_multiplier.dot(defect);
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

// Eqs. 12-16 over a block's segments, last to first, with the duration theta_j as the segment's
// parameter (Remark 1). False when a factorisation fails (the caller raises the regularisation).
template <class Model>
bool SolverWorkspace<Model>::BackwardBlock(const Problem<Model>& problem, const Block& block,
                                           bool second_order) {
  const bool continuous = problem.shooting == ShootingMode::kContinuous;
  regularization_ = block.regularization;
  duration_regularization_ = block.duration_regularization;
  expected_linear_ = 0.0;
  expected_quadratic_ = 0.0;
  for (int j = block.end - 1; j >= block.first; --j) {
    const Segment<Model>& segment = problem.segments[j];
    // Terminal expansion at the segment's end: its waypoint penalty, and in the continuous mode
    // the next segment's value reached through the gap d (delta s = delta x_end + d).
    const State& e = current_.end_defects[j];
    State s = segment.endpoint_weight.cwiseProduct(e) + segment.endpoint_multiplier;
    StateMatrix S = segment.endpoint_weight.asDiagonal();
    if (continuous && j + 1 < block.end) {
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
  using LinearStep = typename LinearStepOf<Model>::type;
  const Segment<Model>& segment = problem.segments[j];
  const double theta_s = current_.durations_s[j];
  const double inv_steps = 1.0 / segment.steps;
  const double dt_s = theta_s * inv_steps;
  const bool state_cost = (problem.state_weight.array() != 0.0).any();
  if constexpr (SegmentBackward<Model>::kAvailable) {
    if (!state_cost)
      return ModelBackwardSegment(problem, second_order, j, s_io, S_io, M_io, g_io, G_io);
  }
  const Control R = problem.control_weight;
  State s = *s_io;
  // S lives in a matrix padded to an even column length, so that its columns' pairs of entries
  // are read as they were written: a 3x3 matrix's column 1 straddles 16-byte pairs, and its
  // reloads failed store-to-load forwarding (perf: 9 % of the solve on one load).
  Eigen::Matrix<double, kNx + kNx % 2, kNx> S_padded;
  auto S = S_padded.template topRows<kNx>();
  S = *S_io;
  StateRow M = *M_io;
  double g = *g_io, G = *G_io;
  const ControlMatrix luu = (R * dt_s).asDiagonal();
  BoxQp<kNu> qp;
  LinearStep step(*model_, dt_s);
  // Locals rather than members and vectors inside the loop: the stores to the gains could alias
  // them, which would make the compiler reload them at every step.
  const double rho = regularization_;
  double expected_linear = expected_linear_, expected_quadratic = expected_quadratic_;
  const State* __restrict xs = current_.xs.data() + state_offset_[j];
  const Control* __restrict us = current_.us.data() + control_offset_[j];
  const State* __restrict xdots = current_.xdots.data() + control_offset_[j];
  Control* __restrict ks = k_.data() + control_offset_[j];
  Gain* __restrict Ks = K_.data() + control_offset_[j];
  Control* __restrict K_thetas = K_theta_.data() + control_offset_[j];
  for (int k = segment.steps - 1; k >= 0; --k) {
    const State& x = xs[k];
    const Control& u = us[k];
    const State& xdot = xdots[k];
    step.Linearize(x, u, xdot);
    const State gamma = xdot * inv_steps;  // f_theta: d x_{k+1} / d theta

    // The expansion of the step's cost-to-go (eqs. 12-14); S is symmetric.
    const Control Ru = R.cwiseProduct(u);
    double ltheta = 0.5 * u.dot(Ru) * inv_steps;
    const InputMatrix Sbeta = step.TimesBeta(S);
    const State Sgamma = S * gamma;
    const State SgammaM = Sgamma + M.transpose();
    State Qx = step.PhiTransposeTimes(s);
    const Control Qu = Ru * dt_s + step.BetaTransposeTimes(s);
    StateMatrix Qxx = step.Congruence(S);
    ControlMatrix Quu = luu + step.BetaTransposeTimes(Sbeta);
    Gain Qux = step.PhiTransposeTimes(Sbeta).transpose();
    State Qxtheta = step.PhiTransposeTimes(SgammaM);
    Control Qutheta = Ru * inv_steps + step.BetaTransposeTimes(SgammaM);
    const double Qthetatheta = G + gamma.dot(Sgamma) + 2.0 * M.dot(gamma);
    if (state_cost) {
      const State e = model_->Difference(x, segment.target);
      const State Qe = problem.state_weight.cwiseProduct(e);
      Qx += Qe * dt_s;
      Qxx.diagonal() += problem.state_weight * dt_s;
      Qxtheta += Qe * inv_steps;
      ltheta += 0.5 * e.dot(Qe) * inv_steps;
    }
    const double Qtheta = ltheta + gamma.dot(s) + g;
    if (second_order) {
      // lambda^T d2f with f = x + F theta / N: the Hessians of F times dt (the contraction is
      // linear in lambda, so dt goes in there), and d2f/dx dtheta = F_x / N. The sums start at
      // -0.0, which adds nothing, so that the entries the model leaves alone compile away.
      StateMatrix h_xx = StateMatrix::Constant(-0.0);
      InputMatrix h_xu = InputMatrix::Constant(-0.0);
      ControlMatrix h_uu = ControlMatrix::Constant(-0.0);
      model_->AddHessianContraction(x, u, xdot, s * dt_s, &h_xx, &h_xu, &h_uu);
      Qxx += h_xx;
      Qux += h_xu.transpose();
      Quu += h_uu;
      Qxtheta += step.FxTransposeTimes(s) * inv_steps;
      Qutheta += step.FuTransposeTimes(s) * inv_steps;
    }

    const ControlMatrix Quu_reg = Quu + rho * ControlMatrix::Identity();
    if (!qp.Solve(Quu_reg, Qu, problem.control_min - u, problem.control_max - u)) {
      *g_io = std::numeric_limits<double>::quiet_NaN();  // signals the failed factorisation
      return;
    }
    const Control& kff = qp.x;
    const Gain K = -qp.free_inverse * Qux;
    const Control Ktheta = -qp.free_inverse * Qutheta;
    ks[k] = kff;
    Ks[k] = K;
    K_thetas[k] = Ktheta;
    const Control Quu_kff = Quu * kff;
    expected_linear += kff.dot(Qu);
    expected_quadratic += 0.5 * kff.dot(Quu_kff);

    // Value update, exact for a clamped (non-stationary) feedforward:
    //   s = Qx + K^T (Quu kff + Qu) + Qux^T kff,  g likewise,
    //   S = Qxx + K^T Quu K + K^T Qux + Qux^T K = Qxx - K^T C K,  M and G likewise,
    // with C = Quu + 2 rho I, since K = -H_F^-1 Qux and Ktheta = -H_F^-1 Qutheta on the QP's
    // free set F (H = Quu + rho I) and K, Ktheta vanish on the clamped controls.
    const Control kff_step = Quu_kff + Qu;
    const ControlMatrix C = Quu + 2.0 * rho * ControlMatrix::Identity();
    const Gain CK = C * K;
    const Control CKtheta = C * Ktheta;
    s = Qx + K.transpose() * kff_step + Qux.transpose() * kff;
    SymmetricDowndate(Qxx, K, CK, &S);
    S.diagonal().array() += rho;  // eq. 17
    M = (Qxtheta - CK.transpose() * Ktheta).transpose();
    g = Qtheta + Ktheta.dot(kff_step) + Qutheta.dot(kff);
    G = Qthetatheta - Ktheta.dot(CKtheta);
  }
  expected_linear_ = expected_linear;
  expected_quadratic_ = expected_quadratic;
  *s_io = s;
  *S_io = S;
  *M_io = M;
  *g_io = g;
  *G_io = G;
}

// BackwardSegment through the model's own backward pass (SegmentBackward<Model>).
template <class Model>
void SolverWorkspace<Model>::ModelBackwardSegment(const Problem<Model>& problem, bool second_order,
                                                  int j, State* s, StateMatrix* S, StateRow* M,
                                                  double* g, double* G) {
  using Backward = SegmentBackward<Model>;
  const Segment<Model>& segment = problem.segments[j];
  const double inv_steps = 1.0 / segment.steps;
  const typename Backward::Args args{segment.steps,
                                     model_->speed_m_s,
                                     current_.durations_s[j] * inv_steps,
                                     inv_steps,
                                     problem.control_weight[0],
                                     regularization_,
                                     problem.control_min[0],
                                     problem.control_max[0],
                                     second_order,
                                     current_.us.data() + control_offset_[j],
                                     current_.xdots.data() + control_offset_[j],
                                     k_.data() + control_offset_[j],
                                     K_.data() + control_offset_[j],
                                     K_theta_.data() + control_offset_[j]};
  typename Backward::Value value{(*s)[0],    (*s)[1],    (*s)[2],    (*S)(0, 0), (*S)(0, 1),
                                 (*S)(0, 2), (*S)(1, 1), (*S)(1, 2), (*S)(2, 2), (*M)[0],
                                 (*M)[1],    (*M)[2],    *g,         *G};
  if (!Backward::Run(args, &value, &expected_linear_, &expected_quadratic_)) {
    *g = std::numeric_limits<double>::quiet_NaN();  // signals the failed factorisation
    return;
  }
  *s << value.s0, value.s1, value.s2;
  *S << value.S00, value.S01, value.S02, value.S01, value.S11, value.S12, value.S02, value.S12,
      value.S22;
  *M << value.M0, value.M1, value.M2;
  *g = value.g;
  *G = value.G;
}

// S = Qxx - K^T CK from the upper triangles, so that S stays exactly symmetric (LinearStep's
// products assume it is).
template <class Model>
template <class Derived>
void SolverWorkspace<Model>::SymmetricDowndate(const StateMatrix& Qxx, const Gain& K,
                                               const Gain& CK, Eigen::MatrixBase<Derived>* S) {
  for (int c = 0; c < kNx; ++c) {
    for (int r = 0; r <= c; ++r) {
      double value = Qxx(r, c);
      for (int a = 0; a < kNu; ++a) value -= K(a, r) * CK(a, c);
      (*S)(r, c) = value;
      (*S)(c, r) = value;
    }
  }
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
    expected_linear_ += k_theta * g;
    expected_quadratic_ += 0.5 * G * k_theta * k_theta;
  }
  node_k_theta_[j] = k_theta;
  node_K_theta_[j] = K_theta;
  NodeValue& node = node_value_[j];
  node.s = s + M.transpose() * k_theta + K_theta.transpose() * (g + G * k_theta);
  node.S =
      S + M.transpose() * K_theta + K_theta.transpose() * M + G * K_theta.transpose() * K_theta;
  return true;
}

// The nonlinear rollout of one segment for a step of size alpha, one step at a time, so that the
// independent rollouts of several segments can be interleaved (RolloutLanes): each is a chain of
// dependent operations, so that one alone leaves most of the core idle.
template <class Model>
class SolverWorkspace<Model>::Lane {
 public:
  Lane(const SolverWorkspace& workspace, const Problem<Model>& problem, int j, double alpha,
       const State& start, double dtheta_s, double dt_s, Iterate<Model>* out)
      : rollout_(*workspace.model_, start),
        steps_(problem.segments[j].steps),
        alpha_(alpha),
        dtheta_s_(dtheta_s),
        dt_s_(dt_s),
        u_min_(problem.control_min),
        u_max_(problem.control_max),
        xs_(workspace.current_.xs.data() + workspace.state_offset_[j]),
        us_(workspace.current_.us.data() + workspace.control_offset_[j]),
        ks_(workspace.k_.data() + workspace.control_offset_[j]),
        Ks_(workspace.K_.data() + workspace.control_offset_[j]),
        K_thetas_(workspace.K_theta_.data() + workspace.control_offset_[j]),
        xs_out_(out->xs.data() + workspace.state_offset_[j]),
        us_out_(out->us.data() + workspace.control_offset_[j]),
        xdots_out_(out->xdots.data() + workspace.control_offset_[j]) {}

  int steps() const { return steps_; }
  void Step(int k) {
    const State x_k = rollout_.state();
    const State dx = x_k - xs_[k];
    Control u = us_[k] + alpha_ * ks_[k] + Ks_[k] * dx + K_thetas_[k] * dtheta_s_;
    u = u.cwiseMax(u_min_).cwiseMin(u_max_);
    xs_out_[k] = x_k;
    us_out_[k] = u;
    xdots_out_[k] = rollout_.Step(u, dt_s_);
  }
  void Finish() { xs_out_[steps_] = rollout_.state(); }

 private:
  typename RolloutOf<Model>::type rollout_;
  int steps_;
  double alpha_, dtheta_s_, dt_s_;
  Control u_min_, u_max_;
  // Locals for the vectors' data, which the stores could otherwise alias (see BackwardSegment).
  const State* __restrict xs_;
  const Control* __restrict us_;
  const Control* __restrict ks_;
  const Gain* __restrict Ks_;
  const Control* __restrict K_thetas_;
  State* __restrict xs_out_;
  Control* __restrict us_out_;
  State* __restrict xdots_out_;
};

// Segment j's rollout for step size alpha into `out`: the duration first (at its node), then the
// controls with their feedback on the state and duration steps. In the continuous mode the
// segment starts a fraction (1 - alpha) of its gap away from the previous segment's new end, so
// alpha = 1 closes every gap (that end must be rolled out already).
template <class Model>
typename SolverWorkspace<Model>::Lane SolverWorkspace<Model>::MakeLane(
    const Problem<Model>& problem, int j, double alpha, Iterate<Model>* out) const {
  const Segment<Model>& segment = problem.segments[j];
  const int sx = state_offset_[j];
  State x = current_.xs[sx];
  State dx_node = State::Zero();  // the shooting state's step: none where the start is fixed
  if (problem.shooting == ShootingMode::kContinuous && j > 0) {
    x = out->xs[sx - 1] - (1.0 - alpha) * current_.gaps[j];
    dx_node = model_->Difference(x, current_.xs[sx]);
  }
  double theta_s = current_.durations_s[j];
  if (segment.duration_free) {
    theta_s = std::clamp(theta_s + alpha * node_k_theta_[j] + node_K_theta_[j].dot(dx_node),
                         segment.min_duration_s, segment.max_duration_s);
  }
  out->durations_s[j] = theta_s;
  return Lane(*this, problem, j, alpha, x, theta_s - current_.durations_s[j],
              theta_s / segment.steps, out);
}

// The rollouts of segments[I] with step sizes alphas[I] into trial_, interleaved step by step.
template <class Model>
template <size_t... I>
void SolverWorkspace<Model>::RolloutLanes(const Problem<Model>& problem, const int* segments,
                                          const double* alphas, std::index_sequence<I...>) {
  Lane lanes[] = {MakeLane(problem, segments[I], alphas[I], &trial_)...};
  const int steps = std::max({lanes[I].steps()...});
  for (int k = 0; k < steps; ++k) {
    ((k < lanes[I].steps() ? lanes[I].Step(k) : void()), ...);
  }
  (lanes[I].Finish(), ...);
  (EvaluateSegment(problem, segments[I], &trial_), ...);
}

// Rolls the blocks out, each with its own step size, into trial_. Independent segments (of
// different blocks) are interleaved in pairs (three lanes measured slower: their state no longer
// fits the registers); a block's own segments follow each other.
template <class Model>
void SolverWorkspace<Model>::RolloutBlocks(const Problem<Model>& problem, Block* const* blocks,
                                           int count) {
  std::array<int, 2> segments;
  std::array<double, 2> alphas;
  int lanes = 0;
  const auto flush = [&] {
    if (lanes == 2) {
      RolloutLanes(problem, segments.data(), alphas.data(), std::make_index_sequence<2>());
    } else if (lanes == 1) {
      RolloutLanes(problem, segments.data(), alphas.data(), std::make_index_sequence<1>());
    }
    lanes = 0;
  };
  for (int b = 0; b < count; ++b) {
    const Block& block = *blocks[b];
    for (int j = block.first; j < block.end; ++j) {
      segments[lanes] = j;
      alphas[lanes] = block.alpha;
      // A block's next segment starts from this one's end: it must not share the pair.
      if (++lanes == 2 || j + 1 < block.end) flush();
    }
  }
  flush();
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

// The merit (eq. 18) of one block of an iterate: its segments' costs and its inner gaps.
template <class Model>
double SolverWorkspace<Model>::BlockMerit(const Block& block, const Iterate<Model>& it) const {
  double merit = 0.0;
  for (int j = block.first; j < block.end; ++j) {
    merit += it.segment_costs[j];
    if (j > block.first) merit += merit_weight_ * it.gaps[j].template lpNorm<1>();
  }
  return merit;
}

// Keeps a block's rollout in trial_ (copies it into current_, unless `copy` is false: the caller
// then keeps it) when the block's merit decreases (eq. 19) by at least
// options.sufficient_decrease of the predicted decrease, or does not rise if `allow_equal`.
template <class Model>
bool SolverWorkspace<Model>::AcceptStep(const Problem<Model>& problem, const Block& block,
                                        bool allow_equal, bool copy) {
  const double alpha = block.alpha;
  const double merit = BlockMerit(block, trial_), before = BlockMerit(block, current_);
  if (!std::isfinite(merit) || merit > before || (merit == before && !allow_equal)) return false;
  // Closing a fraction alpha of the gaps lowers the l1 term by alpha * mu * |gaps|.
  double gaps = 0.0;
  for (int j = block.first + 1; j < block.end; ++j) gaps += current_.gaps[j].template lpNorm<1>();
  const double expected = alpha * (block.expected_linear - merit_weight_ * gaps) +
                          alpha * alpha * block.expected_quadratic;
  if (!allow_equal && expected < 0.0 && merit - before > sufficient_decrease_ * expected) {
    return false;
  }
  if (copy) {
    for (int j = block.first; j < block.end; ++j) CopySegment(problem, j, trial_, &current_);
  }
  return true;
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

// The size of the full step the backward pass proposes for a block: the stopping measure.
template <class Model>
double SolverWorkspace<Model>::BlockStepNorm(const Problem<Model>& problem,
                                             const Block& block) const {
  double norm = 0.0;
  for (int j = block.first; j < block.end; ++j) {
    for (int k = 0; k < problem.segments[j].steps; ++k) {
      norm = std::max(norm, k_[control_offset_[j] + k].template lpNorm<Eigen::Infinity>());
    }
    norm = std::max(norm, std::abs(node_k_theta_[j]));
    if (j > block.first) norm = std::max(norm, current_.gaps[j].template lpNorm<Eigen::Infinity>());
  }
  return norm;
}

template <class Model>
bool SolverWorkspace<Model>::RaiseRegularization(const SolveOptions& options, Block* block) const {
  block->regularization =
      std::max(block->regularization * options.regularization_factor, options.min_regularization);
  block->duration_regularization = std::max(
      block->duration_regularization * options.regularization_factor, options.min_regularization);
  if (block->regularization <= options.max_regularization) return true;
  block->status = BlockStatus::kFailed;
  return false;
}

// The first part of one MSPDDP iteration on a block: backward pass (Gauss-Newton where full DDP
// is indefinite) and the stopping test. True when the block goes on to its line search.
template <class Model>
bool SolverWorkspace<Model>::BeginStep(const Problem<Model>& problem, const SolveOptions& options,
                                       Block* block) {
  const bool second_order = options.curvature == DynamicsCurvature::kSecondOrder ||
                            (options.curvature == DynamicsCurvature::kAuto &&
                             problem.shooting == ShootingMode::kPinnedAtWaypoints);
  bool backward_ok = BackwardBlock(problem, *block, second_order);
  if (!backward_ok && second_order && options.gauss_newton_fallback) {
    // Far from a minimum the dynamics' curvature can make the full-DDP Hessian indefinite: take a
    // Gauss-Newton step now, and try full DDP again next time with more regularisation.
    RaiseRegularization(options, block);
    backward_ok = block->status == BlockStatus::kActive &&
                  BackwardBlock(problem, *block, /*second_order=*/false);
  }
  if (!backward_ok) {
    if (RaiseRegularization(options, block)) return false;
    block->note = "regularisation limit reached: the Hessian is not positive definite";
    return false;
  }
  block->expected_linear = expected_linear_;
  block->expected_quadratic = expected_quadratic_;
  RaiseMeritWeight(problem);
  block->alpha = 1.0;
  if (BlockStepNorm(problem, *block) < options.tolerance) {
    // Within the tolerance of a minimiser: one last full (Newton) step, not counted as an
    // iteration, makes the answer accurate well past the tolerance where it lowers the merit.
    Block* self = block;
    RolloutBlocks(problem, &self, 1);
    AcceptStep(problem, *block, /*allow_equal=*/true);
    block->status = BlockStatus::kConverged;
    return false;
  }
  return true;
}

// The line search (eqs. 18-19) of the blocks in searching_, all at once: every trial rolls out
// the blocks still searching together (independent blocks interleave), each with its own step
// size. A block that takes a step is marked `stepped`.
template <class Model>
void SolverWorkspace<Model>::LineSearch(const Problem<Model>& problem,
                                        const SolveOptions& options) {
  int count = static_cast<int>(searching_.size());
  accepted_.assign(blocks_.size(), false);
  for (int trial = 0; trial < options.max_line_search_trials && count > 0; ++trial) {
    RolloutBlocks(problem, searching_.data(), count);
    for (int b = 0; b < count; ++b) {
      accepted_[b] = AcceptStep(problem, *searching_[b], /*allow_equal=*/false, /*copy=*/false);
    }
    KeepTrials(problem, accepted_.data(), count);
    int still = 0;
    for (int b = 0; b < count; ++b) {
      Block* block = searching_[b];
      if (!accepted_[b]) {
        block->alpha *= options.line_search_factor;
        searching_[still++] = block;
        continue;
      }
      block->stepped = true;
      if (block->alpha >= options.regularization_decrease_min_step) {
        block->regularization = std::max(block->regularization / options.regularization_factor,
                                         options.min_regularization);
        block->duration_regularization =
            std::max(block->duration_regularization / options.regularization_factor,
                     options.min_regularization);
      }
    }
    count = still;
  }
  for (int b = 0; b < count; ++b) {
    Block* block = searching_[b];
    if (std::abs(block->expected_linear + block->expected_quadratic) <
        1e-13 * (1.0 + std::abs(BlockMerit(*block, current_)))) {
      block->status = BlockStatus::kConverged;  // no decrease left to find at this precision
    } else if (!RaiseRegularization(options, block)) {
      block->note = "line search found no decrease of the merit function";
    }
  }
  searching_.clear();
}

// Moves the accepted blocks' rollouts from trial_ into current_: by swapping the two iterates when
// every block rolled out and was accepted (the common case near the optimum), else by copying.
template <class Model>
void SolverWorkspace<Model>::KeepTrials(const Problem<Model>& problem, const char* accepted,
                                        int count) {
  if (count == static_cast<int>(blocks_.size()) &&
      std::all_of(accepted, accepted + count, [](char a) { return a != 0; })) {
    std::swap(current_, trial_);
    return;
  }
  for (int b = 0; b < count; ++b) {
    if (!accepted[b]) continue;
    for (int j = searching_[b]->first; j < searching_[b]->end; ++j) {
      CopySegment(problem, j, trial_, &current_);
    }
  }
}

// The independent subproblems: each segment alone in the pinned mode (its start is fixed), all of
// them together in the continuous mode (coupled through the shooting states).
template <class Model>
void SolverWorkspace<Model>::InitBlocks(const Problem<Model>& problem,
                                        const SolveOptions& options) {
  const int segments = static_cast<int>(problem.segments.size());
  const bool continuous = problem.shooting == ShootingMode::kContinuous;
  blocks_.resize(continuous ? 1 : segments);
  searching_.reserve(blocks_.size());
  for (size_t b = 0; b < blocks_.size(); ++b) {
    Block& block = blocks_[b];
    block.first = continuous ? 0 : static_cast<int>(b);
    block.end = continuous ? segments : static_cast<int>(b) + 1;
    block.regularization = options.state_regularization;
    block.duration_regularization = options.duration_regularization;
    block.status = BlockStatus::kActive;
    block.note = nullptr;
  }
}

// Solves, and when the optimum found misses a target by more than options.retry_defect, solves
// again and keeps the cheapest result:
// - from the path guess, a miss or a solve that did not converge is tried again from a steady
//   turn over options.retry_duration_s (the biarc can loop or outturn the vehicle on short legs
//   with large turns);
// - a miss that remains (a local optimum that turns the short way where the target needs a loop,
//   e.g. a waypoint behind the vehicle) is tried from steady turns looping once left and once
//   right on the segments that missed.
// On 900 random missions (1-5 waypoints with random headings; the generator is in
// tests/core/solver_test.cc), against the steady turn over 18 s with its loop retries: 1.5 times
// costlier in 13, 1.5 times cheaper in 256; not converged 3 against 47, a target missed by more
// than 0.5 in 15 against 45; 35 % fewer iterations.
template <class Model>
absl::Status SolverWorkspace<Model>::Solve(const Problem<Model>& problem,
                                           const SolveOptions& options, Result<Model>* result) {
  started_ = std::chrono::steady_clock::now();
  const int segments = static_cast<int>(problem.segments.size());
  loops_.assign(segments, 0);
  iteration_offset_ = 0;
  guess_ = problem.initial_guess;
  path_retry_ = false;
  retry_duration_s_ = options.retry_duration_s;
  SolveOnce(problem, options, result);
  if (!(options.retry_defect > 0.0) || problem.initial_guess == InitialGuess::kZero ||
      !problem.initial_controls.empty() || result->status == SolveStatus::kStopped) {
    return absl::OkStatus();
  }
  int total_iterations = result->iterations;
  const bool converged = result->status == SolveStatus::kConverged;
  if (guess_ == InitialGuess::kPath && (!converged || !Missed(*result, options).empty())) {
    path_retry_ = true;
    Retry(problem, options, InitialGuess::kSteadyTurn, &total_iterations, result);
  }
  const std::vector<int> missed =
      result->status == SolveStatus::kConverged ? Missed(*result, options) : std::vector<int>();
  for (int turn : {1, -1}) {
    if (missed.empty() || result->status == SolveStatus::kStopped) break;
    for (int j : missed) loops_[j] = turn;
    Retry(problem, options, InitialGuess::kSteadyTurn, &total_iterations, result);
    loops_.assign(segments, 0);
  }
  result->iterations = total_iterations;
  result->solve_time_ms = ElapsedMs();
  return absl::OkStatus();
}

// The segments whose end misses its target by more than options.retry_defect.
template <class Model>
std::vector<int> SolverWorkspace<Model>::Missed(const Result<Model>& result,
                                                const SolveOptions& options) const {
  std::vector<int> missed;
  for (int j = 0; j < static_cast<int>(result.segments.size()); ++j) {
    if (result.segments[j].end_defect.template lpNorm<Eigen::Infinity>() > options.retry_defect) {
      missed.push_back(j);
    }
  }
  return missed;
}

// One more solve from `guess` (and loops_), kept in *result when it is better (or stopped: a
// cancel or deadline ends the attempts). True when it was kept.
template <class Model>
bool SolverWorkspace<Model>::Retry(const Problem<Model>& problem, const SolveOptions& options,
                                   InitialGuess guess, int* total_iterations,
                                   Result<Model>* result) {
  guess_ = guess;
  iteration_offset_ = *total_iterations;
  SolveOnce(problem, options, &retry_result_);
  *total_iterations += retry_result_.iterations;
  const bool better = retry_result_.status != SolveStatus::kFailed &&
                      (retry_result_.cost < result->cost || result->status == SolveStatus::kFailed);
  if (!better && retry_result_.status != SolveStatus::kStopped) return false;
  std::swap(*result, retry_result_);
  return true;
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
  sufficient_decrease_ = options.sufficient_decrease;
  Resize(problem);
  InitialIterate(problem, &current_);
  InitBlocks(problem, options);

  SolveStatus status = SolveStatus::kMaxIterations;
  std::string message;
  int iteration = 0;  // iterations in which some block took a step
  int passes = 0;     // including those in which none did, bounded as well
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
    bool stepped = false, active = false;
    double smallest_step = 1.0, largest_regularization = 0.0;
    for (Block& block : blocks_) {
      block.stepped = false;
      block.in_pass = block.status == BlockStatus::kActive;
      if (block.in_pass && BeginStep(problem, options, &block)) searching_.push_back(&block);
    }
    LineSearch(problem, options);
    for (const Block& block : blocks_) {
      if (!block.in_pass) continue;
      if (block.stepped) {
        stepped = true;
        smallest_step = std::min(smallest_step, block.alpha);
      }
      active = active || block.status == BlockStatus::kActive;
      largest_regularization = std::max(largest_regularization, block.regularization);
    }
    Summarize(&current_);
    if (stepped) {
      ++iteration;
      if (options.on_iteration) {
        options.on_iteration(IterationInfo{
            iteration_offset_ + iteration, current_.cost, current_.merit, current_.max_defect,
            current_.durations_s, smallest_step, largest_regularization, elapsed_ms()});
      }
    }
    if (!active) status = BlocksStatus(problem, &message);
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

// Once no block is active: converged, or failed naming the first segment that failed.
template <class Model>
SolveStatus SolverWorkspace<Model>::BlocksStatus(const Problem<Model>& problem,
                                                 std::string* message) const {
  for (const Block& block : blocks_) {
    if (block.status != BlockStatus::kFailed) continue;
    *message = problem.shooting == ShootingMode::kContinuous
                   ? std::string(block.note)
                   : absl::StrCat("segment ", block.first, ": ", block.note);
    return SolveStatus::kFailed;
  }
  return SolveStatus::kConverged;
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
    out.initial_duration_s = StartDuration(segment);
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
      !(options.line_search_factor > 0.0 && options.line_search_factor < 1.0) ||
      !(options.retry_duration_s > 0.0) || !std::isfinite(options.retry_duration_s)) {
    return absl::InvalidArgumentError(
        "options: need max_iterations >= 0, tolerance > 0, merit_weight >= 0, "
        "0 < line_search_factor < 1, retry_duration_s finite and > 0");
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
