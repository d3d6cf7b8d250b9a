#pragma once

// A mission's solve with zones: the zones' inequalities at every node of every segment
// (KeepZone, core/zone_constraint.h, through the augmented Lagrangian's path terms), and a chord
// check after it. The nodes keep their margins to the solver's tolerance, but the straight chord
// between two nodes can come closer (a polygon's corner between them, a circle's sagitta): where
// it does, the zone's constraint is tightened by the shortfall and the solve is repeated from
// where it ended, so that the path keeps each margin along every chord. Tightening by the measured
// shortfall, rather than inflating every zone by half the node spacing beforehand, moves the
// optimum only where a chord needs it (the sagitta of a 3 m circle at 0.1 m spacing is 0.4 mm).

#include <vector>

#include "absl/status/status.h"
#include "core/augmented_lagrangian.h"
#include "core/dubins_airplane.h"
#include "core/planar_uav.h"
#include "core/solver.h"
#include "core/zone.h"
#include "core/zone_constraint.h"
#include "core/zone_verdict.h"

namespace mspddp {

// Tightenings after the first solve, at most; each one costs a warm-started solve.
inline constexpr int kMaxZoneTightenings = 4;
// A chord shortfall below this is left alone: far inside kZoneSlack_m, the verdict's slack.
inline constexpr double kTightenAbove_m = 1e-4;

// How far constraint `keep` falls short of its margin along the path (<= 0: kept), from the
// zones' verdicts (JudgeZones): an exclusion zone's own, the fences' worst over the chords they
// hold. SolveWithZones tightens `keep` by it.
template <class Model>
double ZoneShortfall(const KeepZone<Model>& keep, const std::vector<Zone>& zones,
                     const std::vector<ZoneVerdict>& verdicts);

// Whether segment j's path can come near the zone of `keep` (the fences' union: always): the
// zones SolveWithZones gives segment j. A path of length at most V * max_duration_s from the
// segment's start to its target stays within V * max_duration_s / 2 of the chord between them;
// twice that leaves room for a start that has not yet closed its gap. Most zones of a long survey
// lie far from most legs, and each zone costs every node of every segment it is given to.
template <class Model>
bool ZoneReaches(const Problem<Model>& problem, int j, const KeepZone<Model>& keep);

// What SolveWithZones ended with, for a caller that checks it (the Ipopt peer solves the same
// tightened constraints).
template <class Model>
struct ZoneSolveReportOf {
  std::vector<double> extra_m;  // per ZoneConstraints(zones) entry, its final tightening
  int tightenings = 0;          // solves after the first
  int restarts = 0;             // tightened rounds whose solve from the last multipliers broke down
  EndMultipliers<Model> multipliers;  // the last solve's
};
using ZoneSolveReport = ZoneSolveReportOf<PlanarUav>;

// Solves `problem`, whose first iterate should already pass the zones on the side wanted (the
// solver does not change sides: core/zone_guess.h), under `constraints` and `zones`. The result's
// iterations and solve time count every solve; its verdict is JudgeZones' (core/zone_verdict.h).
// For either model (the zones are upright prisms: x and y are the states' first components).
template <class Model>
absl::Status SolveWithZones(Solver<Model>* solver, const Problem<Model>& problem,
                            EndConstraints<Model> constraints, const std::vector<Zone>& zones,
                            const SolveOptions& options, const AugmentedLagrangianOptions& al,
                            Result<Model>* result, ZoneSolveReportOf<Model>* report = nullptr);

}  // namespace mspddp
