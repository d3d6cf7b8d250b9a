#include "core/zone_solve.h"

#include <algorithm>

#include "core/zone_constraint.h"
#include "core/zone_verdict.h"

namespace mspddp {
namespace {

// A chord shortfall below this is left alone: far inside kZoneSlack_m, the verdict's slack.
constexpr double kTightenAbove_m = 1e-4;

// How far constraint `keep` falls short of its margin along the path (<= 0: kept), from the
// zones' verdicts: an exclusion zone's own, the inclusion zones' worst over the chords they hold.
double Shortfall(const KeepZone<PlanarUav>& keep, const std::vector<Zone>& zones,
                 const std::vector<ZoneVerdict>& verdicts) {
  double shortfall = -1e300;
  for (const Zone* zone : keep.zones()) {
    const ZoneVerdict& v = verdicts[zone - zones.data()];
    if (v.holds_path) shortfall = std::max(shortfall, zone->margin_m - v.min_clearance_m);
  }
  return shortfall;
}

}  // namespace

absl::Status SolveWithZones(Solver<PlanarUav>* solver, const Problem<PlanarUav>& problem,
                            EndConstraints<PlanarUav> constraints, const std::vector<Zone>& zones,
                            const SolveOptions& options, const AugmentedLagrangianOptions& al,
                            Result<PlanarUav>* result) {
  const size_t segments = problem.segments.size();
  std::vector<KeepZone<PlanarUav>> keeps = ZoneConstraints<PlanarUav>(zones);
  constraints.along.assign(segments, {});
  for (auto& along : constraints.along) {
    for (const auto& keep : keeps) along.push_back(&keep);
  }
  if (constraints.equal.empty()) constraints.equal.assign(segments, PlanarUav::State::Zero());
  if (constraints.within.empty()) constraints.within.resize(segments);
  int iterations = 0;
  double solve_ms = 0.0;
  SolveOptions inner = options;
  if (options.on_iteration) {
    inner.on_iteration = [&](const IterationInfo& info) {
      IterationInfo shifted = info;
      shifted.iteration += iterations;
      shifted.elapsed_ms += solve_ms;
      options.on_iteration(shifted);
    };
  }
  Problem<PlanarUav> working = problem;
  std::vector<double> start_s;  // where the first solve started each duration: the plan's start
  for (int round = 0; round <= kMaxZoneTightenings; ++round) {
    if (absl::Status status =
            SolveWithEndConstraints(solver, working, constraints, inner, al, result);
        !status.ok()) {
      return status;
    }
    if (round == 0) {
      for (const auto& segment : result->segments) start_s.push_back(segment.initial_duration_s);
    }
    for (size_t j = 0; j < start_s.size(); ++j) result->segments[j].initial_duration_s = start_s[j];
    iterations += result->iterations;
    solve_ms += result->solve_time_ms;
    result->iterations = iterations;
    result->solve_time_ms = solve_ms;
    if (result->status == SolveStatus::kStopped || result->status == SolveStatus::kFailed) break;
    const std::vector<ZoneVerdict> verdicts = JudgeZones(zones, *result);
    bool tightened = false;
    for (auto& keep : keeps) {
      const double shortfall = Shortfall(keep, zones, verdicts);
      if (shortfall > kTightenAbove_m) {
        keep.extra_m += shortfall + kTightenAbove_m;
        tightened = true;
      }
    }
    if (!tightened || round == kMaxZoneTightenings) break;
    WarmStart(*result, &working);
  }
  return absl::OkStatus();
}

}  // namespace mspddp
