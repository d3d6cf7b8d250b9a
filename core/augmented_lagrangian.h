#pragma once

// Constraints on segment ends by an augmented Lagrangian around the MSPDDP solver: equalities on
// chosen components of a segment's end defect (a hard waypoint: defect 0, its heading too unless
// free) and inequalities c(x_end) <= 0 (core/inequality.h: an acceptance radius). Each outer
// iteration is an ordinary solve, warm-started from the previous one, with
//   lambda^T e + rho/2 |e|^2                           on each equality's component e,
//   (max(0, mu + rho c)^2 - mu^2) / (2 rho)            on each inequality (projected multiplier),
// then lambda += rho e, mu = max(0, mu + rho c), and rho grows while the violation does not
// shrink fast enough (Nocedal & Wright, Algorithm 17.4; the inequality form is ALTRO's and
// aligator's).

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/al_terms.h"
#include "core/inequality.h"
#include "core/problem.h"
#include "core/solver.h"

namespace mspddp {

template <class Model>
struct EndConstraints {
  using State = typename Model::State;
  // Per segment: 1 on the components of the end defect that must vanish, 0 on those the problem
  // penalises as it says (an empty vector: no equalities).
  std::vector<State> equal;
  // Per segment: inequalities on the end state, not owned (an empty vector: none).
  std::vector<std::vector<const Inequality<Model>*>> within;
  // Per segment: inequalities on the state at every node after the segment's first, k = 1..N
  // (the end too; the first is the previous segment's end or the start), not owned (an empty
  // vector: none): the zones (core/zone_constraint.h).
  std::vector<std::vector<const Inequality<Model>*>> along;
};

struct AugmentedLagrangianOptions {
  double tolerance = 1e-6;        // on every violation: |e| (infinity norm) and max(0, c)
  double initial_penalty = 20.0;  // rho, the paper's endpoint weight
  double penalty_factor = 10.0;   // rho grows when the violation does not shrink enough
  double max_penalty = 1e8;
  int max_outer_iterations = 20;
  // Outer iterations in a row without a 1% smaller violation (the penalty growing tenfold in
  // each), after which the constraints are given up as unreachable: an unreachable goal would
  // otherwise cost every remaining outer iteration.
  int max_stalled_iterations = 3;
};

// The multipliers the solve ended with, per segment: the equalities' (one per state component,
// zero where there is none), the end inequalities' and the path inequalities' (>= 0, zero where
// inactive; along[j][(k - 1) * n + i] for inequality i of n at node k).
template <class Model>
struct EndMultipliers {
  std::vector<typename Model::State> equal;
  std::vector<std::vector<double>> within;
  std::vector<std::vector<double>> along;
  double violation = 0.0;  // the largest violation left (m for the zones): met below tolerance
};

// Makes `problem`'s first iterate the solved `result` of it: its controls, durations and (for the
// continuous mode) shooting states.
template <class Model>
void WarmStart(const Result<Model>& result, Problem<Model>* problem) {
  const int segments = static_cast<int>(problem->segments.size());
  problem->initial_controls.assign(result.controls.begin(),
                                   result.controls.begin() + problem->TotalSteps());
  problem->initial_starts.resize(segments);
  for (int j = 0, point = 0; j < segments; point += problem->segments[j++].steps) {
    problem->segments[j].initial_duration_s = result.segments[j].duration_s;
    problem->initial_starts[j] = result.states[point];
  }
}

// Solves `problem` under `constraints`. The result's cost is the problem's cost without the
// constraints' terms (equality components at zero weight), its defects are measured against the
// original targets, and its iterations and solve time count every inner solve. Its status is the
// last inner solve's; when the constraints are not met to the tolerance the message says by how
// much (the caller's verdict, core/verdict.h, then says which target is missed).
// `multipliers_in`, where given and shaped as these constraints' (one entry per segment, as many
// path and end inequalities), starts the multipliers there instead of at zero: a re-solve of
// nearly the same problem (the zone rounds' tightened margins) then needs few outer iterations,
// but can break down where zero would not (the zone rounds then re-solve from zero).
template <class Model>
absl::Status SolveWithEndConstraints(Solver<Model>* solver, const Problem<Model>& problem,
                                     const EndConstraints<Model>& constraints,
                                     const SolveOptions& options,
                                     const AugmentedLagrangianOptions& al, Result<Model>* result,
                                     EndMultipliers<Model>* multipliers_out = nullptr,
                                     const EndMultipliers<Model>* multipliers_in = nullptr) {
  using State = typename Model::State;
  const int segments = static_cast<int>(problem.segments.size());
  const auto count_ok = [&](size_t n) { return n == 0 || static_cast<int>(n) == segments; };
  if (!count_ok(constraints.equal.size()) || !count_ok(constraints.within.size()) ||
      !count_ok(constraints.along.size())) {
    return absl::InvalidArgumentError("constraints: need none or one entry per segment");
  }
  Problem<Model> working = problem;
  EndMultipliers<Model> m;
  m.equal.assign(segments, State::Zero());
  m.within.resize(segments);
  std::vector<internal::InequalityTerms<Model>> terms(segments);
  for (int j = 0; j < segments; ++j) {
    if (constraints.within.empty() || constraints.within[j].empty()) continue;
    m.within[j].assign(constraints.within[j].size(), 0.0);
    terms[j].inequalities = &constraints.within[j];
    terms[j].multipliers = &m.within[j];
    working.segments[j].end_cost = &terms[j];
  }
  std::vector<internal::PathTerms<Model>> paths(segments);
  for (int j = 0; j < segments; ++j) {
    if (constraints.along.empty() || constraints.along[j].empty()) continue;
    paths[j].inequalities = &constraints.along[j];
    paths[j].multipliers.assign(problem.segments[j].steps * constraints.along[j].size(), 0.0);
    working.segments[j].path_cost = &paths[j];
  }
  if (multipliers_in != nullptr && static_cast<int>(multipliers_in->equal.size()) == segments &&
      static_cast<int>(multipliers_in->within.size()) == segments &&
      static_cast<int>(multipliers_in->along.size()) == segments) {
    bool shaped = true;
    for (int j = 0; j < segments; ++j) {
      shaped = shaped && multipliers_in->within[j].size() == m.within[j].size() &&
               multipliers_in->along[j].size() == paths[j].multipliers.size();
    }
    if (shaped) {
      m.equal = multipliers_in->equal;
      m.within = multipliers_in->within;
      for (int j = 0; j < segments; ++j) paths[j].multipliers = multipliers_in->along[j];
    }
  }
  for (int j = 0; j < segments; ++j) {
    // The zones' margins stay as they are through this solve.
    if (paths[j].inequalities != nullptr) paths[j].CacheBounds();
  }
  const auto mask = [&](int j) {
    return constraints.equal.empty() ? State::Zero().eval() : constraints.equal[j];
  };
  int iterations = 0;
  double solve_ms = 0.0;  // of the inner solves so far
  double penalty = al.initial_penalty;
  double previous = std::numeric_limits<double>::infinity();
  int stalled = 0;
  double violation = 0.0;
  std::vector<double> start_s;  // each segment's initial duration in the first inner solve
  std::vector<State> nodes;     // a segment's states at its nodes 1..steps (scratch)
  for (int outer = 0; outer < al.max_outer_iterations; ++outer) {
    for (int j = 0; j < segments; ++j) {
      const State hard = mask(j);
      Segment<Model>& segment = working.segments[j];
      for (int i = 0; i < hard.size(); ++i) {
        segment.endpoint_weight[i] =
            hard[i] > 0.0 ? penalty : problem.segments[j].endpoint_weight[i];
      }
      segment.endpoint_multiplier = m.equal[j];
      terms[j].penalty = penalty;
      paths[j].penalty = penalty;
    }
    // The plan's budget is shared: what is left of it, each solve at most max_iterations.
    const SolveOptions inner = NextSolveOptions(options, &iterations, &solve_ms);
    if (inner.max_iterations <= 0) {
      result->status = SolveStatus::kMaxIterations;
      break;
    }
    if (absl::Status status = solver->Solve(working, inner, result); !status.ok()) return status;
    // The first inner solve's start is the plan's; later ones start where the last one ended.
    if (outer == 0) {
      for (const auto& segment : result->segments) start_s.push_back(segment.initial_duration_s);
    }
    for (int j = 0; j < segments; ++j) result->segments[j].initial_duration_s = start_s[j];
    iterations += result->iterations;
    solve_ms += result->solve_time_ms;
    result->solve_time_ms = solve_ms;  // all the inner solves', not the last one's
    result->iterations = iterations;
    violation = 0.0;
    for (int j = 0, point = 0; j < segments; point += problem.segments[j++].steps) {
      if (paths[j].inequalities == nullptr) continue;
      const int steps = problem.segments[j].steps;
      const auto node_state = [&](int k) -> const State& {
        return k < steps ? result->states[point + k] : result->segments[j].end_state;
      };
      nodes.clear();
      for (int k = 1; k <= steps; ++k) nodes.push_back(node_state(k));
      result->cost -= paths[j].AddSegment(nodes.data(), steps, nullptr, nullptr, nullptr);
      violation = std::max(violation, paths[j].Update(steps, node_state));
    }
    for (int j = 0; j < segments; ++j) {
      const State hard = mask(j);
      // The constraints' terms are no part of the problem's cost.
      const State e = result->segments[j].end_defect.cwiseProduct(hard);
      result->cost -= 0.5 * penalty * e.squaredNorm() + m.equal[j].dot(e);
      m.equal[j] += penalty * e;
      violation = std::max(violation, e.template lpNorm<Eigen::Infinity>());
      if (terms[j].inequalities == nullptr) continue;
      const State& x = result->segments[j].end_state;
      result->cost -= terms[j].Add(x, nullptr, nullptr);
      for (size_t i = 0; i < m.within[j].size(); ++i) {
        const double c = (*terms[j].inequalities)[i]->Evaluate(x, nullptr, nullptr);
        m.within[j][i] = std::max(0.0, m.within[j][i] + penalty * c);
        violation = std::max(violation, c);
      }
    }
    if (result->status == SolveStatus::kStopped || result->status == SolveStatus::kFailed) break;
    if (violation < al.tolerance) break;
    if (violation > 0.99 * previous) {
      if (++stalled >= al.max_stalled_iterations) break;
    } else {
      stalled = 0;
    }
    if (violation > 0.25 * previous)
      penalty = std::min(penalty * al.penalty_factor, al.max_penalty);
    previous = violation;
    WarmStart(*result, &working);  // the next outer iteration begins where this one ended
  }
  if (!(violation < al.tolerance) && result->status != SolveStatus::kStopped &&
      result->status != SolveStatus::kFailed) {
    result->message =
        absl::StrFormat("the constraints are met only to %.3g (tolerance %g) after %d iterations",
                        violation, al.tolerance, iterations);
  }
  if (result->status == SolveStatus::kMaxIterations && iterations >= options.max_plan_iterations) {
    // The budget spent is the whole plan's (every outer iteration's inner solve).
    result->message = violation < al.tolerance
                          ? IterationLimitMessage(options)
                          : absl::StrCat(IterationLimitMessage(options), "; ", result->message);
  }
  if (multipliers_out != nullptr) {
    m.along.resize(segments);
    for (int j = 0; j < segments; ++j) m.along[j] = std::move(paths[j].multipliers);
    m.violation = violation;
    *multipliers_out = std::move(m);
  }
  return absl::OkStatus();
}

}  // namespace mspddp
