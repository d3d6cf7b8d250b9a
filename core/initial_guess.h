#pragma once

// The first iterates: each segment's durations and controls before the first iteration, from the
// model's guess of the path (for PlanarUav the biarc), a steady turn (optionally looping), zero
// controls, or the problem's own initial controls. Shared by the solver (core/multi_start.h) and
// the Ipopt peer (bench/ipopt_peer.cc), so that both start from the same point.

#include <algorithm>
#include <optional>
#include <span>
#include <vector>

#include "core/model_hooks.h"
#include "core/problem.h"

namespace mspddp {

template <class Model>
struct InitialIterate {
  std::vector<double> durations_s;                // one per segment
  std::vector<typename Model::Control> controls;  // one per step over all segments
};

// Which first iterate to build.
struct GuessSpec {
  InitialGuess guess = InitialGuess::kPath;
  // Extra full turns in each segment's steady turn (positive: left); empty means none.
  std::span<const int> loops;
  // Where set, every free segment starts at this duration (within its bounds) instead of its
  // initial_duration_s.
  std::optional<double> duration_s;
  // For kShortestPath: widen the turns until each path lasts its duration (ShortestPathGuess).
  bool fill_duration = false;
};

// A segment's first duration under `spec`.
template <class Model>
double StartDuration(const Segment<Model>& segment, const GuessSpec& spec) {
  if (!spec.duration_s || !segment.duration_free) return segment.initial_duration_s;
  return std::clamp(*spec.duration_s, segment.min_duration_s, segment.max_duration_s);
}

// Fills `out` (reusing its storage): the problem's initial controls where it has them, else the
// guess's, each clamped to the control box; the control of a step is the guess's at the step's
// midpoint.
template <class Model>
void MakeInitialIterate(const Problem<Model>& problem, const GuessSpec& spec,
                        InitialIterate<Model>* out) {
  using Control = typename Model::Control;
  const int segments = static_cast<int>(problem.segments.size());
  out->durations_s.resize(segments);
  out->controls.resize(problem.TotalSteps());
  int ku = 0;
  for (int j = 0; j < segments; ++j) {
    const Segment<Model>& segment = problem.segments[j];
    const double duration_s = StartDuration(segment, spec);
    out->durations_s[j] = duration_s;
    const int loops = spec.loops.empty() ? 0 : spec.loops[j];
    const typename Model::State from = SegmentStart(problem, j);
    const typename PathGuessOf<Model>::type path(problem.model, from, segment.target, duration_s,
                                                 loops);
    const SteadyTurnGuess<Model> turn(problem.model, from, segment.target, duration_s, loops);
    const auto shortest = [&] {
      if constexpr (requires { typename Model::ShortestPathGuess; }) {
        return typename Model::ShortestPathGuess(problem.model, from, segment.target, duration_s,
                                                 problem.control_max[0], spec.fill_duration);
      } else {
        return path;
      }
    }();
    for (int k = 0; k < segment.steps; ++k, ++ku) {
      const double fraction = (k + 0.5) / segment.steps;  // the step's midpoint
      Control u = Control::Zero();
      if (!problem.initial_controls.empty()) {
        u = problem.initial_controls[ku];
      } else if (spec.guess == InitialGuess::kPath) {
        u = path.At(fraction);
      } else if (spec.guess == InitialGuess::kShortestPath) {
        u = shortest.At(fraction);
      } else if (spec.guess == InitialGuess::kSteadyTurn) {
        u = turn.At(fraction);
      }
      out->controls[ku] = u.cwiseMax(problem.control_min).cwiseMin(problem.control_max);
    }
  }
}

}  // namespace mspddp
