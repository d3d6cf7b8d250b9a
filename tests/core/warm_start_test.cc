// Re-planning from a previous plan (core/warm_start.h): the first iterate it makes, the segments it
// keeps exactly, and the warm starts it refuses by field.

#include "core/warm_start.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bench/missions.h"
#include "core/mission.h"
#include "core/solver.h"
#include "core/validation.h"

namespace mspddp {
namespace {

Result<PlanarUav> Solve(const Mission& mission) {
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  EXPECT_TRUE(SolveMission(mission, {}, &solver, &result).ok());
  return result;
}

// The previous plan's controls and duration of segment j, against the new plan's.
void ExpectSegmentIdentical(const Result<PlanarUav>& before, const Result<PlanarUav>& after, int j,
                            int steps) {
  EXPECT_EQ(after.segments[j].duration_s, before.segments[j].duration_s) << j;
  for (int k = 0; k < steps; ++k) {
    ASSERT_EQ(after.controls[j * steps + k][0], before.controls[j * steps + k][0]) << j << " " << k;
    ASSERT_NEAR((after.states[j * steps + k] - before.states[j * steps + k]).norm(), 0.0, 1e-12);
  }
}

TEST(WarmStartTest, TheSameMissionFromItsOwnPlanKeepsEverySegmentInNoIterations) {
  Mission mission = PaperScenario2(true);
  const Result<PlanarUav> cold = Solve(mission);
  ASSERT_EQ(cold.status, SolveStatus::kConverged);
  mission.warm_start = PreviousPlanOf(mission, cold);
  ASSERT_EQ(mission.warm_start->segments.size(), 3u);
  const Result<PlanarUav> warm = Solve(mission);
  EXPECT_EQ(warm.status, SolveStatus::kConverged) << warm.message;
  EXPECT_EQ(warm.iterations, 0);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-12 * cold.cost);
  for (int j = 0; j < 3; ++j) {
    EXPECT_TRUE(warm.segments[j].kept) << j;
    ExpectSegmentIdentical(cold, warm, j, mission.steps_per_segment);
  }
}

// The operator drags one waypoint of the 100-waypoint zigzag by 2 m: the two legs at it are
// solved again, the other 99 kept exactly, and the plan is the cold solve's of the edited mission.
TEST(WarmStartTest, MovingOneWaypointResolvesOnlyItsTwoLegs) {
  Mission mission = bench::ZigzagMission(100, true, 180);
  const Result<PlanarUav> before = Solve(mission);
  ASSERT_EQ(before.status, SolveStatus::kConverged);
  Mission edited = mission;
  edited.waypoints[50].y_m += 2.0;
  const Result<PlanarUav> cold = Solve(edited);
  ASSERT_EQ(cold.status, SolveStatus::kConverged);
  edited.warm_start = PreviousPlanOf(mission, before);
  const Result<PlanarUav> warm = Solve(edited);
  ASSERT_EQ(warm.status, SolveStatus::kConverged) << warm.message;
  int kept = 0;
  for (int j = 0; j < 101; ++j) {
    const bool moved = j == 50 || j == 51;  // into and out of waypoints[50]
    EXPECT_EQ(warm.segments[j].kept, !moved) << j;
    if (!moved) ExpectSegmentIdentical(before, warm, j, 180);
    kept += warm.segments[j].kept;
    // Every segment is the edited mission's optimum: the kept ones were, the others are solved.
    EXPECT_NEAR(warm.segments[j].cost, cold.segments[j].cost, 1e-6 * cold.segments[j].cost) << j;
  }
  EXPECT_EQ(kept, 99);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-7 * cold.cost);
  EXPECT_LT(warm.iterations, cold.iterations);
  std::printf("zigzag 100, one waypoint moved 2 m: cold %d iterations, warm %d\n", cold.iterations,
              warm.iterations);
}

// An operator inserts a waypoint into the zigzag, or deletes one: the warm start has another
// count, and its segments are matched by key. Every leg the edit did not touch is kept.
TEST(WarmStartTest, InsertingOrDeletingAWaypointKeepsTheLegsOnBothSides) {
  const Mission mission = bench::ZigzagMission(100, true, 180);
  const Result<PlanarUav> before = Solve(mission);
  ASSERT_EQ(before.status, SolveStatus::kConverged);
  const PreviousPlan plan = PreviousPlanOf(mission, before);
  struct Edit {
    const char* name;
    Mission mission;
    int kept;  // of the edited mission's segments
  };
  Mission inserted = mission;  // between waypoints 49 and 50: leg 50 becomes two
  const Pose2D& a = mission.waypoints[49];
  const Pose2D& b = mission.waypoints[50];
  inserted.waypoints.insert(
      inserted.waypoints.begin() + 50,
      Pose2D((a.x_m + b.x_m) / 2, (a.y_m + b.y_m) / 2 + 1.0, (a.heading_deg + b.heading_deg) / 2));
  Mission deleted = mission;  // waypoint 50: legs 50 and 51 become one
  deleted.waypoints.erase(deleted.waypoints.begin() + 50);
  for (Edit edit : {Edit{"inserted", inserted, 100}, Edit{"deleted", deleted, 99}}) {
    Mission cold = edit.mission;
    const Result<PlanarUav> reference = Solve(cold);
    ASSERT_EQ(reference.status, SolveStatus::kConverged) << edit.name;
    edit.mission.warm_start = plan;
    ASSERT_TRUE(MissionViolations(edit.mission).empty()) << edit.name;
    const Result<PlanarUav> warm = Solve(edit.mission);
    ASSERT_EQ(warm.status, SolveStatus::kConverged) << edit.name << warm.message;
    int kept = 0;
    for (const auto& segment : warm.segments) kept += segment.kept;
    EXPECT_EQ(kept, edit.kept) << edit.name;
    // The legs before the edit are the first 50 of the previous plan, bit for bit.
    for (int j = 0; j < 50; ++j) ExpectSegmentIdentical(before, warm, j, 180);
    EXPECT_NEAR(warm.cost, reference.cost, 1e-7 * reference.cost) << edit.name;
  }
}

// Anything that changes what a segment is solved for changes its key: nothing is kept, and the
// previous plan is only the first iterate.
TEST(WarmStartTest, ASegmentSolvedForSomethingElseIsNotKept) {
  const Mission mission = PaperScenario2(true);
  const Result<PlanarUav> before = Solve(mission);
  ASSERT_EQ(before.status, SolveStatus::kConverged);
  const PreviousPlan plan = PreviousPlanOf(mission, before);
  const auto edits = {+[](Mission* m) { m->control_weight = 2.0; },
                      +[](Mission* m) { m->speed_m_s = 1.1; },
                      +[](Mission* m) { m->waypoint_weight = 30.0; },
                      +[](Mission* m) { m->wind.east_m_s = 0.1; },
                      +[](Mission* m) { m->time_weight = 0.5; },
                      +[](Mission* m) { m->max_segment_duration_s = 30.0; }};
  for (auto edit : edits) {
    Mission edited = mission;
    edit(&edited);
    edited.warm_start = plan;
    const Result<PlanarUav> warm = Solve(edited);
    EXPECT_EQ(warm.status, SolveStatus::kConverged) << warm.message;
    for (const auto& segment : warm.segments) EXPECT_FALSE(segment.kept);
    Mission cold = edited;
    cold.warm_start.reset();
    EXPECT_NEAR(warm.cost, Solve(cold).cost, 1e-6 * warm.cost);
  }
  // A plan that did not converge carries no keys: it is a first iterate only.
  Mission capped = mission;
  Solver<PlanarUav> solver;
  Result<PlanarUav> unfinished;
  SolveOptions two;
  two.max_iterations = 2;
  ASSERT_TRUE(SolveMission(capped, two, &solver, &unfinished).ok());
  ASSERT_EQ(unfinished.status, SolveStatus::kMaxIterations);
  capped.warm_start = PreviousPlanOf(mission, unfinished);
  for (const auto& segment : capped.warm_start->segments) EXPECT_EQ(segment.key, 0u);
  const Result<PlanarUav> resumed = Solve(capped);
  EXPECT_EQ(resumed.status, SolveStatus::kConverged);
  for (const auto& segment : resumed.segments) EXPECT_FALSE(segment.kept);
  EXPECT_NEAR(resumed.cost, before.cost, 1e-7 * before.cost);
}

// The keys are the same on every server, of every build that solves the same problem: a fixed
// function of the problem (FNV-1a), not a per-process hash such as absl::Hash, which would make
// every re-plan that reaches another replica (or a restarted one) start over. The value is
// scenario 2's first segment's; a change to what SegmentKey hashes must raise its version.
TEST(WarmStartTest, KeysAreAFixedFunctionOfTheProblem) {
  const Mission mission = PaperScenario2(true);
  const absl::StatusOr<Problem<PlanarUav>> problem = BuildProblem(mission);
  ASSERT_TRUE(problem.ok());
  const std::vector<uint64_t> keys = SegmentKeys(mission, *problem);
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0], 0x99cdaba2afe8586bu);
  EXPECT_NE(keys[0], keys[1]);
  EXPECT_NE(keys[1], keys[2]);
  for (uint64_t key : keys) EXPECT_NE(key, 0u);  // 0 means "no key"
}

// In the continuous mode the segments are coupled: none is kept; after an edit the plan is the
// cold one (the warm start is not used: from it the edited scenario 2 took 15 iterations, from
// the guess 7), and the unchanged mission starts from its previous plan, shooting states too.
TEST(WarmStartTest, ContinuousModeStartsFromThePreviousPlanOnlyWhenNothingChanged) {
  Mission mission = PaperScenario2(true);
  mission.shooting = ShootingMode::kContinuous;
  const Result<PlanarUav> before = Solve(mission);
  ASSERT_EQ(before.status, SolveStatus::kConverged);
  Mission edited = mission;
  edited.waypoints[1].x_m += 1.0;
  const Result<PlanarUav> cold = Solve(edited);
  ASSERT_EQ(cold.status, SolveStatus::kConverged);
  edited.warm_start = PreviousPlanOf(mission, before);
  ASSERT_TRUE(edited.warm_start->segments[1].start_x_m.has_value());
  const Result<PlanarUav> warm = Solve(edited);
  ASSERT_EQ(warm.status, SolveStatus::kConverged) << warm.message;
  for (const auto& segment : warm.segments) EXPECT_FALSE(segment.kept);
  EXPECT_EQ(warm.cost, cold.cost);
  EXPECT_EQ(warm.iterations, cold.iterations);
  // The same mission again, from its own plan: fewer iterations than from the guess (the hard
  // targets' multipliers start again from zero).
  mission.warm_start = PreviousPlanOf(mission, before);
  const Result<PlanarUav> again = Solve(mission);
  EXPECT_NEAR(again.cost, before.cost, 1e-6 * before.cost);
  EXPECT_LT(again.iterations, before.iterations);
  std::printf("continuous scenario 2 from its own plan: %d iterations, cold %d\n", again.iterations,
              before.iterations);
}

std::vector<FieldViolation> Violations(const Mission& mission) {
  return MissionViolations(mission);
}

bool Names(const std::vector<FieldViolation>& violations, const std::string& field) {
  for (const auto& v : violations) {
    if (v.field == field) return true;
  }
  return false;
}

TEST(WarmStartTest, BadWarmStartsAreRefusedByField) {
  const Mission mission = PaperScenario2(true);
  const PreviousPlan plan = PreviousPlanOf(mission, Solve(mission));
  ASSERT_TRUE(Violations([&] {
                Mission m = mission;
                m.warm_start = plan;
                return m;
              }())
                  .empty());
  const auto with = [&](auto edit) {
    Mission m = mission;
    m.warm_start = plan;
    edit(&m);
    return Violations(m);
  };
  EXPECT_TRUE(Names(with([](Mission* m) {
                      while (m->warm_start->segments.size() < 8) {
                        m->warm_start->segments.push_back(m->warm_start->segments[0]);
                      }
                    }),
                    "warm_start.segments"));
  EXPECT_TRUE(Names(with([](Mission* m) { m->warm_start->segments[1].duration_s = -1; }),
                    "warm_start.segments[1].duration_s"));
  EXPECT_TRUE(Names(with([](Mission* m) {
                      m->warm_start->segments[2].duration_s =
                          std::numeric_limits<double>::quiet_NaN();
                    }),
                    "warm_start.segments[2].duration_s"));
  EXPECT_TRUE(
      Names(with([](Mission* m) { m->warm_start->segments[0].lateral_accel_m_s2.pop_back(); }),
            "warm_start.segments[0].lateral_accel_m_s2"));
  EXPECT_TRUE(Names(with([](Mission* m) {
                      m->warm_start->segments[0].lateral_accel_m_s2[7] =
                          std::numeric_limits<double>::infinity();
                    }),
                    "warm_start.segments[0].lateral_accel_m_s2[7]"));
  EXPECT_TRUE(Names(with([](Mission* m) { m->steps_per_segment = 90; }),
                    "warm_start.segments[0].lateral_accel_m_s2"));
  EXPECT_TRUE(Names(with([](Mission* m) { m->warm_start->segments[1].start_x_m = 3.0; }),
                    "warm_start.segments[1].start"));
  EXPECT_TRUE(Names(with([](Mission* m) {
                      m->start.z_m = 0.0;
                      for (auto& w : m->waypoints) w.z_m = 10.0;
                      m->goal.z_m = 10.0;
                    }),
                    "warm_start"));
  // SolveMission refuses it the same way.
  Mission bad = mission;
  bad.warm_start = plan;
  bad.warm_start->segments[1].duration_s = 0.0;
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  const absl::Status status = SolveMission(bad, {}, &solver, &result);
  EXPECT_TRUE(absl::IsInvalidArgument(status));
  EXPECT_NE(status.message().find("warm_start.segments[1].duration_s"), std::string::npos)
      << status;
}

}  // namespace
}  // namespace mspddp
