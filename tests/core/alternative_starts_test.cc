// The other local optima for targets behind the vehicle (core/alternative_starts.h) and the wide
// first iterate they start from (PlanarUav::ShortestPathGuess with fill_duration). The comparison
// with Ipopt on 26 such missions is tests/peer/hard_missions_test.cc.

#include "core/alternative_starts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "bench/missions.h"
#include "core/angles.h"
#include "core/dubins.h"
#include "core/mission.h"
#include "core/mission_constraints.h"
#include "core/planar_uav.h"
#include "core/solver.h"

namespace mspddp {
namespace {

using State = PlanarUav::State;

// An independent Euler rollout of a guess's controls (fine steps), returning the end state and
// the largest control.
template <class Guess>
State FlyGuess(const PlanarUav& model, const Guess& guess, const State& from, double duration_s,
               double* max_control) {
  constexpr int kSteps = 40000;
  const double dt_s = duration_s / kSteps;
  State x = from;
  *max_control = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const double u = guess.At((k + 0.5) / kSteps)[0];
    *max_control = std::max(*max_control, std::abs(u));
    x[0] += model.speed_m_s * std::cos(x[2]) * dt_s;
    x[1] += model.speed_m_s * std::sin(x[2]) * dt_s;
    x[2] += u / model.speed_m_s * dt_s;
  }
  return x;
}

TEST(WideTurnGuessTest, FliesTheWholeDurationToTheTargetWithinTheTurnLimit) {
  const PlanarUav model;  // 1 m/s
  const double max_accel = std::numbers::pi / 6.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-9.0, 9.0), heading(-3.1, 3.1);
  int exact = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const State from(0.0, 0.0, heading(rng));
    const State to(coordinate(rng), coordinate(rng), heading(rng));
    const double duration_s = 38.0;
    const PlanarUav::ShortestPathGuess wide(model, from, to, duration_s, max_accel, true);
    double max_control = 0.0;
    const State end = FlyGuess(model, wide, from, duration_s, &max_control);
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    // Meets the target at the duration's end where the widened path is exactly V T long (not
    // where the shortest path's length jumps past V T as its type changes).
    const std::optional<DubinsPath> path = PlanarUav::ShortestPathGuess::FillingPath(
        model, from, to, max_accel, model.speed_m_s * duration_s);
    ASSERT_TRUE(path.has_value());
    EXPECT_GE(path->total_m(), model.speed_m_s * duration_s * (1 - 1e-9));
    // Its turns are wider than the tightest (38 m of path for at most 13 m of distance).
    EXPECT_LT(max_control, 0.9 * max_accel);
    EXPECT_GT(max_control, 0.0);
    if (path->total_m() > model.speed_m_s * duration_s * (1 + 1e-6)) continue;
    ++exact;
    EXPECT_NEAR(end[0], to[0], 5e-3);  // Euler at 1 mm steps
    EXPECT_NEAR(end[1], to[1], 5e-3);
    EXPECT_NEAR(WrapAngle(end[2] - to[2]), 0.0, 1e-3);  // the arcs' ends fall between steps
  }
  EXPECT_GE(exact, 15) << "of 20 widened paths exactly V T long";
}

TEST(WideTurnGuessTest, IsTheTightestPathWhenThatOneFillsTheDurationAlready) {
  const PlanarUav model;
  const double max_accel = std::numbers::pi / 6.0;
  const State from(0.0, 0.0, 0.0), to(-3.0, 4.0, std::numbers::pi);
  const double length_m = PlanarUav::ShortestPathGuess::Length(model, from, to, max_accel);
  const double duration_s = 0.9 * length_m / model.speed_m_s;  // too short for any path
  const PlanarUav::ShortestPathGuess wide(model, from, to, duration_s, max_accel, true);
  const PlanarUav::ShortestPathGuess tight(model, from, to, duration_s, max_accel);
  for (double fraction : {0.05, 0.3, 0.6, 0.95}) {
    EXPECT_EQ(wide.At(fraction)[0], tight.At(fraction)[0]) << fraction;
  }
}

TEST(AlternativeStartsTest, TargetBehindIsMoreThanNinetyDegreesOffTheStartHeading) {
  Problem<PlanarUav> problem;
  problem.start = State(0.0, 0.0, 0.0);
  problem.segments.resize(1);
  const auto behind = [&](double x, double y) {
    problem.segments[0].target = State(x, y, 0.0);
    return TargetBehind(problem, 0);
  };
  EXPECT_FALSE(behind(5.0, 0.0));
  EXPECT_FALSE(behind(0.1, 5.0));
  EXPECT_TRUE(behind(-0.1, 5.0));
  EXPECT_TRUE(behind(-5.0, -1.0));
  problem.start[2] = std::numbers::pi;  // now facing -x
  EXPECT_TRUE(behind(5.0, 0.0));
  EXPECT_FALSE(behind(-5.0, 0.0));
}

TEST(AlternativeStartsTest, SegmentCostsAddUpToTheCost) {
  const Problem<PlanarUav> problem = BuildProblem(PaperScenario2(true)).value();
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(solver.Solve(problem, SolveOptions(), &result).ok());
  double total = 0.0;
  for (const auto& segment : result.segments) total += segment.cost;
  EXPECT_NEAR(total, result.cost, 1e-12 * result.cost);
}

struct Solved {
  Result<PlanarUav> plain, alternatives;
};

// A mission solved under its end constraints, with and without the alternatives.
Solved SolveBoth(const Mission& mission, const SolveOptions& options,
                 const SolveOptions& alternatives_options) {
  const Problem<PlanarUav> problem = BuildProblem(mission).value();
  MissionConstraints<PlanarUav> ends;
  MakeMissionConstraints(mission, problem, &ends);
  Solver<PlanarUav> solver;
  Solved out;
  EXPECT_TRUE(SolveWithEndConstraints(&solver, problem, ends.constraints, options,
                                      MissionAlOptions(mission), &out.plain)
                  .ok());
  EXPECT_TRUE(SolveWithAlternativeStarts(&solver, problem, ends.constraints, alternatives_options,
                                         MissionAlOptions(mission), &out.alternatives)
                  .ok());
  return out;
}

TEST(AlternativeStartsTest, NoTargetBehindLeavesTheSolveAsItWas) {
  Mission mission = PaperScenario2(true);
  mission.shooting = ShootingMode::kContinuous;  // every target hard
  const Solved solved = SolveBoth(mission, SolveOptions(), SolveOptions());
  EXPECT_EQ(solved.alternatives.cost, solved.plain.cost);
  EXPECT_EQ(solved.alternatives.iterations, solved.plain.iterations);
}

// Seed 35 of the hard missions: its second target is behind; the tight turn there costs 2.494, the
// wide one at the 38 s bound 1.715 (Ipopt from its straight line: 1.996).
TEST(AlternativeStartsTest, ATargetBehindTakesTheCheaperWideTurnAndCountsEveryIteration) {
  const Mission mission = bench::HardMission(bench::HardMissionKind::kBehind, 35, 50);
  SolveOptions options;
  int calls = 0, last_iteration = -1;
  bool increasing = true;
  options.on_iteration = [&](const IterationInfo& info) {
    increasing &= info.iteration > last_iteration;
    last_iteration = info.iteration;
    ++calls;
  };
  const Solved solved = SolveBoth(mission, SolveOptions(), options);
  ASSERT_EQ(solved.plain.status, SolveStatus::kConverged);
  ASSERT_EQ(solved.alternatives.status, SolveStatus::kConverged);
  EXPECT_LT(solved.alternatives.max_defect, 1e-5);
  EXPECT_LT(solved.alternatives.cost, 0.9 * solved.plain.cost)
      << solved.alternatives.cost << " vs " << solved.plain.cost;
  // The cheaper turn is a wide one, at the segment's longest duration.
  const Problem<PlanarUav> problem = BuildProblem(mission).value();
  int at_bound = 0;
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    at_bound += std::abs(solved.alternatives.segments[j].duration_s -
                         problem.segments[j].max_duration_s) < 1e-6;
  }
  EXPECT_GT(at_bound, 0);
  // Progress counts up across every solve; the result counts them all.
  EXPECT_TRUE(increasing);
  EXPECT_GT(solved.alternatives.iterations, solved.plain.iterations);
  EXPECT_LE(last_iteration, solved.alternatives.iterations);
  EXPECT_GT(calls, solved.plain.iterations);
}

TEST(AlternativeStartsTest, RetriesOffLeaveTheSolveAsItWas) {
  const Mission mission = bench::HardMission(bench::HardMissionKind::kBehind, 35, 50);
  SolveOptions options;
  options.retry_defect = 0.0;
  const Solved solved = SolveBoth(mission, options, options);
  EXPECT_EQ(solved.alternatives.cost, solved.plain.cost);
  EXPECT_EQ(solved.alternatives.iterations, solved.plain.iterations);
}

}  // namespace
}  // namespace mspddp
