#pragma once

#include <vector>

namespace mspddp {

// A smooth cost on one state beyond the quadratic penalties: what an augmented Lagrangian adds for
// the inequality constraints on a segment's end (core/augmented_lagrangian.h).
template <class Model>
class StateCost {
 public:
  virtual ~StateCost() = default;
  // The cost at x. With non-null pointers, its gradient and a positive semidefinite Hessian (the
  // backward pass needs one) are added to *gradient and *hessian.
  virtual double Add(const typename Model::State& x, typename Model::State* gradient,
                     typename Model::StateMatrix* hessian) const = 0;
};

// A cost on the states along one segment, node by node: what an augmented Lagrangian adds for the
// inequality constraints on the path (the zones, core/augmented_lagrangian.h).
template <class Model>
class PathCost {
 public:
  virtual ~PathCost() = default;
  // The cost at node k = 1..steps of the segment (k = steps: its end), state x. With non-null
  // pointers, its gradient and a positive semidefinite Hessian are added to *gradient and *hessian.
  virtual double Add(int node, const typename Model::State& x, typename Model::State* gradient,
                     typename Model::StateMatrix* hessian) const = 0;
  // Add at every node k = 1..steps of a segment, nodes[k - 1] the state at node k, summed; with
  // non-null arrays, node k's gradient and Hessian are added to gradients[k - 1] and
  // hessians[k - 1]. *active (where given) is set false when the derivatives are zero at every
  // node: the backward pass then treats the segment as having no path cost. A cost can override
  // it to pass over what is far from the whole segment.
  virtual double AddSegment(const typename Model::State* nodes, int steps,
                            typename Model::State* gradients, typename Model::StateMatrix* hessians,
                            bool* active) const {
    double total = 0.0;
    for (int k = 1; k <= steps; ++k) {
      total += Add(k, nodes[k - 1], gradients != nullptr ? &gradients[k - 1] : nullptr,
                   hessians != nullptr ? &hessians[k - 1] : nullptr);
    }
    if (active != nullptr) *active = true;
    return total;
  }
};

// How the state at the start of each segment after the first (its shooting state) is treated.
enum class ShootingMode {
  // The paper's formulation: segment j+1 starts exactly at waypoint j's pose; the mismatch between
  // segment j's end and that pose is penalised (the defect of Table 4). Segments are decoupled.
  kPinnedAtWaypoints,
  // Shooting states are decision variables joined to the previous segment's end by defects (gaps)
  // that the solver closes; the waypoint penalty acts on the segment end. The flown path is
  // continuous once converged.
  kContinuous,
};

// The controls the first iterate is rolled out with (when Problem::initial_controls is empty).
enum class InitialGuess {
  // Each segment follows the model's guess of its path (PathGuessOf in core/model_hooks.h; for
  // PlanarUav the biarc that meets the target's position and heading, core/biarc.h), flown in
  // its initial duration.
  kPath,
  // Each segment turns steadily by its heading change (the shorter way) over its initial
  // duration: starts the solver in the basin of the optimum without loops.
  kSteadyTurn,
  kZero,  // the paper's initial guess
  // Each segment follows the model's shortest path at its turn-rate limit (for PlanarUav the
  // Dubins path, core/dubins.h), kPath's for a model without one: the minimum-time path, and
  // the start when time has a weight.
  kShortestPath,
};

// One trajectory segment: flown in `steps` forward-Euler steps of duration_s / steps each.
template <class Model>
struct Segment {
  using State = typename Model::State;
  int steps = 180;
  State target = State::Zero();  // pose at the segment's end: its waypoint, or the goal
  State endpoint_weight = State::Constant(20.0);  // diagonal of W in 1/2 e^T W e
  // lambda in a further lambda^T e: the multiplier of an augmented Lagrangian that makes the
  // target a hard constraint (core/augmented_lagrangian.h); zero in the paper's formulation.
  State endpoint_multiplier = State::Zero();
  // A further cost on the segment's end state, or none; not owned (it outlives the solve).
  const StateCost<Model>* end_cost = nullptr;
  // A further cost on every state after the segment's first, or none; not owned.
  const PathCost<Model>* path_cost = nullptr;
  double initial_duration_s = 18.0;
  double min_duration_s = 5.0;
  double max_duration_s = 38.0;
  bool duration_free = true;  // MSPDDP optimises it; MSDDP keeps initial_duration_s
  // In the pinned mode, the solve keeps the segment's first iterate (its controls and duration)
  // and does no work on it: a warm start's segment that the edit did not change
  // (core/warm_start.h). Ignored in the continuous mode, where the segments are coupled.
  bool keep = false;
};

template <class Model>
struct Problem {
  using State = typename Model::State;
  using Control = typename Model::Control;

  Model model;
  State start = State::Zero();
  std::vector<Segment<Model>> segments;
  Control control_weight = Control::Ones();  // diagonal of R in 1/2 u^T R u dt
  State state_weight = State::Zero();        // diagonal of Q_s in 1/2 e^T Q_s e dt, e vs target
  // Cost per second of flight: time_weight * duration_s added for every segment (minimum time);
  // 0 is the paper's cost.
  double time_weight = 0.0;
  Control control_min = Control::Constant(-1e300);
  Control control_max = Control::Constant(1e300);
  ShootingMode shooting = ShootingMode::kPinnedAtWaypoints;
  InitialGuess initial_guess = InitialGuess::kPath;
  // Initial controls, one per step over all segments; empty means initial_guess decides.
  std::vector<Control> initial_controls;
  // In the continuous mode, where each segment's first iterate starts (its shooting state), one
  // per segment: a warm start's. Empty: SegmentStart's default.
  std::vector<State> initial_starts;

  int TotalSteps() const {
    int total = 0;
    for (const auto& segment : segments) total += segment.steps;
    return total;
  }
};

// The state segment j's first iterate starts from: the start for the first segment, the previous
// segment's target for the others (in the pinned mode, always), or in the continuous mode the
// problem's initial_starts where given.
template <class Model>
typename Model::State SegmentStart(const Problem<Model>& problem, int j) {
  if (j == 0) return problem.start;
  if (problem.shooting == ShootingMode::kContinuous && !problem.initial_starts.empty()) {
    return problem.initial_starts[j];
  }
  return problem.segments[j - 1].target;
}

}  // namespace mspddp
