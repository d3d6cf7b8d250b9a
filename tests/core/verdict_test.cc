// core/verdict.h: whether a plan meets each waypoint and the goal, on hand-built results with
// known defects (the tolerance boundaries, heading wrap at +-180 deg, arrival times) and on real
// solves (the paper's scenario 2 is met; an unreachable goal is not).

#include "core/verdict.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/mission.h"
#include "core/solver.h"

namespace mspddp {
namespace {

constexpr double kPi = std::numbers::pi;

// A result with one segment per (duration, end defect) pair.
Result<PlanarUav> HandBuilt(const std::vector<std::pair<double, PlanarUav::State>>& segments) {
  Result<PlanarUav> result;
  result.status = SolveStatus::kConverged;
  for (const auto& [duration_s, defect] : segments) {
    SegmentResult<PlanarUav> segment;
    segment.duration_s = duration_s;
    segment.end_defect = defect;
    segment.start_gap.setZero();
    result.segments.push_back(segment);
  }
  return result;
}

Mission WithWaypoints(int waypoints) {
  Mission mission;
  mission.waypoints.resize(waypoints);
  return mission;
}

TEST(VerdictTest, DefaultsAreTheDocumentedOnes) {
  const Mission mission;
  EXPECT_EQ(mission.waypoint_tolerance_m, 1.0);
  EXPECT_EQ(mission.heading_tolerance_deg, 5.0);
  const std::vector<EndTolerance> t = EndTolerances(WithWaypoints(2));
  ASSERT_EQ(t.size(), 3u);  // two waypoints and the goal
  for (const EndTolerance& e : t) {
    EXPECT_EQ(e.position_m, 1.0);
    EXPECT_EQ(e.heading_deg, std::optional<double>(5.0));
  }
}

// Met is inclusive: a miss of exactly the tolerance is met, the next double above is not.
TEST(VerdictTest, PositionToleranceBoundary) {
  const double just_over_m = std::nextafter(1.0, 2.0);
  const Result<PlanarUav> result = HandBuilt({{10, PlanarUav::State(1.0, 0, 0)},
                                              {10, PlanarUav::State(0, -1.0, 0)},
                                              {10, PlanarUav::State(just_over_m, 0, 0)},
                                              {10, PlanarUav::State(3.0, 4.0, 0)}});
  const std::vector<EndVerdict> v = JudgeMission(WithWaypoints(3), result);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_TRUE(v[0].met);
  EXPECT_TRUE(v[1].met);
  EXPECT_FALSE(v[2].met);
  EXPECT_FALSE(v[3].met);
  EXPECT_EQ(v[0].miss_distance_m, 1.0);
  EXPECT_EQ(v[1].miss_distance_m, 1.0);
  EXPECT_DOUBLE_EQ(v[3].miss_distance_m, 5.0);  // in the plane: hypot(3, 4)
  EXPECT_FALSE(AllMet(v));
}

TEST(VerdictTest, HeadingToleranceBoundary) {
  Mission mission = WithWaypoints(2);
  mission.heading_tolerance_deg = 2.0;
  const Result<PlanarUav> result = HandBuilt({{10, PlanarUav::State(0, 0, DegToRad(1.9999))},
                                              {10, PlanarUav::State(0, 0, DegToRad(-2.0001))},
                                              {10, PlanarUav::State(0, 0, DegToRad(2.0001))}});
  const std::vector<EndVerdict> v = JudgeMission(mission, result);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_TRUE(v[0].met);
  EXPECT_FALSE(v[1].met);  // the magnitude is judged, either way
  EXPECT_FALSE(v[2].met);
  EXPECT_NEAR(v[1].heading_error_deg, -2.0001, 1e-9);
  // Exactly at the tolerance (as reported, in degrees) is met.
  mission.heading_tolerance_deg = std::abs(v[1].heading_error_deg);
  EXPECT_TRUE(JudgeMission(mission, result)[1].met);
}

// Headings 358 deg apart are 2 deg apart; 181 deg one way is 179 deg the other.
TEST(VerdictTest, HeadingErrorWrapsAtPlusMinus180) {
  const Result<PlanarUav> result = HandBuilt({{10, PlanarUav::State(0, 0, 2 * kPi - DegToRad(2))},
                                              {10, PlanarUav::State(0, 0, DegToRad(-358))},
                                              {10, PlanarUav::State(0, 0, DegToRad(-181))},
                                              {10, PlanarUav::State(0, 0, DegToRad(181))},
                                              {10, PlanarUav::State(0, 0, -kPi)},
                                              {10, PlanarUav::State(0, 0, 3 * kPi)}});
  const std::vector<EndVerdict> v = JudgeMission(WithWaypoints(5), result);
  ASSERT_EQ(v.size(), 6u);
  EXPECT_NEAR(v[0].heading_error_deg, -2.0, 1e-9);
  EXPECT_TRUE(v[0].met);
  EXPECT_NEAR(v[1].heading_error_deg, 2.0, 1e-9);
  EXPECT_TRUE(v[1].met);
  EXPECT_NEAR(v[2].heading_error_deg, 179.0, 1e-9);
  EXPECT_FALSE(v[2].met);
  EXPECT_NEAR(v[3].heading_error_deg, -179.0, 1e-9);
  EXPECT_FALSE(v[3].met);
  // (-180, 180]: half a turn either way is +180.
  EXPECT_NEAR(v[4].heading_error_deg, 180.0, 1e-9);
  EXPECT_NEAR(v[5].heading_error_deg, 180.0, 1e-9);
}

TEST(VerdictTest, ArrivalTimesSumTheDurations) {
  const PlanarUav::State zero = PlanarUav::State::Zero();
  const Result<PlanarUav> result = HandBuilt({{15.5, zero}, {16.25, zero}, {7.0, zero}});
  const std::vector<EndVerdict> v = JudgeMission(WithWaypoints(2), result);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v[0].arrival_time_s, 15.5);
  EXPECT_DOUBLE_EQ(v[1].arrival_time_s, 31.75);
  EXPECT_DOUBLE_EQ(v[2].arrival_time_s, 38.75);
  EXPECT_TRUE(AllMet(v));
}

// Where a waypoint's heading is free (a later contract field), only its position is judged; and a
// per-waypoint radius replaces the mission's tolerance.
TEST(VerdictTest, PerEndTolerancesAndFreeHeadings) {
  const Result<PlanarUav> result =
      HandBuilt({{10, PlanarUav::State(0, 0, DegToRad(90))}, {10, PlanarUav::State(2.5, 0, 0)}});
  const std::vector<EndTolerance> tolerances = {{1.0, std::nullopt}, {3.0, 5.0}};
  const std::vector<EndVerdict> v = JudgeEnds(result, tolerances);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_TRUE(v[0].met);
  EXPECT_TRUE(v[1].met);
  EXPECT_EQ(FirstMiss(v, tolerances), std::nullopt);
}

TEST(VerdictTest, FirstMissNamesTheFirstMissedEnd) {
  const Result<PlanarUav> result = HandBuilt({{10, PlanarUav::State(0.1, 0, 0)},
                                              {10, PlanarUav::State(0, 3.4, 0)},
                                              {10, PlanarUav::State(0, 0, DegToRad(-12.5))}});
  const Mission mission = WithWaypoints(2);
  const std::vector<EndVerdict> v = JudgeMission(mission, result);
  EXPECT_EQ(FirstMiss(v, EndTolerances(mission)),
            "waypoint 2 (waypoints[1]) missed by 3.4 m (tolerance 1 m); 1 more missed");
  const Result<PlanarUav> goal_only = HandBuilt({{10, PlanarUav::State(0, 0, DegToRad(-12.5))}});
  EXPECT_EQ(FirstMiss(JudgeMission(Mission{}, goal_only), EndTolerances(Mission{})),
            "goal missed: heading off by -12.5 deg (tolerance 5 deg)");
  const Result<PlanarUav> both = HandBuilt({{10, PlanarUav::State(62, 0, DegToRad(30))}});
  EXPECT_EQ(FirstMiss(JudgeMission(Mission{}, both), EndTolerances(Mission{})),
            "goal missed by 62 m (tolerance 1 m), heading off by 30 deg (tolerance 5 deg)");
}

TEST(VerdictTest, NoVerdictsForAResultWithoutItsSegments) {
  EXPECT_TRUE(JudgeMission(WithWaypoints(2), Result<PlanarUav>{}).empty());
  EXPECT_TRUE(AllMet({}));
  EXPECT_EQ(FirstMiss({}, {}), std::nullopt);
}

// The paper's scenario 2 (defects ~1e-3 m, < 1 deg) meets every waypoint with either algorithm,
// pinned or continuous.
TEST(VerdictTest, PaperScenario2IsMet) {
  for (const bool free_durations : {true, false}) {
    for (const ShootingMode shooting :
         {ShootingMode::kPinnedAtWaypoints, ShootingMode::kContinuous}) {
      Mission mission = PaperScenario2(free_durations);
      mission.shooting = shooting;
      Solver<PlanarUav> solver;
      Result<PlanarUav> result;
      ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
      EXPECT_EQ(result.status, SolveStatus::kConverged) << result.message;
      const std::vector<EndVerdict> v = JudgeMission(mission, result);
      ASSERT_EQ(v.size(), 3u);
      for (size_t i = 0; i < v.size(); ++i) {
        SCOPED_TRACE(testing::Message() << "free " << free_durations << " end " << i);
        EXPECT_TRUE(v[i].met);
        EXPECT_LT(v[i].miss_distance_m, 0.01);
        EXPECT_LT(std::abs(v[i].heading_error_deg), 1.0);
      }
      double total_s = 0;
      for (const auto& segment : result.segments) total_s += segment.duration_s;
      EXPECT_DOUBLE_EQ(v.back().arrival_time_s, total_s);
    }
  }
}

// 100 m away with at most 38 s at 1 m/s: the solve converges, to a goal missed by over 60 m.
TEST(VerdictTest, UnreachableGoalIsMissed) {
  Mission mission;
  mission.goal = {100.0, 0.0, 0.0};
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
  const std::vector<EndVerdict> v = JudgeMission(mission, result);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_FALSE(v[0].met);
  EXPECT_GE(v[0].miss_distance_m, 100.0 - 38.0 - 1e-6);
  EXPECT_NEAR(v[0].arrival_time_s, 38.0, 1e-6);
  const std::optional<std::string> miss = FirstMiss(v, EndTolerances(mission));
  ASSERT_TRUE(miss.has_value());
  EXPECT_EQ(miss->rfind("goal missed by 6", 0), 0u) << *miss;
}

}  // namespace
}  // namespace mspddp
