// Hostile but valid missions: every one ends with a status and finite numbers, never NaN, a hang
// or a crash; where the geometry has a clear answer, the answer is checked.
#include <gtest/gtest.h>

#include <cmath>

#include "core/mission.h"
#include "core/solver.h"

namespace mspddp {
namespace {

bool AllFinite(const Result<PlanarUav>& result) {
  bool finite =
      std::isfinite(result.cost) && std::isfinite(result.merit) && std::isfinite(result.max_defect);
  for (const auto& x : result.states) finite = finite && x.allFinite();
  for (const auto& u : result.controls) finite = finite && u.allFinite();
  for (double t : result.times_s) finite = finite && std::isfinite(t);
  for (const auto& s : result.segments) {
    finite = finite && std::isfinite(s.duration_s) && s.end_defect.allFinite() &&
             std::isfinite(s.cost_gradient_per_s);
  }
  return finite;
}

Result<PlanarUav> SolveMission(const Mission& mission, SolveOptions options = {}) {
  Solver<PlanarUav> solver;
  return solver.Solve(BuildProblem(mission).value(), options).value();
}

struct EdgeCase {
  const char* name;
  Mission (*make)();
};

void PrintTo(const EdgeCase& edge, std::ostream* os) { *os << edge.name; }

class EdgeCaseTest : public ::testing::TestWithParam<EdgeCase> {};

TEST_P(EdgeCaseTest, EndsWithAStatusAndFiniteNumbers) {
  const Mission mission = GetParam().make();
  SolveOptions options;
  const Result<PlanarUav> result = SolveMission(mission, options);
  EXPECT_TRUE(AllFinite(result));
  EXPECT_NE(result.status, SolveStatus::kStopped);
  EXPECT_FALSE(result.message.empty() && result.status != SolveStatus::kConverged);
  // Up to four attempts (the path guess, a steady turn, the two loop retries), each bounded by the
  // iteration limit.
  EXPECT_LE(result.iterations, 4 * options.max_iterations);
  for (const auto& segment : result.segments) {
    EXPECT_GE(segment.duration_s, mission.min_segment_duration_s);
    EXPECT_LE(segment.duration_s, mission.max_segment_duration_s);
  }
}

Mission WithWaypoints(std::vector<Pose2D> waypoints, Pose2D goal) {
  Mission mission = PaperScenario2(true);
  mission.waypoints = std::move(waypoints);
  mission.goal = goal;
  return mission;
}

INSTANTIATE_TEST_SUITE_P(
    Missions, EdgeCaseTest,
    ::testing::Values(EdgeCase{"waypoint_at_start",
                               [] {
                                 return WithWaypoints({{0, 0, 0}}, {10, 10, 90});
                               }},
                      EdgeCase{"coincident_waypoints",
                               [] {
                                 return WithWaypoints({{8, 12, 60}, {8, 12, 60}}, {28, 33, 90});
                               }},
                      EdgeCase{"waypoint_behind",
                               [] {
                                 return WithWaypoints({{-10, 0, 0}}, {10, 0, 0});
                               }},
                      EdgeCase{"reversal_180",
                               [] {
                                 return WithWaypoints({}, {0, 10, 180});
                               }},
                      EdgeCase{"unreachable",
                               [] {
                                 return WithWaypoints({{100, 0, 0}}, {120, 0, 0});
                               }},
                      EdgeCase{"goal_1e6_away",
                               [] {
                                 return WithWaypoints({}, {1e6, 1e6, 0});
                               }},
                      EdgeCase{"waypoint_weight_1e9",
                               [] {
                                 Mission m = PaperScenario2(true);
                                 m.waypoint_weight = 1e9;
                                 return m;
                               }},
                      EdgeCase{"waypoint_weight_1e_minus9",
                               [] {
                                 Mission m = PaperScenario2(true);
                                 m.waypoint_weight = 1e-9;
                                 return m;
                               }},
                      EdgeCase{"control_weight_1e9",
                               [] {
                                 Mission m = PaperScenario2(true);
                                 m.control_weight = 1e9;
                                 return m;
                               }},
                      EdgeCase{"control_weight_1e_minus9",
                               [] {
                                 Mission m = PaperScenario2(true);
                                 m.control_weight = 1e-9;
                                 return m;
                               }},
                      EdgeCase{"speed_at_its_limit",  // 1e4 m/s (kMaxSpeed_m_s)
                               [] {
                                 Mission m = PaperScenario2(true);
                                 m.speed_m_s = kMaxSpeed_m_s;
                                 return m;
                               }},
                      EdgeCase{"one_step_segments",
                               [] {
                                 Mission m = PaperScenario2(true);
                                 m.steps_per_segment = 1;
                                 return m;
                               }}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(EdgeGeometryTest, CoordinatesOfAMillionMetresGiveTheSamePlan) {
  Mission far = PaperScenario2(true);
  const auto shift = [](Pose2D* pose) {
    pose->x_m += 1e6;
    pose->y_m -= 1e6;
  };
  shift(&far.start);
  shift(&far.goal);
  for (Pose2D& waypoint : far.waypoints) shift(&waypoint);
  const Result<PlanarUav> shifted = SolveMission(far);
  const Result<PlanarUav> original = SolveMission(PaperScenario2(true));
  ASSERT_EQ(shifted.status, SolveStatus::kConverged);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(shifted.segments[j].duration_s, original.segments[j].duration_s, 1e-5);
  }
  EXPECT_NEAR(shifted.cost, original.cost, 1e-7);
}

TEST(EdgeGeometryTest, ReversalIsFlownWithinTheTurnLimit) {
  const Result<PlanarUav> result = SolveMission(WithWaypoints({}, {0, 10, 180}));
  ASSERT_EQ(result.status, SolveStatus::kConverged);
  EXPECT_LT(result.max_defect, 1e-2);
}

// A waypoint behind the vehicle needs a loop that the short-way start does not find: the loop
// retries must find a much cheaper plan than the solve without them.
TEST(EdgeGeometryTest, LoopRetriesImproveAWaypointBehind) {
  const Mission behind = WithWaypoints({{-10, 0, 0}}, {10, 0, 0});
  SolveOptions no_retry;
  no_retry.retry_defect = 0.0;
  const Result<PlanarUav> plain = SolveMission(behind, no_retry);
  const Result<PlanarUav> retried = SolveMission(behind);
  EXPECT_LT(retried.cost, 0.5 * plain.cost);
  EXPECT_LT(retried.segments[0].end_defect.lpNorm<Eigen::Infinity>(),
            plain.segments[0].end_defect.lpNorm<Eigen::Infinity>());
}

TEST(EdgeGeometryTest, AnUnreachableWaypointIsMissedByRoughlyTheShortfall) {
  // 100 m away, at most 38 s at 1 m/s: the plan flies straight at full duration.
  const Result<PlanarUav> result = SolveMission(WithWaypoints({{100, 0, 0}}, {120, 0, 0}));
  EXPECT_NEAR(result.segments[0].duration_s, 38.0, 1e-9);
  EXPECT_NEAR(result.segments[0].end_defect[0], -62.0, 0.5);
}

// Finite but absurd magnitudes overflow the cost to infinity: BuildProblem refuses them by name
// (fuzz_plan_request found a speed of 1.3e284 m/s and a waypoint 7.2e221 m away).
TEST(EdgeCaseTest, AbsurdMagnitudesAreRefusedByName) {
  Mission mission = PaperScenario2(true);
  mission.speed_m_s = 1.3e284;
  EXPECT_NE(BuildProblem(mission).status().message().find("speed_m_s"), absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.max_lateral_accel_deg_s2 = 1e300;
  EXPECT_NE(BuildProblem(mission).status().message().find("max_lateral_accel_deg_s2"),
            absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.waypoints[0].y_m = 7.2e221;
  EXPECT_NE(BuildProblem(mission).status().message().find("waypoints[0].y_m"),
            absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.goal.heading_deg = 1e7;
  EXPECT_NE(BuildProblem(mission).status().message().find("goal.heading_deg"),
            absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.speed_m_s = 1.27e-312;
  EXPECT_NE(BuildProblem(mission).status().message().find("speed_m_s"), absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.waypoint_weight = 1e300;
  EXPECT_NE(BuildProblem(mission).status().message().find("waypoint_weight"),
            absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.max_segment_duration_s = 1e300;
  EXPECT_NE(BuildProblem(mission).status().message().find("max_segment_duration_s"),
            absl::string_view::npos);
  mission = PaperScenario2(true);  // the largest accepted values still build
  mission.speed_m_s = kMaxSpeed_m_s;
  mission.goal.x_m = kMaxCoordinate_m;
  EXPECT_TRUE(BuildProblem(mission).ok());
}

}  // namespace
}  // namespace mspddp
