// Constraints on segment ends by augmented Lagrangian: hard waypoints against REPRODUCTION.md's
// hard-waypoint optimum, acceptance radii, free headings.
#include "core/augmented_lagrangian.h"

#include <gtest/gtest.h>

#include "core/mission.h"
#include "core/verdict.h"

namespace mspddp {
namespace {

// Every component of the flagged segments' end defects as an equality.
EndConstraints<PlanarUav> HardEnds(const std::vector<bool>& hard) {
  EndConstraints<PlanarUav> constraints;
  for (bool h : hard) {
    constraints.equal.push_back(h ? PlanarUav::State::Ones() : PlanarUav::State::Zero());
  }
  return constraints;
}

TEST(HardTargetsTest, Scenario2WithExactWaypointsReachesTheReferenceOptimum) {
  const Problem<PlanarUav> problem = BuildProblem(PaperScenario2(true)).value();
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveWithEndConstraints(&solver, problem, HardEnds({true, true, false}),
                                      SolveOptions{}, AugmentedLagrangianOptions{}, &result)
                  .ok());
  ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
  const double durations_s[] = {15.4991, 16.6337, 16.6590};
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(result.segments[j].duration_s, durations_s[j], 1e-3) << "segment " << j;
  }
  EXPECT_LT(result.segments[0].end_defect.lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LT(result.segments[1].end_defect.lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_GT(result.segments[2].end_defect.lpNorm<Eigen::Infinity>(), 1e-4);  // still penalised
  EXPECT_NEAR(result.cost, 0.229340, 1e-5);
}

TEST(HardTargetsTest, MissionWithHardWaypointsMatchesTheDirectCall) {
  Mission mission = PaperScenario2(true);
  mission.hard_waypoints = true;
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
  EXPECT_NEAR(result.cost, 0.229340, 1e-5);
  EXPECT_LT(result.segments[1].end_defect.lpNorm<Eigen::Infinity>(), 1e-6);
  mission.hard_waypoints = false;
  ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
  EXPECT_NEAR(result.cost, 0.228679, 1e-6);
  mission.speed_m_s = -1.0;
  EXPECT_EQ(SolveMission(mission, SolveOptions{}, &solver, &result).code(),
            absl::StatusCode::kInvalidArgument);
}

// Iterations and time count up over the outer iterations: progress never goes back, and the
// result's solve time covers every inner solve (it was the last one's, a fraction of a
// millisecond).
TEST(HardTargetsTest, ProgressAndSolveTimeCountEveryInnerSolve) {
  const Problem<PlanarUav> problem = BuildProblem(PaperScenario2(true)).value();
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  int last_iteration = 0;
  double last_elapsed_ms = 0.0;
  SolveOptions options;
  options.on_iteration = [&](const IterationInfo& info) {
    EXPECT_GT(info.iteration, last_iteration);
    EXPECT_GE(info.elapsed_ms, last_elapsed_ms) << "iteration " << info.iteration;
    last_iteration = info.iteration;
    last_elapsed_ms = info.elapsed_ms;
  };
  ASSERT_TRUE(SolveWithEndConstraints(&solver, problem, HardEnds({true, true, false}), options,
                                      AugmentedLagrangianOptions{}, &result)
                  .ok());
  ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
  EXPECT_EQ(result.iterations, last_iteration);
  EXPECT_GE(result.solve_time_ms, last_elapsed_ms);
}

TEST(HardTargetsTest, NeedsOneFlagPerSegment) {
  const Problem<PlanarUav> problem = BuildProblem(PaperScenario2(true)).value();
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  EXPECT_EQ(SolveWithEndConstraints(&solver, problem, HardEnds({true}), SolveOptions{},
                                    AugmentedLagrangianOptions{}, &result)
                .code(),
            absl::StatusCode::kInvalidArgument);
}

// An unreachable hard waypoint is given up (at the largest penalty, the violation stalls) and
// said: in the message, and by the verdict.
TEST(HardTargetsTest, UnreachableHardWaypointIsSaidAndJudgedMissed) {
  Mission mission = PaperScenario2(true);
  mission.waypoints = {{100.0, 0.0, 0.0}};  // beyond 38 s at 1 m/s
  mission.goal = {110.0, 0.0, 0.0};
  mission.hard_waypoints = true;
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
  EXPECT_NE(result.message.find("met only to"), std::string::npos) << result.message;
  EXPECT_TRUE(std::isfinite(result.cost));
  const std::vector<EndVerdict> verdicts = JudgeMission(mission, result);
  ASSERT_EQ(verdicts.size(), 2u);
  EXPECT_FALSE(verdicts[0].met);
  EXPECT_GT(verdicts[0].miss_distance_m, 50.0);
}

}  // namespace
}  // namespace mspddp
