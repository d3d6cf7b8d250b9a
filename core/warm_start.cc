#include "core/warm_start.h"

#include <algorithm>
#include <cstring>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/ddp/merit.h"
#include "core/initial_guess.h"
#include "core/limits.h"
#include "core/model_hooks.h"

namespace mspddp {
namespace {

// FNV-1a, 64 bits: stable across processes and builds, unlike absl::Hash (seeded per process),
// so that a key made by one replica matches on another.
class Fnv {
 public:
  void Add(double value) {
    if (value == 0.0) value = 0.0;  // -0 and +0 are the same problem
    uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    Add(bits);
  }
  void Add(uint64_t bits) {
    for (int i = 0; i < 8; ++i) {
      hash_ ^= (bits >> (8 * i)) & 0xffu;
      hash_ *= 0x100000001b3u;
    }
  }
  template <class Vector>
  void AddAll(const Vector& v) {
    for (int i = 0; i < v.size(); ++i) Add(static_cast<double>(v[i]));
  }
  uint64_t value() const { return hash_ == 0 ? 1 : hash_; }  // 0 means "no key"

 private:
  uint64_t hash_ = 0xcbf29ce484222325u;
};

// Segment j's cost flown from `start` with `controls` over duration_s: the model's rollout and
// the solver's own cost of a segment (ddp::EvaluateSegment, on a problem of that one segment), to
// choose between two first iterates.
double FirstIterateCost(const Problem<PlanarUav>& problem, int j, const PlanarUav::State& start,
                        const std::vector<PlanarUav::Control>& controls, int first,
                        double duration_s) {
  Problem<PlanarUav> one;
  one.model = problem.model;
  one.control_weight = problem.control_weight;
  one.state_weight = problem.state_weight;
  one.time_weight = problem.time_weight;
  one.segments = {problem.segments[j]};
  const int steps = one.segments[0].steps;
  ddp::Iterate<PlanarUav> it;
  it.xs.resize(steps + 1);
  it.us.assign(controls.begin() + first, controls.begin() + first + steps);
  it.durations_s = {duration_s};
  it.end_defects.resize(1);
  it.gaps.resize(1);
  it.segment_costs.resize(1);
  typename RolloutOf<PlanarUav>::type rollout(problem.model, start);
  for (int k = 0; k < steps; ++k) {
    it.xs[k] = rollout.state();
    rollout.Step(it.us[k], duration_s / steps);
  }
  it.xs[steps] = rollout.state();
  ddp::EvaluateSegment(one, ddp::Layout{{0}, {0}}, 0, &it);
  return it.segment_costs[0];
}

}  // namespace

void CheckWarmStart(const Mission& mission, Checker* c) {
  if (!mission.warm_start) return;
  const PreviousPlan& plan = *mission.warm_start;
  const size_t segments = mission.waypoints.size() + 1;
  c->Scope("", 0);
  if (HasAltitudes(mission)) {
    c->Add("warm_start", "is for planar missions only: a 3D plan's climb rates are not carried");
    return;
  }
  // Another count (a waypoint inserted or deleted) is allowed: segments are then matched by key.
  if (plan.segments.size() > 2 * segments + 1) {
    c->Add("warm_start.segments",
           absl::StrCat("has ", plan.segments.size(), " entries, more than twice the mission's ",
                        segments,
                        " segments (the waypoints and the goal) and one: a plan of "
                        "another mission"));
    return;
  }
  for (size_t j = 0; j < plan.segments.size(); ++j) {
    const PreviousSegment& s = plan.segments[j];
    c->Scope("warm_start.segments", static_cast<int>(j));
    c->Positive("duration_s", s.duration_s, kMaxSegmentDuration_s, 0, "s");
    if (mission.steps_per_segment >= 1 &&
        s.lateral_accel_m_s2.size() != static_cast<size_t>(mission.steps_per_segment)) {
      c->Add("lateral_accel_m_s2",
             absl::StrCat("has ", s.lateral_accel_m_s2.size(), " values, expected one per step (",
                          mission.steps_per_segment, ", options.steps_per_segment)"));
    }
    for (size_t k = 0; k < s.lateral_accel_m_s2.size(); ++k) {
      if (!std::isfinite(s.lateral_accel_m_s2[k])) {
        c->Add(absl::StrCat("lateral_accel_m_s2[", k, "]"),
               absl::StrCat("must be a finite number, got ", s.lateral_accel_m_s2[k]));
        break;
      }
    }
    const int starts =
        s.start_x_m.has_value() + s.start_y_m.has_value() + s.start_heading_deg.has_value();
    if (starts != 0 && starts != 3) {
      c->Add("start", "sets some of x_m, y_m and heading_deg: set all three or none");
    } else if (starts == 3) {
      c->Bounded("start.x_m", *s.start_x_m, kMaxCoordinate_m);
      c->Bounded("start.y_m", *s.start_y_m, kMaxCoordinate_m);
      c->Bounded("start.heading_deg", *s.start_heading_deg, kMaxHeading_deg);
    }
  }
  c->Scope("", 0);
}

uint64_t SegmentKey(const Mission& mission, const Problem<PlanarUav>& problem, int j) {
  Fnv h;
  h.Add(uint64_t{1});  // the key's version: raise it when what a segment is solved for changes
  h.Add(problem.model.speed_m_s);
  h.Add(problem.model.wind_x_m_s);
  h.Add(problem.model.wind_y_m_s);
  h.AddAll(problem.control_weight);
  h.AddAll(problem.state_weight);
  h.AddAll(problem.control_min);
  h.AddAll(problem.control_max);
  h.Add(problem.time_weight);
  h.Add(static_cast<uint64_t>(problem.shooting));
  const Segment<PlanarUav>& s = problem.segments[j];
  h.Add(static_cast<uint64_t>(s.steps));
  h.AddAll(SegmentStart(problem, j));
  h.AddAll(s.target);
  h.AddAll(s.endpoint_weight);
  h.Add(s.min_duration_s);
  h.Add(s.max_duration_s);
  h.Add(static_cast<uint64_t>(s.duration_free));
  // The end constraints (core/mission_constraints.h) and the zones.
  const TargetSpec& spec = SpecOf(mission, j);
  h.Add(static_cast<uint64_t>(TargetIsHard(mission, j)));
  h.Add(static_cast<uint64_t>(spec.heading_free));
  h.Add(spec.acceptance_radius_m);
  for (const Zone& zone : mission.zones) {
    h.Add(static_cast<uint64_t>(zone.shape));
    h.AddAll(zone.center_m);
    h.Add(zone.radius_m);
    for (const Eigen::Vector2d& v : zone.vertices_m) h.AddAll(v);
    h.Add(static_cast<uint64_t>(zone.inclusion));
    h.Add(zone.margin_m);
  }
  return h.value();
}

std::vector<uint64_t> SegmentKeys(const Mission& mission, const Problem<PlanarUav>& problem) {
  std::vector<uint64_t> keys(problem.segments.size());
  for (size_t j = 0; j < keys.size(); ++j)
    keys[j] = SegmentKey(mission, problem, static_cast<int>(j));
  return keys;
}

WarmStartUse ApplyWarmStart(const Mission& mission, const std::vector<uint64_t>& keys,
                            bool only_unchanged, Problem<PlanarUav>* problem) {
  WarmStartUse use;
  if (!mission.warm_start) return use;
  const PreviousPlan& plan = *mission.warm_start;
  const int segments = static_cast<int>(problem->segments.size());
  if (static_cast<int>(keys.size()) != segments) return use;
  // As many segments: each is the previous plan's at its position, changed or not. Another count
  // (a waypoint inserted or deleted): a segment is the previous one with its key, or none.
  const bool by_position = static_cast<int>(plan.segments.size()) == segments;
  std::unordered_map<uint64_t, int> by_key;
  if (!by_position) {
    for (int i = 0; i < static_cast<int>(plan.segments.size()); ++i) {
      if (plan.segments[i].key != 0) by_key.emplace(plan.segments[i].key, i);
    }
  }
  const bool continuous = problem->shooting == ShootingMode::kContinuous;
  if (continuous) {
    // The coupled segments after an edit converge faster from the guess (scenario 2, a waypoint
    // moved 1 m: 15 iterations from the previous plan, 7 from the guess; the hard targets'
    // multipliers start again from zero either way): only an unchanged mission starts from it.
    if (!by_position) return use;
    for (int j = 0; j < segments; ++j) {
      if (plan.segments[j].key == 0 || plan.segments[j].key != keys[j]) return use;
    }
  }
  // The first iterate the problem would have had: for segments the warm start leaves alone, and
  // for a changed segment where it flies better than the previous plan's.
  InitialIterate<PlanarUav> guess;
  if (problem->initial_controls.empty()) {
    MakeInitialIterate(*problem, GuessSpec{problem->initial_guess, {}, std::nullopt}, &guess);
    problem->initial_controls = guess.controls;
  } else {
    guess.controls = problem->initial_controls;
    for (const Segment<PlanarUav>& segment : problem->segments) {
      guess.durations_s.push_back(segment.initial_duration_s);
    }
  }
  if (continuous && problem->initial_starts.empty()) {
    problem->initial_starts.resize(segments);
    for (int j = 0; j < segments; ++j) problem->initial_starts[j] = SegmentStart(*problem, j);
  }
  int point = 0;
  for (int j = 0; j < segments; ++j) {
    Segment<PlanarUav>& segment = problem->segments[j];
    const int first = point;
    point += segment.steps;
    int index = j;
    if (!by_position) {
      const auto match = by_key.find(keys[j]);
      if (match == by_key.end()) continue;  // a new leg: its own guess
      index = match->second;
    }
    const PreviousSegment& previous = plan.segments[index];
    const bool unchanged = previous.key != 0 && previous.key == keys[j];
    if (only_unchanged && !unchanged) continue;
    if (static_cast<int>(previous.lateral_accel_m_s2.size()) != segment.steps) continue;
    std::vector<PlanarUav::Control>& controls = problem->initial_controls;
    for (int k = 0; k < segment.steps; ++k) controls[first + k][0] = previous.lateral_accel_m_s2[k];
    const double duration_s =
        segment.duration_free
            ? std::clamp(previous.duration_s, segment.min_duration_s, segment.max_duration_s)
            : segment.initial_duration_s;
    const bool within = duration_s == previous.duration_s;
    const PlanarUav::State default_start = SegmentStart(*problem, j);
    PlanarUav::State previous_start = default_start;
    if (continuous && j > 0 && previous.start_x_m && previous.start_y_m &&
        previous.start_heading_deg) {
      previous_start = PlanarUav::State(*previous.start_x_m, *previous.start_y_m,
                                        DegToRad(*previous.start_heading_deg));
    }
    // A changed segment's previous controls fly to where its waypoint was: its own guess can
    // be the better start (in the continuous mode, a neighbour of the edit).
    if (!unchanged &&
        FirstIterateCost(*problem, j, default_start, guess.controls, first, guess.durations_s[j]) <
            FirstIterateCost(*problem, j, previous_start, controls, first, duration_s)) {
      std::copy_n(guess.controls.begin() + first, segment.steps, controls.begin() + first);
      continue;
    }
    segment.initial_duration_s = duration_s;
    if (continuous && j > 0) problem->initial_starts[j] = previous_start;
    ++use.started;
    // In the pinned mode the segments are independent: an unchanged one's optimum is the previous
    // plan's. With zones a tightening found on another segment would move its margins too.
    if (!continuous && mission.zones.empty() && unchanged && within) {
      segment.keep = true;
      ++use.kept;
    }
  }
  return use;
}

PreviousPlan PreviousPlanOf(const Mission& mission, const Result<PlanarUav>& result) {
  PreviousPlan plan;
  const absl::StatusOr<Problem<PlanarUav>> problem = BuildProblem(mission);
  if (!problem.ok() || result.segments.size() != problem->segments.size() ||
      result.controls.size() < static_cast<size_t>(problem->TotalSteps())) {
    return plan;
  }
  const bool converged = result.status == SolveStatus::kConverged;
  plan.segments.resize(problem->segments.size());
  int point = 0;
  for (size_t j = 0; j < problem->segments.size(); ++j) {
    PreviousSegment& out = plan.segments[j];
    const int steps = problem->segments[j].steps;
    out.duration_s = result.segments[j].duration_s;
    out.lateral_accel_m_s2.resize(steps);
    for (int k = 0; k < steps; ++k) out.lateral_accel_m_s2[k] = result.controls[point + k][0];
    if (problem->shooting == ShootingMode::kContinuous) {
      const PlanarUav::State& start = result.states[point];
      out.start_x_m = start[0];
      out.start_y_m = start[1];
      out.start_heading_deg = RadToDeg(start[2]);
    }
    if (converged) out.key = SegmentKey(mission, *problem, static_cast<int>(j));
    point += steps;
  }
  return plan;
}

}  // namespace mspddp
