// The paper's scenarios (section 5) against ../shared/paper/REPRODUCTION.md and Table 4.
#include <gtest/gtest.h>

#include "core/mission.h"
#include "core/solver.h"

namespace mspddp {
namespace {

using State = PlanarUav::State;

// The project's default start (each segment along its biarc), and the paper's: zero controls and
// 18 s durations with plain full DDP (the
// Gauss-Newton fallback, from zero controls, leads MSDDP into a local minimum that loops).
enum class Start { kDefault, kPaper };

Result<PlanarUav> SolveMission(const Mission& mission, Start start) {
  Problem<PlanarUav> problem = BuildProblem(mission).value();
  SolveOptions options;
  if (start == Start::kPaper) {
    problem.initial_guess = InitialGuess::kZero;
    for (auto& segment : problem.segments) segment.initial_duration_s = kPaperSegmentDuration_s;
    options.gauss_newton_fallback = false;
  }
  Solver<PlanarUav> solver;
  return solver.Solve(problem, options).value();
}

// Each component within `relative` of the expected value.
void ExpectDefectNear(const State& actual, const State& expected, double relative,
                      const std::string& where) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(actual[i], expected[i], relative * std::abs(expected[i]))
        << where << " component " << i;
  }
}

class Scenario2Test : public ::testing::TestWithParam<Start> {};

TEST_P(Scenario2Test, MspddpReproducesTheReferenceOptimum) {
  const Result<PlanarUav> result = SolveMission(PaperScenario2(true), GetParam());
  ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
  const double durations_s[] = {15.5032, 16.6342, 16.6590};
  const State defects[] = {State(1.2e-3, -3.0e-4, 5.6e-3), State(-1.3e-4, 8.8e-4, -5.7e-3),
                           State(4.7e-4, 2.9e-6, 5.9e-4)};
  ASSERT_EQ(result.segments.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(result.segments[j].duration_s, durations_s[j], 1e-3) << "segment " << j;
    ExpectDefectNear(result.segments[j].end_defect, defects[j], 0.10,
                     "segment " + std::to_string(j));
  }
  EXPECT_NEAR(result.cost, 0.228679, 1e-6);
}

TEST_P(Scenario2Test, MsddpReproducesTable4) {
  const Result<PlanarUav> result = SolveMission(PaperScenario2(false), GetParam());
  ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
  const State table4[] = {State(0.0026, 0.0029, 0.0114), State(0.0039, 0.0019, -0.0092),
                          State(0.0012, 0.0028, 0.0061)};
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(result.segments[j].duration_s, 18.0);
    ExpectDefectNear(result.segments[j].end_defect, table4[j], 0.10,
                     "segment " + std::to_string(j));
  }
  EXPECT_NEAR(result.cost, 0.460047, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Starts, Scenario2Test, ::testing::Values(Start::kDefault, Start::kPaper),
                         [](const auto& info) {
                           return info.param == Start::kDefault ? "Default" : "Paper";
                         });

class Scenario1Test : public ::testing::TestWithParam<int> {};

TEST_P(Scenario1Test, CaseConvergesThroughItsWaypoint) {
  const Mission mission = PaperScenario1(GetParam());
  const Result<PlanarUav> result = SolveMission(mission, Start::kDefault);
  ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
  ASSERT_EQ(result.segments.size(), 2u);
  EXPECT_LT(result.segments[0].end_defect.lpNorm<Eigen::Infinity>(), 1e-2) << "waypoint";
  EXPECT_LT(result.segments[1].end_defect.lpNorm<Eigen::Infinity>(), 2e-2) << "goal";
  for (const SegmentResult<PlanarUav>& segment : result.segments) {
    EXPECT_GE(segment.duration_s, mission.min_segment_duration_s);
    EXPECT_LE(segment.duration_s, mission.max_segment_duration_s);
  }
}

INSTANTIATE_TEST_SUITE_P(SixCases, Scenario1Test, ::testing::Range(1, 7));

}  // namespace
}  // namespace mspddp
