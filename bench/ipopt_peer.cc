#include "bench/ipopt_peer.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/initial_guess.h"
#include "core/validation.h"

namespace mspddp::peer {
namespace {

// The dynamics the peer transcribes, written out here (not the model's Derivative, Jacobians or
// Hessians, so that a mistake there shows as a disagreement): states (x, y, psi, z_1..z_m),
// controls (a_y, w_1..w_m), airspeed V, wind (w_x, w_y):
//   x' = V cos psi + w_x, y' = V sin psi + w_y, psi' = a_y / V, z_i' = w_i.
// Per model only how many climbing components it has: PlanarUav none, DubinsAirplane one.
template <class Model>
struct PeerDynamics;
template <>
struct PeerDynamics<PlanarUav> {
  static constexpr int kClimbs = 0;
};
template <>
struct PeerDynamics<DubinsAirplane> {
  static constexpr int kClimbs = 1;
};

template <class Model>
struct Dynamics {
  static constexpr int kClimbs = PeerDynamics<Model>::kClimbs;
  static_assert(Model::kStateDim == 3 + kClimbs && Model::kControlDim == 1 + kClimbs);

  // F(s, u), s and u as the transcription stores them.
  static typename Model::State Rate(const Model& model, const double* s, const double* u) {
    typename Model::State f;
    f[0] = model.speed_m_s * std::cos(s[2]) + model.wind_x_m_s;
    f[1] = model.speed_m_s * std::sin(s[2]) + model.wind_y_m_s;
    f[2] = u[0] / model.speed_m_s;
    for (int c = 0; c < kClimbs; ++c) f[3 + c] = u[1 + c];
    return f;
  }
};

// Ipopt treats |bound| >= 1e19 as absent.
double IpoptBound(double value) { return std::clamp(value, -1e19, 1e19); }

template <class State>
State ErrorTo(const double* s, const State& target) {
  State e = Eigen::Map<const State>(s) - target;
  e[2] = WrapAngle(s[2] - target[2]);
  return e;
}

template <class State>
State StateAt(const double* s) {
  return Eigen::Map<const State>(s);
}

}  // namespace

template <class Model>
Transcription<Model>::Transcription(const Problem<Model>& problem,
                                    const EndConstraints<Model>& constraints)
    : problem_(problem) {
  const int segments = num_segments();
  equal_ =
      constraints.equal.empty() ? std::vector<State>(segments, State::Zero()) : constraints.equal;
  within_ = constraints.within.empty()
                ? std::vector<std::vector<const Inequality<Model>*>>(segments)
                : constraints.within;
  along_ = constraints.along.empty() ? std::vector<std::vector<const Inequality<Model>*>>(segments)
                                     : constraints.along;
  for (int j = 0; j < segments; ++j) {
    State weight = problem_.segments[j].endpoint_weight;
    for (int i = 0; i < kStates; ++i) {
      if (equal_[j][i] > 0.0) weight[i] = 0.0;  // a constraint, not a penalty
    }
    end_weights_.push_back(weight);
  }
  for (const auto& segment : problem_.segments) {
    offsets_.push_back(num_variables_);
    constraint_offsets_.push_back(num_constraints_);
    num_variables_ += kStates * (segment.steps + 1) + kControls * segment.steps + 1;
    num_constraints_ += kStates * segment.steps;
  }
  if (Continuous()) {
    link_offset_ = num_constraints_;
    num_constraints_ += kStates * (segments - 1);
  }
  for (int j = 0; j < segments; ++j) {
    end_offsets_.push_back(num_constraints_);
    num_constraints_ += EqualityCount(j) + InequalityCount(j);
  }
  for (int j = 0; j < segments; ++j) {
    path_offsets_.push_back(num_constraints_);
    num_constraints_ += Steps(j) * PathInequalityCount(j);
  }
  BuildPatterns();
}

template <class Model>
absl::StatusOr<Transcription<Model>> Transcription<Model>::Create(
    const Problem<Model>& problem, const EndConstraints<Model>& constraints) {
  // The core's rules: the peer refuses exactly what they refuse.
  if (absl::Status status = ViolationsStatus("problem", ProblemViolations(problem)); !status.ok()) {
    return status;
  }
  const size_t segments = problem.segments.size();
  for (size_t j = 0; j < segments; ++j) {
    if (problem.segments[j].end_cost != nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("problem.segments[", j,
                       "].end_cost: not transcribed (give inequalities as EndConstraints)"));
    }
    if (problem.segments[j].path_cost != nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(
          "problem.segments[", j,
          "].path_cost: not transcribed (give inequalities as EndConstraints::along)"));
    }
  }
  const auto count_ok = [&](size_t n) { return n == 0 || n == segments; };
  if (!count_ok(constraints.equal.size())) {
    return absl::InvalidArgumentError("constraints.equal: need none or one entry per segment");
  }
  if (!count_ok(constraints.within.size())) {
    return absl::InvalidArgumentError("constraints.within: need none or one entry per segment");
  }
  for (size_t j = 0; j < constraints.equal.size(); ++j) {
    for (int i = 0; i < kStates; ++i) {
      const double mask = constraints.equal[j][i];
      if (mask != 0.0 && mask != 1.0) {
        return absl::InvalidArgumentError(
            absl::StrCat("constraints.equal[", j, "][", i, "]: a mask is 0 or 1, not ", mask));
      }
    }
  }
  if (!count_ok(constraints.along.size())) {
    return absl::InvalidArgumentError("constraints.along: need none or one entry per segment");
  }
  for (size_t j = 0; j < constraints.within.size(); ++j) {
    for (size_t r = 0; r < constraints.within[j].size(); ++r) {
      if (constraints.within[j][r] == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("constraints.within[", j, "][", r, "] is null"));
      }
    }
  }
  for (size_t j = 0; j < constraints.along.size(); ++j) {
    for (size_t r = 0; r < constraints.along[j].size(); ++r) {
      if (constraints.along[j][r] == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("constraints.along[", j, "][", r, "] is null"));
      }
    }
  }
  return Transcription(problem, constraints);
}

template <class Model>
int Transcription<Model>::EqualityCount(int segment) const {
  return static_cast<int>((equal_[segment].array() > 0.0).count());
}

template <class Model>
int Transcription<Model>::InequalityCount(int segment) const {
  return static_cast<int>(within_[segment].size());
}

template <class Model>
void Transcription<Model>::BuildPatterns() {
  auto add = [](SparsityPattern& p, int row, int col) {
    p.rows.push_back(row);
    p.cols.push_back(col);
  };
  for (int j = 0; j < num_segments(); ++j) {
    const int theta = DurationIndex(j);
    for (int k = 0; k < Steps(j); ++k) {
      const int row = constraint_offsets_[j] + kStates * k;
      const int s = StateIndex(j, k);
      const int next = StateIndex(j, k + 1);
      const int u = ControlIndex(j, k);
      // Same order as JacobianValues.
      add(jacobian_pattern_, row, next);
      add(jacobian_pattern_, row, s);
      add(jacobian_pattern_, row, s + 2);
      add(jacobian_pattern_, row, theta);
      add(jacobian_pattern_, row + 1, next + 1);
      add(jacobian_pattern_, row + 1, s + 1);
      add(jacobian_pattern_, row + 1, s + 2);
      add(jacobian_pattern_, row + 1, theta);
      // The heading row and each climbing component's: next, itself, its control, theta.
      for (int i = 2; i < kStates; ++i) {
        add(jacobian_pattern_, row + i, next + i);
        add(jacobian_pattern_, row + i, s + i);
        add(jacobian_pattern_, row + i, u + i - 2);
        add(jacobian_pattern_, row + i, theta);
      }
    }
    if (Continuous() && j > 0) {  // link rows: x_{j,0} - x_{j-1,N}
      for (int i = 0; i < kStates; ++i) {
        add(jacobian_pattern_, LinkRow(j) + i, StateIndex(j, 0) + i);
        add(jacobian_pattern_, LinkRow(j) + i, StateIndex(j - 1, Steps(j - 1)) + i);
      }
    }
    // End rows: e_i on one component; c on all of them.
    const int end = StateIndex(j, Steps(j));
    int row = EndRow(j);
    for (int i = 0; i < kStates; ++i) {
      if (equal_[j][i] > 0.0) add(jacobian_pattern_, row++, end + i);
    }
    for (int r = 0; r < InequalityCount(j); ++r, ++row) {
      for (int i = 0; i < kStates; ++i) add(jacobian_pattern_, row, end + i);
    }
    // Same order as HessianValues: state diagonals, then per step u-u, theta-x, theta-u.
    for (int k = 0; k <= Steps(j); ++k) {
      for (int i = 0; i < kStates; ++i) {
        add(hessian_pattern_, StateIndex(j, k) + i, StateIndex(j, k) + i);
      }
    }
    for (int k = 0; k < Steps(j); ++k) {
      for (int c = 0; c < kControls; ++c) {
        add(hessian_pattern_, ControlIndex(j, k) + c, ControlIndex(j, k) + c);
      }
      for (int i = 0; i < kStates; ++i) add(hessian_pattern_, theta, StateIndex(j, k) + i);
      for (int c = 0; c < kControls; ++c) add(hessian_pattern_, theta, ControlIndex(j, k) + c);
    }
    // The inequalities' off-diagonal state terms: at the end node (end and path inequalities),
    // then at the path nodes before it.
    if (InequalityCount(j) > 0 || PathInequalityCount(j) > 0) {
      for (int i = 1; i < kStates; ++i) {
        for (int l = 0; l < i; ++l) add(hessian_pattern_, end + i, end + l);
      }
    }
    if (PathInequalityCount(j) > 0) {
      for (int k = 1; k < Steps(j); ++k) {
        const int s = StateIndex(j, k);
        for (int i = 1; i < kStates; ++i) {
          for (int l = 0; l < i; ++l) add(hessian_pattern_, s + i, s + l);
        }
      }
    }
  }
  // The path rows, after every other row: c_i(x_{j,k}) on the node's states.
  for (int j = 0; j < num_segments(); ++j) {
    for (int k = 1; k <= Steps(j); ++k) {
      for (int r = 0; r < PathInequalityCount(j); ++r) {
        for (int i = 0; i < kStates; ++i) {
          add(jacobian_pattern_, PathRow(j, k) + r, StateIndex(j, k) + i);
        }
      }
    }
  }
}

template <class Model>
void Transcription<Model>::ConstraintBounds(double* lower, double* upper) const {
  std::fill(lower, lower + num_constraints_, 0.0);
  std::fill(upper, upper + num_constraints_, 0.0);
  for (int j = 0; j < num_segments(); ++j) {
    const int first = EndRow(j) + EqualityCount(j);
    std::fill(lower + first, lower + first + InequalityCount(j), -1e19);
    const int path = PathRow(j, 1);
    std::fill(lower + path, lower + path + Steps(j) * PathInequalityCount(j), -1e19);
  }
}

template <class Model>
void Transcription<Model>::VariableBounds(double* lower, double* upper) const {
  std::fill(lower, lower + num_variables_, -1e19);
  std::fill(upper, upper + num_variables_, 1e19);
  for (int j = 0; j < num_segments(); ++j) {
    const Segment<Model>& segment = problem_.segments[j];
    const State start = SegmentStart(problem_, j);
    if (j == 0 || !Continuous()) {  // pinned at its start; free shooting state otherwise
      for (int i = 0; i < kStates; ++i) {
        lower[StateIndex(j, 0) + i] = upper[StateIndex(j, 0) + i] = start[i];
      }
    }
    for (int k = 0; k < segment.steps; ++k) {
      for (int c = 0; c < kControls; ++c) {
        lower[ControlIndex(j, k) + c] = IpoptBound(problem_.control_min[c]);
        upper[ControlIndex(j, k) + c] = IpoptBound(problem_.control_max[c]);
      }
    }
    const int theta = DurationIndex(j);
    if (segment.duration_free) {
      lower[theta] = segment.min_duration_s;
      upper[theta] = segment.max_duration_s;
    } else {
      lower[theta] = upper[theta] = segment.initial_duration_s;
    }
  }
}

// The same first iterate as core's solver (core/initial_guess.h), rolled out by plain Euler steps.
template <class Model>
void Transcription<Model>::InitialPoint(double* x) const {
  InitialIterate<Model> initial;
  MakeInitialIterate(problem_, GuessSpec{problem_.initial_guess, {}, std::nullopt}, &initial);
  int global_step = 0;
  for (int j = 0; j < num_segments(); ++j) {
    const Segment<Model>& segment = problem_.segments[j];
    const double dt_s = initial.durations_s[j] / segment.steps;
    x[DurationIndex(j)] = initial.durations_s[j];
    State state = SegmentStart(problem_, j);
    for (int k = 0; k <= segment.steps; ++k) {
      for (int i = 0; i < kStates; ++i) x[StateIndex(j, k) + i] = state[i];
      if (k == segment.steps) break;
      const typename Model::Control& u = initial.controls[global_step++];
      for (int c = 0; c < kControls; ++c) x[ControlIndex(j, k) + c] = u[c];
      state += dt_s * Dynamics<Model>::Rate(problem_.model, state.data(), u.data());
    }
  }
}

template <class Model>
void Transcription<Model>::StraightLinePoint(double* x) const {
  const double speed = problem_.model.speed_m_s;
  const double u0 = std::clamp(0.0, problem_.control_min[0], problem_.control_max[0]);
  double previous_heading = problem_.start[2];
  for (int j = 0; j < num_segments(); ++j) {
    const Segment<Model>& segment = problem_.segments[j];
    const int n = segment.steps;
    const bool pinned = j == 0 || !Continuous();  // x_{j,0} fixed by its bounds
    const State start = SegmentStart(problem_, j);
    const State& from_state = j == 0 ? problem_.start : problem_.segments[j - 1].target;
    const Eigen::Vector2d from = from_state.template head<2>();
    const Eigen::Vector2d chord = segment.target.template head<2>() - from;
    const double length_m = chord.norm();
    if (pinned) previous_heading = start[2];
    double heading = previous_heading;
    if (length_m > 0.0) {
      heading += WrapAngle(std::atan2(chord.y(), chord.x()) - previous_heading);
    }
    const double duration_s =
        segment.duration_free
            ? std::clamp(length_m / speed, segment.min_duration_s, segment.max_duration_s)
            : segment.initial_duration_s;
    x[DurationIndex(j)] = duration_s;
    for (int k = 0; k <= n; ++k) {
      const double fraction = static_cast<double>(k) / n;
      const Eigen::Vector2d p = from + fraction * chord;
      double* s = x + StateIndex(j, k);
      s[0] = p.x();
      s[1] = p.y();
      s[2] = heading;
      for (int i = 3; i < kStates; ++i) {
        s[i] = from_state[i] + fraction * (segment.target[i] - from_state[i]);
      }
      if (k == n) continue;
      x[ControlIndex(j, k)] = u0;
      for (int i = 3; i < kStates; ++i) {
        const int c = i - 2;
        x[ControlIndex(j, k) + c] = std::clamp((segment.target[i] - from_state[i]) / duration_s,
                                               problem_.control_min[c], problem_.control_max[c]);
      }
    }
    if (pinned) {
      for (int i = 0; i < kStates; ++i) x[StateIndex(j, 0) + i] = start[i];
    }
    previous_heading = heading;
  }
}

template <class Model>
double Transcription<Model>::Objective(const double* x) const {
  const typename Model::Control& r = problem_.control_weight;
  const State& q = problem_.state_weight;
  double cost = 0.0;
  for (int j = 0; j < num_segments(); ++j) {
    const Segment<Model>& segment = problem_.segments[j];
    double running = 0.0;
    for (int k = 0; k < segment.steps; ++k) {
      const double* u = x + ControlIndex(j, k);
      for (int c = 0; c < kControls; ++c) running += 0.5 * r[c] * u[c] * u[c];
      const State e = ErrorTo(x + StateIndex(j, k), segment.target);
      running += 0.5 * e.dot(q.cwiseProduct(e));
    }
    const State e_end = ErrorTo(x + StateIndex(j, segment.steps), segment.target);
    const double theta = x[DurationIndex(j)];
    cost += running * theta / segment.steps + 0.5 * e_end.dot(end_weights_[j].cwiseProduct(e_end)) +
            segment.endpoint_multiplier.dot(e_end) + problem_.time_weight * theta;
  }
  return cost;
}

template <class Model>
void Transcription<Model>::ObjectiveGradient(const double* x, double* gradient) const {
  std::fill(gradient, gradient + num_variables_, 0.0);
  const typename Model::Control& r = problem_.control_weight;
  const State& q = problem_.state_weight;
  for (int j = 0; j < num_segments(); ++j) {
    const Segment<Model>& segment = problem_.segments[j];
    const int n = segment.steps;
    const double dt_s = x[DurationIndex(j)] / n;
    double running = 0.0;
    for (int k = 0; k < n; ++k) {
      const double* u = x + ControlIndex(j, k);
      for (int c = 0; c < kControls; ++c) {
        running += 0.5 * r[c] * u[c] * u[c];
        gradient[ControlIndex(j, k) + c] = r[c] * u[c] * dt_s;
      }
      const State e = ErrorTo(x + StateIndex(j, k), segment.target);
      running += 0.5 * e.dot(q.cwiseProduct(e));
      for (int i = 0; i < kStates; ++i) gradient[StateIndex(j, k) + i] = q[i] * e[i] * dt_s;
    }
    const State e_end = ErrorTo(x + StateIndex(j, n), segment.target);
    for (int i = 0; i < kStates; ++i) {
      gradient[StateIndex(j, n) + i] =
          end_weights_[j][i] * e_end[i] + segment.endpoint_multiplier[i];
    }
    gradient[DurationIndex(j)] = running / n + problem_.time_weight;
  }
}

template <class Model>
void Transcription<Model>::Constraints(const double* x, double* defects) const {
  for (int j = 0; j < num_segments(); ++j) {
    const int n = Steps(j);
    const double dt_s = x[DurationIndex(j)] / n;
    for (int k = 0; k < n; ++k) {
      const double* s = x + StateIndex(j, k);
      const double* next = x + StateIndex(j, k + 1);
      const State xdot = Dynamics<Model>::Rate(problem_.model, s, x + ControlIndex(j, k));
      double* c = defects + constraint_offsets_[j] + kStates * k;
      for (int i = 0; i < kStates; ++i) c[i] = next[i] - s[i] - dt_s * xdot[i];
    }
    if (Continuous() && j > 0) {
      const double* start = x + StateIndex(j, 0);
      const double* previous_end = x + StateIndex(j - 1, Steps(j - 1));
      for (int i = 0; i < kStates; ++i) defects[LinkRow(j) + i] = start[i] - previous_end[i];
    }
    double* c = defects + EndRow(j);
    const State e = EndDefect(x, j);
    for (int i = 0; i < kStates; ++i) {
      if (equal_[j][i] > 0.0) *c++ = e[i];
    }
    const State end = StateAt<State>(x + StateIndex(j, n));
    for (const Inequality<Model>* inequality : within_[j]) {
      *c++ = inequality->Evaluate(end, nullptr, nullptr);
    }
    for (int k = 1; k <= n; ++k) {
      const State s = StateAt<State>(x + StateIndex(j, k));
      double* path = defects + PathRow(j, k);
      for (const Inequality<Model>* inequality : along_[j]) {
        *path++ = inequality->Evaluate(s, nullptr, nullptr);
      }
    }
  }
}

template <class Model>
void Transcription<Model>::JacobianValues(const double* x, double* values) const {
  const double v = problem_.model.speed_m_s;
  const double wind_x = problem_.model.wind_x_m_s;
  const double wind_y = problem_.model.wind_y_m_s;
  double* out = values;
  for (int j = 0; j < num_segments(); ++j) {
    const int n = Steps(j);
    const double dt_s = x[DurationIndex(j)] / n;
    for (int k = 0; k < n; ++k) {
      const double heading = x[StateIndex(j, k) + 2];
      const double vc = v * std::cos(heading);
      const double vs = v * std::sin(heading);
      const double* u = x + ControlIndex(j, k);
      *out++ = 1.0;  // x row: next, x, heading, theta (the ground velocity: wind included)
      *out++ = -1.0;
      *out++ = dt_s * vs;
      *out++ = -(vc + wind_x) / n;
      *out++ = 1.0;  // y row
      *out++ = -1.0;
      *out++ = -dt_s * vc;
      *out++ = -(vs + wind_y) / n;
      *out++ = 1.0;  // heading row: next, heading, a_y, theta
      *out++ = -1.0;
      *out++ = -dt_s / v;
      *out++ = -u[0] / (v * n);
      for (int i = 3; i < kStates; ++i) {  // z rows: next, z, w, theta
        *out++ = 1.0;
        *out++ = -1.0;
        *out++ = -dt_s;
        *out++ = -u[i - 2] / n;
      }
    }
    if (Continuous() && j > 0) {
      for (int i = 0; i < kStates; ++i) {
        *out++ = 1.0;
        *out++ = -1.0;
      }
    }
    for (int i = 0; i < kStates; ++i) {
      if (equal_[j][i] > 0.0) *out++ = 1.0;  // d(wrapped e_i)/dx_i
    }
    const State end = StateAt<State>(x + StateIndex(j, n));
    for (const Inequality<Model>* inequality : within_[j]) {
      State gradient;
      inequality->Evaluate(end, &gradient, nullptr);
      for (int i = 0; i < kStates; ++i) *out++ = gradient[i];
    }
  }
  for (int j = 0; j < num_segments(); ++j) {  // the path rows, as BuildPatterns orders them
    for (int k = 1; k <= Steps(j); ++k) {
      const State s = StateAt<State>(x + StateIndex(j, k));
      for (const Inequality<Model>* inequality : along_[j]) {
        State gradient;
        inequality->Evaluate(s, &gradient, nullptr);
        for (int i = 0; i < kStates; ++i) *out++ = gradient[i];
      }
    }
  }
}

template <class Model>
void Transcription<Model>::HessianValues(const double* x, double obj_factor, const double* lambda,
                                         double* values) const {
  using StateMatrix = typename Model::StateMatrix;
  const double v = problem_.model.speed_m_s;
  const typename Model::Control& r = problem_.control_weight;
  const State& q = problem_.state_weight;
  double* out = values;
  for (int j = 0; j < num_segments(); ++j) {
    const Segment<Model>& segment = problem_.segments[j];
    const int n = segment.steps;
    const double dt_s = x[DurationIndex(j)] / n;
    const double* lam = lambda + constraint_offsets_[j];
    // The inequalities' Hessians at each node k >= 1, weighted by their multipliers: the path
    // inequalities' at every such node, the end inequalities' too at the end.
    const int path_count = PathInequalityCount(j);
    std::vector<StateMatrix> node_hessians(n + 1, StateMatrix::Zero());
    for (int k = 1; k <= n; ++k) {
      const State s = StateAt<State>(x + StateIndex(j, k));
      const double* mu = lambda + PathRow(j, k);
      for (int p = 0; p < path_count; ++p) {
        StateMatrix hessian;
        along_[j][p]->Evaluate(s, nullptr, &hessian);
        node_hessians[k] += mu[p] * hessian;
      }
    }
    StateMatrix& end_hessian = node_hessians[n];
    const State end = StateAt<State>(x + StateIndex(j, n));
    const double* mu = lambda + EndRow(j) + EqualityCount(j);
    for (int p = 0; p < InequalityCount(j); ++p) {
      StateMatrix hessian;
      within_[j][p]->Evaluate(end, nullptr, &hessian);
      end_hessian += mu[p] * hessian;
    }
    for (int k = 0; k <= n; ++k) {
      const State weight = k < n ? State(q * dt_s) : end_weights_[j];
      for (int i = 0; i < kStates; ++i) out[i] = obj_factor * weight[i] + node_hessians[k](i, i);
      if (k < n) {
        // d2/dpsi2 of -dt (V cos psi, V sin psi) weighted by the step's multipliers (the wind is
        // constant: no second derivative).
        const double heading = x[StateIndex(j, k) + 2];
        const double* l = lam + kStates * k;
        out[2] += dt_s * v * (l[0] * std::cos(heading) + l[1] * std::sin(heading));
      }
      out += kStates;
    }
    for (int k = 0; k < n; ++k) {
      const double heading = x[StateIndex(j, k) + 2];
      const State e = ErrorTo(x + StateIndex(j, k), segment.target);
      const double* u = x + ControlIndex(j, k);
      const double* l = lam + kStates * k;
      for (int c = 0; c < kControls; ++c) *out++ = obj_factor * r[c] * dt_s;  // u-u
      for (int i = 0; i < kStates; ++i) {
        *out = obj_factor * q[i] * e[i] / n;  // theta-x_i
        if (i == 2) *out += v * (l[0] * std::sin(heading) - l[1] * std::cos(heading)) / n;
        ++out;
      }
      *out++ = obj_factor * r[0] * u[0] / n - l[2] / (v * n);  // theta-a_y
      for (int c = 1; c < kControls; ++c) {
        *out++ = obj_factor * r[c] * u[c] / n - l[2 + c] / n;  // theta-w: z' = w
      }
    }
    if (InequalityCount(j) > 0 || path_count > 0) {
      for (int i = 1; i < kStates; ++i) {
        for (int l = 0; l < i; ++l) *out++ = end_hessian(i, l);
      }
    }
    if (path_count > 0) {
      for (int k = 1; k < n; ++k) {
        for (int i = 1; i < kStates; ++i) {
          for (int l = 0; l < i; ++l) *out++ = node_hessians[k](i, l);
        }
      }
    }
  }
}

template <class Model>
EndMultipliers<Model> Transcription<Model>::Multipliers(const double* lambda) const {
  // Ipopt's Lagrangian is f + lambda^T g, with lambda >= 0 on an active upper bound g <= 0:
  // core's convention already (its stationarity is grad f + lambda grad e + mu grad c = 0).
  EndMultipliers<Model> m;
  m.equal.assign(num_segments(), State::Zero());
  m.within.resize(num_segments());
  for (int j = 0; j < num_segments(); ++j) {
    const double* row = lambda + EndRow(j);
    for (int i = 0; i < kStates; ++i) {
      if (equal_[j][i] > 0.0) m.equal[j][i] = *row++;
    }
    m.within[j].assign(row, row + InequalityCount(j));
  }
  m.along.resize(num_segments());
  for (int j = 0; j < num_segments(); ++j) {
    const double* first = lambda + PathRow(j, 1);
    m.along[j].assign(first, first + Steps(j) * PathInequalityCount(j));
  }
  return m;
}

template <class Model>
typename Model::State Transcription<Model>::EndDefect(const double* x, int segment) const {
  return ErrorTo(x + StateIndex(segment, Steps(segment)), problem_.segments[segment].target);
}

template class Transcription<PlanarUav>;
template class Transcription<DubinsAirplane>;

namespace {

using Ipopt::Index;
using Ipopt::Number;

// Adapts the transcription to Ipopt's TNLP interface and keeps the final point.
template <class Model>
class TranscriptionTnlp : public Ipopt::TNLP {
 public:
  TranscriptionTnlp(const Transcription<Model>* nlp, PeerStart start) : nlp_(nlp), start_(start) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nlp_->num_variables();
    m = nlp_->num_constraints();
    nnz_jac_g = static_cast<Index>(nlp_->JacobianPattern().rows.size());
    nnz_h_lag = static_cast<Index>(nlp_->HessianPattern().rows.size());
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index /*n*/, Number* x_l, Number* x_u, Index /*m*/, Number* g_l,
                       Number* g_u) override {
    nlp_->VariableBounds(x_l, x_u);
    nlp_->ConstraintBounds(g_l, g_u);
    return true;
  }
  bool get_starting_point(Index /*n*/, bool init_x, Number* x, bool init_z, Number* /*z_L*/,
                          Number* /*z_U*/, Index /*m*/, bool init_lambda,
                          Number* /*lambda*/) override {
    if (init_z || init_lambda || !init_x) return false;  // only a primal start is provided
    if (start_ == PeerStart::kStraightLine) {
      nlp_->StraightLinePoint(x);
    } else {
      nlp_->InitialPoint(x);
    }
    return true;
  }
  bool eval_f(Index /*n*/, const Number* x, bool /*new_x*/, Number& obj_value) override {
    obj_value = nlp_->Objective(x);
    return std::isfinite(obj_value);
  }
  bool eval_grad_f(Index /*n*/, const Number* x, bool /*new_x*/, Number* grad_f) override {
    nlp_->ObjectiveGradient(x, grad_f);
    return true;
  }
  bool eval_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Number* g) override {
    nlp_->Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Index /*nele_jac*/,
                  Index* i_row, Index* j_col, Number* values) override {
    if (values == nullptr) {
      CopyPattern(nlp_->JacobianPattern(), i_row, j_col);
    } else {
      nlp_->JacobianValues(x, values);
    }
    return true;
  }
  bool eval_h(Index /*n*/, const Number* x, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* lambda, bool /*new_lambda*/, Index /*nele_hess*/, Index* i_row,
              Index* j_col, Number* values) override {
    if (values == nullptr) {
      CopyPattern(nlp_->HessianPattern(), i_row, j_col);
    } else {
      nlp_->HessianValues(x, obj_factor, lambda, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn /*status*/, Index n, const Number* x,
                         const Number* /*z_L*/, const Number* /*z_U*/, Index m, const Number* g,
                         const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    solution_.assign(x, x + n);
    lambda_.assign(lambda, lambda + m);
    std::vector<double> lower(m), upper(m);
    nlp_->ConstraintBounds(lower.data(), upper.data());
    max_violation_ = 0.0;
    for (Index i = 0; i < m; ++i) {
      max_violation_ = std::max({max_violation_, g[i] - upper[i], lower[i] - g[i]});
    }
    cost_ = obj_value;
  }

  const std::vector<double>& solution() const { return solution_; }
  const std::vector<double>& lambda() const { return lambda_; }
  double max_violation() const { return max_violation_; }
  double cost() const { return cost_; }

 private:
  static void CopyPattern(const SparsityPattern& pattern, Index* rows, Index* cols) {
    std::copy(pattern.rows.begin(), pattern.rows.end(), rows);
    std::copy(pattern.cols.begin(), pattern.cols.end(), cols);
  }

  const Transcription<Model>* nlp_;
  PeerStart start_;
  std::vector<double> solution_;
  std::vector<double> lambda_;
  double max_violation_ = 0.0;
  double cost_ = 0.0;
};

std::string StatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    default:
      return absl::StrCat("Ipopt status ", static_cast<int>(status));
  }
}

void SetOptions(const IpoptPeerOptions& options, Ipopt::OptionsList& list) {
  list.SetStringValue("sb", "yes");  // no banner
  list.SetNumericValue("tol", options.tolerance);
  list.SetNumericValue("bound_relax_factor", options.bound_relax_factor);
  list.SetIntegerValue("max_iter", options.max_iterations);
  list.SetIntegerValue("print_level", options.print_level);
  list.SetStringValue("hessian_approximation", "exact");
  list.SetStringValue("linear_solver", "mumps");
  list.SetStringValue("derivative_test", options.derivative_test);
  if (options.derivative_test != "none") {
    list.SetNumericValue("derivative_test_tol", 1e-5);
    list.SetStringValue("derivative_test_print_all", "no");
  }
  if (!options.output_file.empty()) {
    list.SetStringValue("output_file", options.output_file);
    list.SetIntegerValue("file_print_level", 5);
  }
}

template <class Model>
absl::StatusOr<IpoptPeerResultOf<Model>> Solve(const Problem<Model>& problem,
                                               const EndConstraints<Model>& constraints,
                                               const IpoptPeerOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  absl::StatusOr<Transcription<Model>> nlp = Transcription<Model>::Create(problem, constraints);
  if (!nlp.ok()) return nlp.status();
  if (!(options.tolerance > 0)) return absl::InvalidArgumentError("tolerance must be > 0");
  if (options.max_iterations < 0) return absl::InvalidArgumentError("max_iterations must be >= 0");
  if (!(options.bound_relax_factor >= 0)) {
    return absl::InvalidArgumentError("bound_relax_factor must be >= 0");
  }

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  SetOptions(options, *app->Options());
  // No options file: a stray ./ipopt.opt must not change what is measured.
  if (Ipopt::ApplicationReturnStatus init = app->Initialize(std::string());
      init != Ipopt::Solve_Succeeded) {
    return absl::InternalError(absl::StrCat("Ipopt Initialize failed: ", StatusName(init)));
  }
  Ipopt::SmartPtr<TranscriptionTnlp<Model>> tnlp =
      new TranscriptionTnlp<Model>(&*nlp, options.start);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(Ipopt::GetRawPtr(tnlp));

  IpoptPeerResultOf<Model> result;
  result.status = StatusName(status);
  result.solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); Ipopt::IsValid(stats)) {
    result.iterations = stats->IterationCount();
  }
  if (tnlp->solution().size() == static_cast<size_t>(nlp->num_variables())) {
    result.solution = tnlp->solution();
    result.cost = tnlp->cost();
    result.max_constraint_violation = tnlp->max_violation();
    for (int j = 0; j < nlp->num_segments(); ++j) {
      result.durations_s.push_back(nlp->Duration(result.solution.data(), j));
      result.end_defects.push_back(nlp->EndDefect(result.solution.data(), j));
    }
    result.end_multipliers = nlp->Multipliers(tnlp->lambda().data());
  } else if (result.solved) {
    return absl::InternalError("Ipopt reported success without a final point");
  }
  result.solve_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_time)
          .count();
  return result;
}

}  // namespace

absl::StatusOr<IpoptPeerResult> SolveWithIpopt(const Problem<PlanarUav>& problem,
                                               const IpoptPeerOptions& options) {
  return Solve(problem, EndConstraints<PlanarUav>{}, options);
}

absl::StatusOr<IpoptPeerResult> SolveWithIpopt(const Problem<PlanarUav>& problem,
                                               const EndConstraints<PlanarUav>& constraints,
                                               const IpoptPeerOptions& options) {
  return Solve(problem, constraints, options);
}

absl::StatusOr<AirplanePeerResult> SolveWithIpopt(const Problem<DubinsAirplane>& problem,
                                                  const IpoptPeerOptions& options) {
  return Solve(problem, EndConstraints<DubinsAirplane>{}, options);
}

absl::StatusOr<AirplanePeerResult> SolveWithIpopt(const Problem<DubinsAirplane>& problem,
                                                  const EndConstraints<DubinsAirplane>& constraints,
                                                  const IpoptPeerOptions& options) {
  return Solve(problem, constraints, options);
}

}  // namespace mspddp::peer
