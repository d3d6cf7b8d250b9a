#include "core/zone_solve.h"

#include <algorithm>

#include "core/zone_constraint.h"
#include "core/zone_verdict.h"

namespace mspddp {

template <class Model>
double ZoneShortfall(const KeepZone<Model>& keep, const std::vector<Zone>& zones,
                     const std::vector<ZoneVerdict>& verdicts) {
  double shortfall = -1e300;
  for (const Zone* zone : keep.zones()) {
    const ZoneVerdict& v = verdicts[zone - zones.data()];
    if (v.holds_path) shortfall = std::max(shortfall, zone->margin_m - v.min_clearance_m);
  }
  return shortfall;
}

template <class Model>
bool ZoneReaches(const Problem<Model>& problem, int j, const KeepZone<Model>& keep) {
  const Zone& zone = *keep.zones().front();
  if (zone.inclusion) return true;
  const Segment<Model>& segment = problem.segments[j];
  const double reach_m = problem.model.speed_m_s * segment.max_duration_s;
  const Eigen::Vector2d start = SegmentStart(problem, j).template head<2>();
  return ChordClearance(zone, start, segment.target.template head<2>()) <= reach_m + zone.margin_m;
}

template <class Model>
absl::Status SolveWithZones(Solver<Model>* solver, const Problem<Model>& problem,
                            EndConstraints<Model> constraints, const std::vector<Zone>& zones,
                            const SolveOptions& options, const AugmentedLagrangianOptions& al,
                            Result<Model>* result, ZoneSolveReportOf<Model>* report) {
  const size_t segments = problem.segments.size();
  std::vector<KeepZone<Model>> keeps = ZoneConstraints<Model>(zones);
  constraints.along.assign(segments, {});
  for (size_t j = 0; j < segments; ++j) {
    for (const auto& keep : keeps) {
      if (ZoneReaches<Model>(problem, static_cast<int>(j), keep))
        constraints.along[j].push_back(&keep);
    }
  }
  if (constraints.equal.empty()) constraints.equal.assign(segments, Model::State::Zero());
  if (constraints.within.empty()) constraints.within.resize(segments);
  int iterations = 0;
  double solve_ms = 0.0;
  Problem<Model> working = problem;
  EndMultipliers<Model> multipliers;  // the last solve's: the report's, and the next round's start
  std::vector<double> start_s;  // where the first solve started each duration: the plan's start
  for (int round = 0; round <= kMaxZoneTightenings; ++round) {
    // A tightening moves the margins by millimetres, so the last round's multipliers are nearly
    // the new optimum's: from them a round takes a third of the iterations it takes from zero.
    // They can break down where zero does not (4 of the 200 random zone missions: the line
    // search finds no decrease); such a round is solved again from zero, its iterations counted.
    bool out_of_budget = false;
    for (bool carry = round > 0;; carry = false) {
      // The plan's budget is shared: what is left of it, each solve at most max_iterations.
      const SolveOptions inner = NextSolveOptions(options, &iterations, &solve_ms);
      if (inner.max_iterations <= 0) {  // the last solve's plan stands
        result->status = SolveStatus::kMaxIterations;
        out_of_budget = true;
        break;
      }
      const EndMultipliers<Model> carried = carry ? multipliers : EndMultipliers<Model>{};
      if (absl::Status status =
              SolveWithEndConstraints(solver, working, constraints, inner, al, result, &multipliers,
                                      carry ? &carried : nullptr);
          !status.ok()) {
        return status;
      }
      if (round == 0) {
        for (const auto& segment : result->segments) start_s.push_back(segment.initial_duration_s);
      }
      for (size_t j = 0; j < start_s.size(); ++j) {
        result->segments[j].initial_duration_s = start_s[j];
      }
      iterations += result->iterations;
      solve_ms += result->solve_time_ms;
      result->iterations = iterations;
      result->solve_time_ms = solve_ms;
      const bool met =
          result->status == SolveStatus::kConverged && multipliers.violation < al.tolerance;
      if (!carry || met || result->status == SolveStatus::kStopped) break;
      if (report != nullptr) ++report->restarts;
    }
    if (out_of_budget) break;
    if (result->status == SolveStatus::kStopped || result->status == SolveStatus::kFailed) break;
    const std::vector<ZoneVerdict> verdicts = JudgeZones(zones, *result);
    bool tightened = false;
    for (auto& keep : keeps) {
      const double shortfall = ZoneShortfall<Model>(keep, zones, verdicts);
      if (shortfall > kTightenAbove_m) {
        keep.extra_m += shortfall + kTightenAbove_m;
        tightened = true;
      }
    }
    if (!tightened || round == kMaxZoneTightenings) break;
    if (report != nullptr) ++report->tightenings;
    WarmStart(*result, &working);
  }
  RestateIterationLimit(options, result);
  if (report != nullptr) {
    report->multipliers = std::move(multipliers);
    report->extra_m.clear();
    for (const auto& keep : keeps) report->extra_m.push_back(keep.extra_m);
  }
  return absl::OkStatus();
}

#define MSPDDP_ZONE_SOLVE(Model)                                                               \
  template double ZoneShortfall(const KeepZone<Model>&, const std::vector<Zone>&,              \
                                const std::vector<ZoneVerdict>&);                              \
  template bool ZoneReaches(const Problem<Model>&, int, const KeepZone<Model>&);               \
  template absl::Status SolveWithZones(Solver<Model>*, const Problem<Model>&,                  \
                                       EndConstraints<Model>, const std::vector<Zone>&,        \
                                       const SolveOptions&, const AugmentedLagrangianOptions&, \
                                       Result<Model>*, ZoneSolveReportOf<Model>*);
MSPDDP_ZONE_SOLVE(PlanarUav)
MSPDDP_ZONE_SOLVE(DubinsAirplane)
#undef MSPDDP_ZONE_SOLVE

}  // namespace mspddp
