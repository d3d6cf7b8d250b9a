#pragma once

// Re-planning from a previous plan (issue 19): its controls and durations become the first iterate,
// and in the pinned mode a segment whose problem the edit did not change (its SegmentKey is the
// one the previous plan was solved for) is kept exactly as it was: its controls and duration are
// the previous plan's, and the solve does no work on it.

#include <cstdint>
#include <vector>

#include "core/field_violation.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/problem.h"
#include "core/result.h"

namespace mspddp {

// The rules of mission.warm_start against the mission: at most 2 segments + 1 entries (an edit
// inserts or deletes waypoints; more is a plan of another mission), as many controls as steps per
// segment, finite values, positive durations; planar missions only (a 3D plan's climb rates are
// not carried). Fields are named as "warm_start.segments[3].duration_s".
void CheckWarmStart(const Mission& mission, Checker* c);

// What segment j of `problem` (built from `mission`) is solved for: its start, target, weights,
// duration bounds, the vehicle and the mission's costs, hashed (FNV-1a over their bits, the same
// on every server and every run). Two segments with the same key have the same optimum.
uint64_t SegmentKey(const Mission& mission, const Problem<PlanarUav>& problem, int j);
// Every segment's key, of `problem` as BuildProblem(mission) made it (before a first iterate around
// the zones widens its duration bounds).
std::vector<uint64_t> SegmentKeys(const Mission& mission, const Problem<PlanarUav>& problem);

// How much of the warm start a solve used.
struct WarmStartUse {
  int started = 0;  // segments started from the previous plan
  int kept = 0;     // of those, kept unchanged (Segment::keep)
};

// Makes mission.warm_start (checked) `problem`'s first iterate: each segment's controls, duration
// (within its bounds) and, in the continuous mode, its start; a changed segment's own guess where
// that flies it better. In the continuous mode only when no segment changed. `keys` are
// SegmentKeys(mission, the problem as built). Where `only_unchanged`, segments whose key differs
// keep the first iterate `problem` already has (the zones' detour around them). In the pinned mode,
// for a mission without zones, a segment whose key matches and whose duration lies within its
// bounds is kept. No warm start: nothing changes.
WarmStartUse ApplyWarmStart(const Mission& mission, const std::vector<uint64_t>& keys,
                            bool only_unchanged, Problem<PlanarUav>* problem);

// The warm start a later request can send: `result`'s controls, durations and starts, and where it
// converged each segment's key. Empty for a result without segments or a mission that is invalid.
PreviousPlan PreviousPlanOf(const Mission& mission, const Result<PlanarUav>& result);

}  // namespace mspddp
