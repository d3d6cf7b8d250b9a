// Segment-parallel solves (core/parallel_help.h): half of each iteration's segments on a second
// thread gives the one-thread answer bit for bit, whether the helper runs its half, refuses it or
// withdraws it; and small or coupled problems are never split.

#include <gtest/gtest.h>

#include "bench/missions.h"
#include "core/mission.h"
#include "core/parallel_help.h"
#include "core/solver.h"

namespace mspddp {
namespace {

// Records the offers; refuses them, or takes them and then withdraws them unrun.
class ScriptedHelp final : public ParallelHelp {
 public:
  explicit ScriptedHelp(bool accept) : accept_(accept) {}
  bool TryStart(absl::FunctionRef<void()>) override {
    ++offers;
    return accept_;
  }
  bool Join() override {
    ++joins;
    return false;
  }
  int offers = 0;
  int joins = 0;

 private:
  bool accept_;
};

Result<PlanarUav> Solve(const Mission& mission, ParallelHelp* help) {
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  SolveOptions options;
  options.parallel_help = help;
  EXPECT_TRUE(SolveMission(mission, options, &solver, &result).ok());
  return result;
}

void ExpectIdentical(const Result<PlanarUav>& a, const Result<PlanarUav>& b) {
  ASSERT_EQ(a.status, b.status);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.cost, b.cost);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (size_t j = 0; j < a.segments.size(); ++j) {
    EXPECT_EQ(a.segments[j].duration_s, b.segments[j].duration_s) << j;
  }
  ASSERT_EQ(a.controls.size(), b.controls.size());
  for (size_t k = 0; k < a.controls.size(); ++k) {
    ASSERT_EQ(a.controls[k], b.controls[k]) << k;
    ASSERT_EQ(a.states[k], b.states[k]) << k;
  }
}

// 60 waypoints, 61 segments of 180 steps: 10 980 steps, past the default 8 000.
TEST(ParallelSolveTest, TwoThreadsGiveTheOneThreadAnswerBitForBit) {
  const Mission mission = bench::ZigzagMission(60, true, 180);
  const Result<PlanarUav> serial = Solve(mission, nullptr);
  ASSERT_EQ(serial.status, SolveStatus::kConverged) << serial.message;
  HelperThread helper;
  const Result<PlanarUav> parallel = Solve(mission, &helper);
  ExpectIdentical(serial, parallel);
  // Every iteration while enough segments are active, so at least the first.
  EXPECT_GE(helper.tasks_run(), 1);
  EXPECT_LE(helper.tasks_run(), 2 * parallel.iterations + 2);
}

TEST(ParallelSolveTest, AHelperWithNoIdleThreadLeavesTheWholeIterationToTheCaller) {
  const Mission mission = bench::ZigzagMission(60, true, 180);
  ScriptedHelp refusing(/*accept=*/false);
  const Result<PlanarUav> refused = Solve(mission, &refusing);
  EXPECT_GE(refusing.offers, 1);
  EXPECT_EQ(refusing.joins, 0);
  ExpectIdentical(Solve(mission, nullptr), refused);
}

TEST(ParallelSolveTest, AnOfferNoThreadTookIsRunByTheCaller) {
  const Mission mission = bench::ZigzagMission(60, true, 180);
  ScriptedHelp withdrawing(/*accept=*/true);
  const Result<PlanarUav> withdrawn = Solve(mission, &withdrawing);
  EXPECT_GE(withdrawing.offers, 1);
  EXPECT_EQ(withdrawing.joins, withdrawing.offers);
  ExpectIdentical(Solve(mission, nullptr), withdrawn);
}

TEST(ParallelSolveTest, SmallProblemsAreNotSplit) {
  ScriptedHelp help(/*accept=*/false);
  const Result<PlanarUav> result = Solve(PaperScenario2(true), &help);  // 540 steps
  EXPECT_EQ(result.status, SolveStatus::kConverged);
  EXPECT_EQ(help.offers, 0);
}

// The continuous mode couples every segment through its shooting states: one block, one thread.
TEST(ParallelSolveTest, TheContinuousModeIsNotSplit) {
  Mission mission = bench::ZigzagMission(60, true, 180);
  mission.shooting = ShootingMode::kContinuous;
  ScriptedHelp help(/*accept=*/false);
  const Result<PlanarUav> result = Solve(mission, &help);
  EXPECT_EQ(result.status, SolveStatus::kConverged) << result.message;
  EXPECT_EQ(help.offers, 0);
}

}  // namespace
}  // namespace mspddp
