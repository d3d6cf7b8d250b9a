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
#include "core/planar_uav.h"
#include "core/solver.h"
#include "core/zone.h"

namespace mspddp {

// Tightenings after the first solve, at most; each one costs a warm-started solve.
inline constexpr int kMaxZoneTightenings = 4;

// Solves `problem`, whose first iterate should already pass the zones on the side wanted (the
// solver does not change sides: core/zone_guess.h), under `constraints` and `zones`. The result's
// iterations and solve time count every solve; its verdict is JudgeZones' (core/zone_verdict.h).
absl::Status SolveWithZones(Solver<PlanarUav>* solver, const Problem<PlanarUav>& problem,
                            EndConstraints<PlanarUav> constraints, const std::vector<Zone>& zones,
                            const SolveOptions& options, const AugmentedLagrangianOptions& al,
                            Result<PlanarUav>* result);

}  // namespace mspddp
