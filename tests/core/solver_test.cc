// Behaviour of the solver beyond the paper's numbers: limits, monotone merit, reuse, the duration
// gradient, stopping, validation and the continuous shooting mode.
#include "core/solver.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>

#include "bench/missions.h"
#include "core/angles.h"
#include "core/biarc.h"
#include "core/mission.h"

namespace mspddp {
namespace {

Problem<PlanarUav> Scenario2(bool free_durations) {
  return BuildProblem(PaperScenario2(free_durations)).value();
}

TEST(SolverTest, ControlLimitHoldsAtEveryStepAndBinds) {
  Mission mission = PaperScenario2(true);
  mission.max_lateral_accel_deg_s2 = 8.0;  // tight enough to be active on the optimum
  const Problem<PlanarUav> problem = BuildProblem(mission).value();
  Solver<PlanarUav> solver;
  const Result<PlanarUav> result = solver.Solve(problem, SolveOptions{}).value();
  ASSERT_NE(result.status, SolveStatus::kFailed) << result.message;
  const double limit = DegToRad(8.0);
  double largest = 0.0;
  for (const PlanarUav::Control& u : result.controls) {
    ASSERT_LE(std::abs(u[0]), limit + 1e-12);
    largest = std::max(largest, std::abs(u[0]));
  }
  EXPECT_NEAR(largest, limit, 1e-9) << "the limit should be active somewhere";
}

TEST(SolverTest, PaperScenarioStaysInsideTheLimit) {
  for (bool free_durations : {true, false}) {
    Solver<PlanarUav> solver;
    const Result<PlanarUav> result = solver.Solve(Scenario2(free_durations), {}).value();
    for (const PlanarUav::Control& u : result.controls) {
      ASSERT_LE(std::abs(u[0]), DegToRad(30.0) + 1e-12);
    }
  }
}

TEST(SolverTest, MeritNeverRisesBetweenAcceptedIterations) {
  for (int scenario = 0; scenario < 3; ++scenario) {
    const Problem<PlanarUav> problem =
        scenario == 2 ? BuildProblem(PaperScenario1(4)).value() : Scenario2(scenario == 0);
    std::vector<double> merits;
    std::vector<int> iterations;
    SolveOptions options;
    options.on_iteration = [&](const IterationInfo& info) {
      merits.push_back(info.merit);
      iterations.push_back(info.iteration);
      EXPECT_EQ(info.durations_s.size(), problem.segments.size());
    };
    Solver<PlanarUav> solver;
    const Result<PlanarUav> result = solver.Solve(problem, options).value();
    ASSERT_GE(merits.size(), 2u);
    EXPECT_EQ(static_cast<int>(merits.size()), result.iterations);
    for (size_t i = 1; i < merits.size(); ++i) {
      EXPECT_LT(merits[i], merits[i - 1]) << "iteration " << iterations[i];
      EXPECT_EQ(iterations[i], iterations[i - 1] + 1);
    }
  }
}

TEST(SolverTest, ReusedInstanceMatchesAFreshOneAcrossSizes) {
  Mission large = PaperScenario1(2);
  large.steps_per_segment = 1800;
  const Problem<PlanarUav> problems[] = {Scenario2(true), BuildProblem(large).value(),
                                         Scenario2(false), Scenario2(true)};
  Solver<PlanarUav> reused;
  for (const Problem<PlanarUav>& problem : problems) {
    const Result<PlanarUav> again = reused.Solve(problem, {}).value();
    Solver<PlanarUav> fresh;
    const Result<PlanarUav> expected = fresh.Solve(problem, {}).value();
    EXPECT_EQ(again.iterations, expected.iterations);
    EXPECT_EQ(again.cost, expected.cost);
    ASSERT_EQ(again.segments.size(), expected.segments.size());
    for (size_t j = 0; j < again.segments.size(); ++j) {
      EXPECT_EQ(again.segments[j].duration_s, expected.segments[j].duration_s);
    }
    EXPECT_EQ(again.states.size(), expected.states.size());
  }
}

// The envelope theorem: at the optimum with a fixed duration, dJ*/dtheta_j is the value
// function's g at the segment's node. Checked against a central difference of two solves.
TEST(SolverTest, DurationGradientMatchesFiniteDifferenceOfOptimalCosts) {
  SolveOptions options;
  options.tolerance = 1e-10;
  Solver<PlanarUav> solver;
  const Result<PlanarUav> base = solver.Solve(Scenario2(false), options).value();
  ASSERT_EQ(base.status, SolveStatus::kConverged);
  const double h_s = 1e-3;
  for (int j = 0; j < 3; ++j) {
    double costs[2];
    for (int side = 0; side < 2; ++side) {
      Problem<PlanarUav> problem = Scenario2(false);
      problem.segments[j].initial_duration_s += side == 0 ? h_s : -h_s;
      costs[side] = solver.Solve(problem, options).value().cost;
    }
    const double fd = (costs[0] - costs[1]) / (2 * h_s);
    const double analytic = base.segments[j].cost_gradient_per_s;
    EXPECT_GT(std::abs(analytic), 1e-3) << "segment " << j;
    EXPECT_NEAR(analytic, fd, 1e-5 * std::abs(fd) + 1e-8) << "segment " << j;
  }
}

TEST(SolverTest, FreeDurationGradientVanishesAtTheOptimum) {
  Solver<PlanarUav> solver;
  SolveOptions options;
  options.tolerance = 1e-9;
  const Result<PlanarUav> result = solver.Solve(Scenario2(true), options).value();
  ASSERT_EQ(result.status, SolveStatus::kConverged);
  for (const SegmentResult<PlanarUav>& segment : result.segments) {
    EXPECT_LT(std::abs(segment.cost_gradient_per_s), 1e-8);
  }
}

TEST(SolverTest, CancelFlagStopsWithinOneIteration) {
  std::atomic<bool> cancel{false};
  SolveOptions options;
  options.cancel = &cancel;
  options.on_iteration = [&](const IterationInfo& info) {
    if (info.iteration == 3) cancel = true;
  };
  Solver<PlanarUav> solver;
  const Result<PlanarUav> result = solver.Solve(Scenario2(true), options).value();
  EXPECT_EQ(result.status, SolveStatus::kStopped);
  EXPECT_EQ(result.iterations, 3);
  EXPECT_EQ(result.message, "cancelled");
  EXPECT_TRUE(std::isfinite(result.cost));
  EXPECT_EQ(result.segments.size(), 3u);
}

TEST(SolverTest, PassedDeadlineStopsBeforeTheFirstIteration) {
  SolveOptions options;
  options.deadline = std::chrono::steady_clock::now();
  Solver<PlanarUav> solver;
  const Result<PlanarUav> result = solver.Solve(Scenario2(true), options).value();
  EXPECT_EQ(result.status, SolveStatus::kStopped);
  EXPECT_EQ(result.iterations, 0);
  EXPECT_EQ(result.message, "deadline passed");
  EXPECT_EQ(result.segments[0].duration_s, Scenario2(true).segments[0].initial_duration_s);
}

TEST(SolverTest, IterationLimitIsReported) {
  SolveOptions options;
  options.max_iterations = 2;
  options.retry_defect = 0.0;  // no retries: each would take its own 2 iterations
  Solver<PlanarUav> solver;
  const Result<PlanarUav> result = solver.Solve(Scenario2(true), options).value();
  EXPECT_EQ(result.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(result.iterations, 2);
  EXPECT_TRUE(std::isfinite(result.cost));
}

TEST(SolverTest, TrajectoryCoversEveryStepWithTimesAddingUp) {
  Solver<PlanarUav> solver;
  const Problem<PlanarUav> problem = Scenario2(true);
  const Result<PlanarUav> result = solver.Solve(problem, {}).value();
  ASSERT_EQ(result.states.size(), 541u);
  ASSERT_EQ(result.times_s.size(), 541u);
  for (size_t i = 1; i < result.times_s.size(); ++i) {
    ASSERT_GT(result.times_s[i], result.times_s[i - 1]);
  }
  double total_s = 0.0;
  for (const auto& segment : result.segments) total_s += segment.duration_s;
  EXPECT_NEAR(result.times_s.back(), total_s, 1e-9);
  EXPECT_EQ(result.states.front(), problem.start);
  // In the paper's mode segment 2 starts exactly at waypoint 1.
  EXPECT_EQ(result.states[180], problem.segments[0].target);
  EXPECT_EQ(result.segment_of_point[180], 1);
}

TEST(SolverTest, ContinuousModeClosesEveryGap) {
  Problem<PlanarUav> problem = Scenario2(true);
  problem.shooting = ShootingMode::kContinuous;
  Solver<PlanarUav> solver;
  const Result<PlanarUav> result = solver.Solve(problem, {}).value();
  ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
  PlanarUav model;
  for (int j = 1; j < 3; ++j) {
    EXPECT_LT(result.segments[j].start_gap.lpNorm<Eigen::Infinity>(), 1e-9) << "node " << j;
    EXPECT_LT(result.segments[j - 1].end_defect.lpNorm<Eigen::Infinity>(), 1e-2);
  }
  // Continuity: one Euler step from the last point of a segment lands on the next one's first.
  const int last = 179;
  const double dt_s = result.segments[0].duration_s / 180;
  const PlanarUav::State next =
      result.states[last] + model.Derivative(result.states[last], result.controls[last]) * dt_s;
  EXPECT_LT(model.Difference(next, result.states[180]).norm(), 1e-9);
  // Its durations differ from the pinned mode's only by the waypoint mismatch's effect.
  EXPECT_NEAR(result.segments[0].duration_s, 15.50, 0.05);
}

TEST(SolverTest, ContinuousModeConvergesWithFixedDurationsToo) {
  Problem<PlanarUav> problem = Scenario2(false);
  problem.shooting = ShootingMode::kContinuous;
  Solver<PlanarUav> solver;
  const Result<PlanarUav> result = solver.Solve(problem, {}).value();
  ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
  EXPECT_LT(result.max_defect, 2e-2);
  EXPECT_LT(result.cost, 0.460047);  // continuity frees the start of every segment
  for (int j = 1; j < 3; ++j) EXPECT_LT(result.segments[j].start_gap.norm(), 1e-9);
}

// The continuous mode couples every segment in one block. Its default curvature (kAuto) is
// Gauss-Newton there: with full DDP this survey stopped at the 200-iteration limit (cost 1038,
// durations at their 38 s bound), and a 3-waypoint one converged to a poor optimum (1.87, against
// 0.7152). Ipopt's optimum of the 10-waypoint case is in tests/peer/agreement_test.cc.
TEST(SolverTest, ContinuousModeConvergesOnAZigzagSurvey) {
  for (const int waypoints : {3, 10}) {
    Mission mission = bench::ZigzagMission(waypoints, true, 180);
    mission.shooting = ShootingMode::kContinuous;
    const Problem<PlanarUav> problem = BuildProblem(mission).value();
    Solver<PlanarUav> solver;
    const Result<PlanarUav> result = solver.Solve(problem, {}).value();
    ASSERT_EQ(result.status, SolveStatus::kConverged) << waypoints << ": " << result.message;
    EXPECT_LT(result.max_defect, 2e-2) << waypoints;
    for (size_t j = 0; j < result.segments.size(); ++j) {
      EXPECT_LT(result.segments[j].start_gap.lpNorm<Eigen::Infinity>(), 1e-9) << j;
      EXPECT_LT(result.segments[j].duration_s, 25.0) << j;  // legs of about 16 m at 1 m/s
    }
  }
}

// The default start flies each segment along its biarc for the biarc's flight time: on scenario 2
// it reaches the optimum found from the paper's start (zero controls, 18 s) in at most half the
// iterations of a steady turn over 18 s.
TEST(SolverTest, PathStartReachesTheSameOptimumInFewerIterations) {
  Solver<PlanarUav> solver;
  const Problem<PlanarUav> path = Scenario2(true);
  ASSERT_EQ(path.initial_guess, InitialGuess::kPath);
  Problem<PlanarUav> turn = path;
  turn.initial_guess = InitialGuess::kSteadyTurn;
  for (auto& segment : turn.segments) segment.initial_duration_s = kPaperSegmentDuration_s;
  const Result<PlanarUav> from_path = solver.Solve(path, {}).value();
  const Result<PlanarUav> from_turn = solver.Solve(turn, {}).value();
  ASSERT_EQ(from_path.status, SolveStatus::kConverged);
  ASSERT_EQ(from_turn.status, SolveStatus::kConverged);
  EXPECT_NEAR(from_path.cost, from_turn.cost, 1e-9 * from_turn.cost);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(from_path.segments[j].duration_s, from_turn.segments[j].duration_s, 1e-6);
    // The biarc's flight time is already within 1 % of the optimal duration.
    EXPECT_NEAR(path.segments[j].initial_duration_s, from_path.segments[j].duration_s,
                0.01 * from_path.segments[j].duration_s);
    EXPECT_EQ(from_path.segments[j].initial_duration_s, path.segments[j].initial_duration_s);
    EXPECT_EQ(from_turn.segments[j].initial_duration_s, kPaperSegmentDuration_s);
  }
  EXPECT_LE(2 * from_path.iterations, from_turn.iterations);
}

// On the 100-waypoint zigzag a steady turn over 18 s ends in a poor local optimum with one
// segment at its 38 s bound (cost 17.74); the path start finds the better one (17.12), every leg
// near its length.
TEST(SolverTest, PathStartAvoidsAPoorOptimumOnALongSurvey) {
  Mission mission = bench::ZigzagMission(100, true, 180);
  Solver<PlanarUav> solver;
  const Result<PlanarUav> from_path = solver.Solve(BuildProblem(mission).value(), {}).value();
  mission.initial_segment_duration_s = kPaperSegmentDuration_s;
  Problem<PlanarUav> turn = BuildProblem(mission).value();
  turn.initial_guess = InitialGuess::kSteadyTurn;
  const Result<PlanarUav> from_18s = solver.Solve(turn, {}).value();
  ASSERT_EQ(from_path.status, SolveStatus::kConverged);
  ASSERT_EQ(from_18s.status, SolveStatus::kConverged);
  EXPECT_LT(from_path.cost, from_18s.cost - 0.1);
  for (const SegmentResult<PlanarUav>& segment : from_path.segments) {
    EXPECT_LT(segment.duration_s, 25.0);
  }
}

// 1-5 waypoints, each within 15 m of the last, with random headings: harder than a survey (legs
// with large turns where the biarc loops or outturns the vehicle).
Mission RandomMission(std::mt19937* rng) {
  std::uniform_real_distribution<double> step_m(-15.0, 15.0), heading_deg(-180.0, 180.0);
  std::uniform_int_distribution<int> waypoints(1, 5);
  Mission mission;
  Pose2D last = mission.start;
  for (int i = waypoints(*rng); i > 0; --i) {
    last = {last.x_m + step_m(*rng), last.y_m + step_m(*rng), heading_deg(*rng)};
    mission.waypoints.push_back(last);
  }
  mission.goal = {last.x_m + step_m(*rng), last.y_m + step_m(*rng), heading_deg(*rng)};
  return mission;
}

// The default start (biarc, then steady-turn retries where it misses) against the steady turn over
// 18 s, on random missions: over many of them it is rarely costlier, far more often cheaper, in
// fewer iterations (core/multi_start.h; docs/performance.md); here a seeded 60.
TEST(SolverTest, DefaultStartBeatsTheSteadyTurnOnRandomMissions) {
  std::mt19937 rng(11);
  Solver<PlanarUav> solver;
  int much_costlier = 0, much_cheaper = 0, iterations = 0, turn_iterations = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Mission mission = RandomMission(&rng);
    const Problem<PlanarUav> problem = BuildProblem(mission).value();
    const Result<PlanarUav> path = solver.Solve(problem, {}).value();
    for (size_t j = 0; j < problem.segments.size(); ++j) {
      // The kept attempt's start: the biarc's flight time, or the steady-turn retry's 18 s.
      const double start_s = path.segments[j].initial_duration_s;
      const double retry_s =
          std::clamp(18.0, problem.segments[j].min_duration_s, problem.segments[j].max_duration_s);
      EXPECT_TRUE(start_s == problem.segments[j].initial_duration_s || start_s == retry_s)
          << "trial " << trial << " segment " << j << ": " << start_s;
    }
    mission.initial_segment_duration_s = 18.0;
    Problem<PlanarUav> turn = BuildProblem(mission).value();
    turn.initial_guess = InitialGuess::kSteadyTurn;
    const Result<PlanarUav> steady = solver.Solve(turn, {}).value();
    EXPECT_EQ(path.status, SolveStatus::kConverged) << "trial " << trial << ": " << path.message;
    much_costlier += path.cost > 1.5 * steady.cost;
    much_cheaper += steady.cost > 1.5 * path.cost;
    iterations += path.iterations;
    turn_iterations += steady.iterations;
  }
  EXPECT_GE(much_cheaper, 5 * std::max(1, much_costlier));
  EXPECT_LT(iterations, turn_iterations);
}

// Full DDP can still be chosen in the continuous mode; on scenario 2 it reaches the same optimum.
TEST(SolverTest, ContinuousModeWithSecondOrderCurvatureReachesTheSameOptimum) {
  Problem<PlanarUav> problem = Scenario2(true);
  problem.shooting = ShootingMode::kContinuous;
  Solver<PlanarUav> solver;
  const Result<PlanarUav> automatic = solver.Solve(problem, {}).value();
  SolveOptions second_order;
  second_order.curvature = DynamicsCurvature::kSecondOrder;
  const Result<PlanarUav> full = solver.Solve(problem, second_order).value();
  ASSERT_EQ(automatic.status, SolveStatus::kConverged);
  ASSERT_EQ(full.status, SolveStatus::kConverged);
  EXPECT_NEAR(full.cost, automatic.cost, 1e-9 * automatic.cost);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(full.segments[j].duration_s, automatic.segments[j].duration_s, 1e-6) << j;
  }
}

TEST(SolverTest, HeadingTargetsAreComparedModulo360) {
  Mission wrapped = PaperScenario2(true);
  wrapped.goal.heading_deg = 90.0 - 360.0;
  wrapped.waypoints[0].heading_deg = 60.0 + 720.0;
  Solver<PlanarUav> solver;
  const Result<PlanarUav> a = solver.Solve(BuildProblem(wrapped).value(), {}).value();
  const Result<PlanarUav> b = solver.Solve(Scenario2(true), {}).value();
  EXPECT_NEAR(a.cost, b.cost, 1e-9);
  EXPECT_NEAR(a.segments[2].duration_s, b.segments[2].duration_s, 1e-6);
}

struct BadProblemCase {
  const char* name;
  void (*mutate)(Problem<PlanarUav>*);
  const char* field;
};

void PrintTo(const BadProblemCase& bad, std::ostream* os) { *os << bad.name; }

class ValidationTest : public ::testing::TestWithParam<BadProblemCase> {};

TEST_P(ValidationTest, NamesTheField) {
  Problem<PlanarUav> problem = Scenario2(true);
  GetParam().mutate(&problem);
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  const absl::Status status = solver.Solve(problem, {}, &result);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find(GetParam().field), absl::string_view::npos) << status;
}

INSTANTIATE_TEST_SUITE_P(
    BadProblems, ValidationTest,
    ::testing::Values(
        BadProblemCase{"no_segments", [](Problem<PlanarUav>* p) { p->segments.clear(); },
                       "segments"},
        BadProblemCase{"nan_start", [](Problem<PlanarUav>* p) { p->start[0] = NAN; }, "start"},
        BadProblemCase{"zero_steps", [](Problem<PlanarUav>* p) { p->segments[1].steps = 0; },
                       "segments[1].steps"},
        BadProblemCase{"inf_target",
                       [](Problem<PlanarUav>* p) { p->segments[2].target[1] = INFINITY; },
                       "segments[2].target"},
        BadProblemCase{"min_above_max",
                       [](Problem<PlanarUav>* p) { p->segments[0].min_duration_s = 40; },
                       "segments[0].max_duration_s"},
        BadProblemCase{"initial_outside",
                       [](Problem<PlanarUav>* p) { p->segments[0].initial_duration_s = 50; },
                       "segments[0].initial_duration_s"},
        BadProblemCase{"negative_weight",
                       [](Problem<PlanarUav>* p) { p->segments[0].endpoint_weight[0] = -1; },
                       "segments[0].endpoint_weight"},
        BadProblemCase{"zero_control_weight",
                       [](Problem<PlanarUav>* p) { p->control_weight[0] = 0; }, "control_weight"},
        BadProblemCase{"inverted_limits", [](Problem<PlanarUav>* p) { p->control_min[0] = 1; },
                       "control_min"},
        BadProblemCase{"initial_controls_size",
                       [](Problem<PlanarUav>* p) { p->initial_controls.resize(3); },
                       "initial_controls"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(MissionTest, BadMissionFieldsAreNamed) {
  Mission mission = PaperScenario2(true);
  mission.waypoints[1].y_m = NAN;
  EXPECT_NE(BuildProblem(mission).status().message().find("waypoints[1].y_m"),
            absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.speed_m_s = 0.0;
  EXPECT_NE(BuildProblem(mission).status().message().find("speed_m_s"), absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.min_segment_duration_s = 40.0;
  EXPECT_FALSE(BuildProblem(mission).ok());
  mission = PaperScenario2(true);
  mission.steps_per_segment = 0;
  EXPECT_NE(BuildProblem(mission).status().message().find("steps_per_segment"),
            absl::string_view::npos);
}

// Unset, MSPDDP's initial durations are each leg's biarc flight time within the bounds, and
// MSDDP's the paper's fixed 18 s; a given one applies to every segment.
TEST(MissionTest, InitialDurationsComeFromThePathUnlessGiven) {
  Mission mission = PaperScenario2(true);
  mission.speed_m_s = 2.0;
  const Problem<PlanarUav> path = BuildProblem(mission).value();
  for (size_t j = 0; j < path.segments.size(); ++j) {
    const PlanarUav::State from = j == 0 ? path.start : path.segments[j - 1].target;
    const PlanarUav::State& to = path.segments[j].target;
    const Biarc biarc = FitBiarc(from[0], from[1], from[2], to[0], to[1], to[2]).value();
    EXPECT_DOUBLE_EQ(path.segments[j].initial_duration_s, biarc.length_m() / 2.0) << j;
  }
  mission.max_segment_duration_s = 7.0;  // below the legs' flight times (7.8-8.4 s at 2 m/s)
  const Problem<PlanarUav> capped = BuildProblem(mission).value();
  for (const auto& segment : capped.segments) EXPECT_EQ(segment.initial_duration_s, 7.0);
  mission = PaperScenario2(false);
  const Problem<PlanarUav> fixed = BuildProblem(mission).value();
  for (const auto& segment : fixed.segments) {
    EXPECT_EQ(segment.initial_duration_s, kPaperSegmentDuration_s);
  }
  mission.max_segment_duration_s = 10.0;  // MSDDP's default 18 s no longer fits: named
  EXPECT_NE(BuildProblem(mission).status().message().find("initial_segment_duration_s"),
            absl::string_view::npos);
  mission = PaperScenario2(true);
  mission.initial_segment_duration_s = 12.0;
  const Problem<PlanarUav> given = BuildProblem(mission).value();
  for (const auto& segment : given.segments) EXPECT_EQ(segment.initial_duration_s, 12.0);
}

TEST(SolverTest, BadOptionsAreRejected) {
  SolveOptions options;
  options.tolerance = 0.0;
  Solver<PlanarUav> solver;
  EXPECT_EQ(solver.Solve(Scenario2(true), options).status().code(),
            absl::StatusCode::kInvalidArgument);
  options = SolveOptions();
  options.retry_duration_s = std::nan("");
  const absl::Status status = solver.Solve(Scenario2(true), options).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("retry_duration_s"), absl::string_view::npos);
}

}  // namespace
}  // namespace mspddp
