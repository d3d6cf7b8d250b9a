// SolveOptions::max_plan_iterations (a request's max_iterations) bounds the whole plan: the first
// solve, the retries (core/multi_start.h), the alternatives for targets behind
// (core/alternative_starts.h), the augmented Lagrangian's rounds and the zone rounds together, and
// the result reports the true total. Before, each of them had the whole limit to itself (a limit of
// 100 000 on a mission that retried reported 200 000 iterations).

#include <gtest/gtest.h>

#include <string>

#include "bench/missions.h"
#include "bench/zone_missions.h"
#include "core/mission.h"
#include "core/solver.h"

namespace mspddp {
namespace {

// Scenario 2 with its second waypoint out of reach: at a tolerance no step meets, no solve
// converges, so every solve runs to its limit and the plan retries.
Mission FarWaypoint(ShootingMode shooting) {
  Mission mission = PaperScenario2(true);
  mission.shooting = shooting;
  mission.waypoints[1] = {1e6, 1e6, 45.0};
  return mission;
}

struct Counted {
  Result<PlanarUav> result;
  int callbacks = 0;
  int last_iteration = -1;
};

Counted Solve(const Mission& mission, int max_iterations, double tolerance = 1e-5) {
  SolveOptions options;  // as the server sets a request's max_iterations
  options.max_iterations = max_iterations;
  options.max_plan_iterations = max_iterations;
  options.tolerance = tolerance;
  Counted out;
  options.on_iteration = [&](const IterationInfo& info) {
    ++out.callbacks;
    out.last_iteration = info.iteration;
  };
  Solver<PlanarUav> solver;
  EXPECT_TRUE(SolveMission(mission, options, &solver, &out.result).ok());
  return out;
}

// Penalised (the paper's), the far waypoint is missed, so the plan is retried from three other
// first iterates; with a limit below what the first solve needs, none of them has any left.
TEST(IterationBudgetTest, RetriesOfAPenalisedPlanShareTheLimit) {
  const Counted unlimited = Solve(FarWaypoint(ShootingMode::kPinnedAtWaypoints), 100000);
  ASSERT_GT(unlimited.result.iterations, 8);
  const Counted solved = Solve(FarWaypoint(ShootingMode::kPinnedAtWaypoints), 4);
  EXPECT_EQ(solved.result.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(solved.result.iterations, 4);
  EXPECT_EQ(solved.result.message, "iteration limit 4 reached");
  EXPECT_LE(solved.last_iteration, 4);
}

TEST(IterationBudgetTest, RoundsOfHardTargetsAndTheirRetriesShareTheLimit) {
  const Counted solved = Solve(FarWaypoint(ShootingMode::kContinuous), 150, 1e-300);
  EXPECT_EQ(solved.result.status, SolveStatus::kMaxIterations);
  EXPECT_LE(solved.result.iterations, 150);
  EXPECT_GE(solved.result.iterations, 149);  // the rest of the budget is used, not dropped
  EXPECT_EQ(solved.result.message.rfind("iteration limit 150 reached", 0), 0u)
      << solved.result.message;
  EXPECT_LE(solved.last_iteration, 150);
}

// The alternatives for targets behind take what is left: this mission's first solve converges in
// 125 iterations and all its solves take 372; at 200 the first solve's plan (or a better one)
// stands, converged, within the limit.
TEST(IterationBudgetTest, AlternativesForTargetsBehindTakeOnlyWhatIsLeft) {
  const Mission mission = bench::HardMission(bench::HardMissionKind::kBehind, 35, 50);
  const Counted unlimited = Solve(mission, 100000);
  const Counted solved = Solve(mission, 200);
  ASSERT_GT(unlimited.result.iterations, 200);
  EXPECT_EQ(solved.result.status, SolveStatus::kConverged) << solved.result.message;
  EXPECT_LE(solved.result.iterations, 200);
  EXPECT_LT(solved.result.max_defect, 1e-5);
  EXPECT_GE(solved.result.cost, unlimited.result.cost - 1e-9);
}

TEST(IterationBudgetTest, ZoneRoundsShareTheLimit) {
  const Mission mission = bench::Scenario2WithZones();
  const Counted unlimited = Solve(mission, 100000);
  const int limit = unlimited.result.iterations / 2;
  ASSERT_GT(limit, 2);
  const Counted solved = Solve(mission, limit);
  EXPECT_LE(solved.result.iterations, limit);
  EXPECT_EQ(solved.result.status, SolveStatus::kMaxIterations);
  EXPECT_LE(solved.last_iteration, limit);
}

}  // namespace
}  // namespace mspddp
