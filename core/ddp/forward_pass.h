#pragma once

// Forward passes: the first iterate's rollout, and the line search's trial rollouts of the blocks
// with their feedback gains, into ws->trial.

#include <algorithm>
#include <array>
#include <utility>

#include "core/ddp/blocks.h"
#include "core/ddp/merit.h"
#include "core/ddp/workspace.h"
#include "core/initial_guess.h"
#include "core/model_hooks.h"
#include "core/problem.h"

namespace mspddp::ddp {

// Rolls the initial iterate's controls out from each segment's initial shooting state (the start
// for the first, the previous target for the others) into ws->current, and evaluates it.
template <class Model>
void RollOutInitial(const Problem<Model>& problem, const InitialIterate<Model>& initial,
                    const Merit& merit, Workspace<Model>* ws) {
  Iterate<Model>& it = ws->current;
  const Layout& layout = ws->layout;
  for (int j = 0; j < static_cast<int>(problem.segments.size()); ++j) {
    const Segment<Model>& segment = problem.segments[j];
    const double duration_s = initial.durations_s[j];
    it.durations_s[j] = duration_s;
    const double dt_s = duration_s / segment.steps;
    typename RolloutOf<Model>::type rollout(problem.model, SegmentStart(problem, j));
    const int sx = layout.state_offset[j], su = layout.control_offset[j];
    for (int k = 0; k < segment.steps; ++k) {
      const typename Model::Control& u = initial.controls[su + k];
      it.xs[sx + k] = rollout.state();
      it.us[su + k] = u;
      it.xdots[su + k] = rollout.Step(u, dt_s);
    }
    it.xs[sx + segment.steps] = rollout.state();
  }
  Evaluate(problem, layout, merit, &it);
}

// The nonlinear rollout of one segment for a step of size alpha, one step at a time, so that the
// independent rollouts of several segments can be interleaved (RolloutLanes): each is a chain of
// dependent operations, so that one alone leaves most of the core idle.
template <class Model>
class Lane {
 public:
  using State = typename Model::State;
  using Control = typename Model::Control;
  using Gain = typename Workspace<Model>::Gain;

  // Segment j's rollout into `out`: the duration first (at its node), then the controls with
  // their feedback on the state and duration steps. In the continuous mode the segment starts a
  // fraction (1 - alpha) of its gap away from the previous segment's new end, so alpha = 1 closes
  // every gap (that end must be rolled out already).
  Lane(const Problem<Model>& problem, const Workspace<Model>& ws, int j, double alpha,
       Iterate<Model>* out)
      : rollout_(problem.model, LaneStart(problem, ws, j, alpha, *out)),
        steps_(problem.segments[j].steps),
        alpha_(alpha),
        u_min_(problem.control_min),
        u_max_(problem.control_max),
        xs_(ws.current.xs.data() + ws.layout.state_offset[j]),
        us_(ws.current.us.data() + ws.layout.control_offset[j]),
        ks_(ws.k.data() + ws.layout.control_offset[j]),
        Ks_(ws.K.data() + ws.layout.control_offset[j]),
        K_thetas_(ws.K_theta.data() + ws.layout.control_offset[j]),
        xs_out_(out->xs.data() + ws.layout.state_offset[j]),
        us_out_(out->us.data() + ws.layout.control_offset[j]),
        xdots_out_(out->xdots.data() + ws.layout.control_offset[j]) {
    const Segment<Model>& segment = problem.segments[j];
    const double theta0_s = ws.current.durations_s[j];
    double theta_s = theta0_s;
    if (segment.duration_free) {
      const State dx_node = problem.model.Difference(rollout_.state(), *xs_);
      theta_s = std::clamp(theta_s + alpha * ws.node_k_theta[j] + ws.node_K_theta[j].dot(dx_node),
                           segment.min_duration_s, segment.max_duration_s);
    }
    out->durations_s[j] = theta_s;
    dtheta_s_ = theta_s - theta0_s;
    dt_s_ = theta_s / segment.steps;
  }

  int steps() const { return steps_; }
  [[gnu::always_inline]] void Step(int k) {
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
  static State LaneStart(const Problem<Model>& problem, const Workspace<Model>& ws, int j,
                         double alpha, const Iterate<Model>& out) {
    const int sx = ws.layout.state_offset[j];
    if (problem.shooting != ShootingMode::kContinuous || j == 0) return ws.current.xs[sx];
    // Expressed next to the current shooting state (its heading's branch, for a model whose
    // Difference wraps angles): the feedback acts on the plain x - x_current, and the previous
    // end's heading may lie 2 pi away from the shooting state's (a 2 pi "error" then sent the
    // first step into a loop; seed 58 of the peer's hard missions).
    const State start = out.xs[sx - 1] - (1.0 - alpha) * ws.current.gaps[j];
    return ws.current.xs[sx] + problem.model.Difference(start, ws.current.xs[sx]);
  }

  typename RolloutOf<Model>::type rollout_;
  int steps_;
  double alpha_, dtheta_s_ = 0.0, dt_s_ = 0.0;
  Control u_min_, u_max_;
  // Locals for the vectors' data, which the stores could otherwise alias (the compiler would
  // reload them at every step).
  const State* __restrict xs_;
  const Control* __restrict us_;
  const Control* __restrict ks_;
  const Gain* __restrict Ks_;
  const Control* __restrict K_thetas_;
  State* __restrict xs_out_;
  Control* __restrict us_out_;
  State* __restrict xdots_out_;
};

// The rollouts of segments[I] with step sizes alphas[I] into ws->trial, interleaved step by step.
template <class Model, size_t... I>
void RolloutLanes(const Problem<Model>& problem, const int* segments, const double* alphas,
                  Workspace<Model>* ws, std::index_sequence<I...>) {
  Lane<Model> lanes[] = {Lane<Model>(problem, *ws, segments[I], alphas[I], &ws->trial)...};
  const int steps = std::max({lanes[I].steps()...});
  for (int k = 0; k < steps; ++k) {
    ((k < lanes[I].steps() ? lanes[I].Step(k) : void()), ...);
  }
  (lanes[I].Finish(), ...);
  (EvaluateSegment(problem, ws->layout, segments[I], &ws->trial), ...);
}

// Rolls the blocks out, each with its own step size, into ws->trial. Independent segments (of
// different blocks) are interleaved in pairs (three lanes no longer fit the registers); a block's
// own segments follow each other.
template <class Model>
void RolloutBlocks(const Problem<Model>& problem, Block* const* blocks, int count,
                   Workspace<Model>* ws) {
  std::array<int, 2> segments;
  std::array<double, 2> alphas;
  int lanes = 0;
  const auto flush = [&] {
    if (lanes == 2) {
      RolloutLanes(problem, segments.data(), alphas.data(), ws, std::make_index_sequence<2>());
    } else if (lanes == 1) {
      RolloutLanes(problem, segments.data(), alphas.data(), ws, std::make_index_sequence<1>());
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

// Copies segment j of `from` into `to` (the segment keeps that iterate).
template <class Model>
void CopySegment(const Problem<Model>& problem, const Layout& layout, int j,
                 const Iterate<Model>& from, Iterate<Model>* to) {
  const int steps = problem.segments[j].steps;
  const int sx = layout.state_offset[j], su = layout.control_offset[j];
  std::copy_n(from.xs.begin() + sx, steps + 1, to->xs.begin() + sx);
  std::copy_n(from.us.begin() + su, steps, to->us.begin() + su);
  std::copy_n(from.xdots.begin() + su, steps, to->xdots.begin() + su);
  to->durations_s[j] = from.durations_s[j];
  to->end_defects[j] = from.end_defects[j];
  to->gaps[j] = from.gaps[j];
  to->segment_costs[j] = from.segment_costs[j];
}

}  // namespace mspddp::ddp
