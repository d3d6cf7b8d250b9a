// Constraints on segment ends by augmented Lagrangian: hard waypoints against REPRODUCTION.md's
// hard-waypoint optimum, acceptance radii, free headings.
#include "core/augmented_lagrangian.h"

#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/inequality.h"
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

// Scenario 2 in the continuous mode, every target hard, solved tightly; waypoint 1 as `spec`.
Mission ContinuousScenario2(const TargetSpec& waypoint1) {
  Mission mission = PaperScenario2(true);
  mission.shooting = ShootingMode::kContinuous;
  mission.waypoint_specs = {waypoint1, TargetSpec{}};
  return mission;
}

SolveOptions Tight() {
  SolveOptions options;
  options.tolerance = 1e-9;
  return options;
}

double SolvedCost(const Mission& mission, Result<PlanarUav>* result) {
  Solver<PlanarUav> solver;
  EXPECT_TRUE(SolveMission(mission, Tight(), &solver, result).ok());
  EXPECT_EQ(result->status, SolveStatus::kConverged) << result->message;
  return result->cost;
}

// A free heading is the best fixed one: the free cost equals the minimum over waypoint 1's
// heading of the cost with that heading fixed (golden-section search to 1e-6 rad), at the heading
// the free plan passes with.
TEST(FreeHeadingTest, CostIsTheMinimumOverTheHeadingOfTheFixedHeadingCost) {
  Result<PlanarUav> result;
  const double free_cost = SolvedCost(
      ContinuousScenario2({.heading_free = true, .acceptance_radius_m = 0.0, .hard = std::nullopt}),
      &result);
  const double free_heading_rad = result.segments[0].end_state[2];
  const auto fixed_cost = [&](double heading_rad) {
    Mission mission = ContinuousScenario2({});
    mission.waypoints[0].heading_deg = RadToDeg(heading_rad);
    Result<PlanarUav> fixed;
    return SolvedCost(mission, &fixed);
  };
  // Bracketed by the legs' directions in and out (the bisector is the plan's first guess).
  const double in_rad = std::atan2(12.0, 8.0), out_rad = std::atan2(6.0, 15.0);
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = out_rad, b = in_rad;
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = fixed_cost(c), fd = fixed_cost(d);
  for (int i = 0; i < 60 && b - a > 1e-6; ++i) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - ratio * (b - a), fc = fixed_cost(c);
    } else {
      a = c, c = d, fc = fd, d = a + ratio * (b - a), fd = fixed_cost(d);
    }
  }
  ASSERT_LE(b - a, 1e-6);
  const double best_rad = (a + b) / 2.0;
  EXPECT_NEAR(fixed_cost(best_rad), free_cost, 1e-7 * free_cost);
  EXPECT_NEAR(best_rad, free_heading_rad, 1e-3);
  EXPECT_LE(free_cost, fixed_cost(DegToRad(60.0)));  // never worse than the paper's heading
}

// The pinned mode starts the next segment at the bisector of the legs in and out, and does not
// judge the end heading.
TEST(FreeHeadingTest, PinnedModeStartsTheNextSegmentAtTheBisector) {
  Mission mission = PaperScenario2(true);
  mission.waypoint_specs = {
      TargetSpec{.heading_free = true, .acceptance_radius_m = 0.0, .hard = std::nullopt},
      TargetSpec{}};
  const Problem<PlanarUav> problem = BuildProblem(mission).value();
  const double in_rad = std::atan2(12.0, 8.0), out_rad = std::atan2(6.0, 15.0);
  EXPECT_NEAR(problem.segments[0].target[2], (in_rad + out_rad) / 2.0, 1e-12);
  EXPECT_EQ(problem.segments[0].endpoint_weight[2], 0.0);
  EXPECT_EQ(problem.segments[0].endpoint_weight[0], mission.waypoint_weight);
  EXPECT_FALSE(EndTolerances(mission)[0].heading_deg.has_value());
  EXPECT_TRUE(EndTolerances(mission)[1].heading_deg.has_value());
}

// Waypoint 1 position-only (heading free) within radius r.
double RadiusCost(double radius_m, Result<PlanarUav>* result,
                  EndMultipliers<PlanarUav>* multipliers = nullptr, bool heading_free = true) {
  const Mission mission = ContinuousScenario2(
      {.heading_free = heading_free, .acceptance_radius_m = radius_m, .hard = std::nullopt});
  Solver<PlanarUav> solver;
  if (multipliers == nullptr) {
    EXPECT_TRUE(SolveMission(mission, Tight(), &solver, result).ok());
  } else {
    // The same problem and constraints as SolveMission's, to read the multipliers.
    const Problem<PlanarUav> problem = BuildProblem(mission).value();
    EndConstraints<PlanarUav> constraints;
    constraints.equal = {PlanarUav::State(0.0, 0.0, heading_free ? 0.0 : 1.0),
                         PlanarUav::State::Ones(), PlanarUav::State::Ones()};
    const WithinRadius<PlanarUav> within(problem.segments[0].target.head<2>(), radius_m);
    constraints.within = {{&within}, {}, {}};
    EXPECT_TRUE(SolveWithEndConstraints(&solver, problem, constraints, Tight(),
                                        AugmentedLagrangianOptions{}, result, multipliers)
                    .ok());
  }
  EXPECT_EQ(result->status, SolveStatus::kConverged)
      << result->message << " r " << radius_m << " its " << result->iterations;
  return result->cost;
}

TEST(AcceptanceRadiusTest, CostFallsWithTheRadiusFromTheHardPositionOnlyCost) {
  Result<PlanarUav> result;
  const double hard_cost = SolvedCost(
      ContinuousScenario2({.heading_free = true, .acceptance_radius_m = 0.0, .hard = std::nullopt}),
      &result);
  EXPECT_LT(std::hypot(result.segments[0].end_defect[0], result.segments[0].end_defect[1]), 1e-6);
  EXPECT_NEAR(RadiusCost(1e-6, &result), hard_cost, 1e-5 * hard_cost);
  double previous = hard_cost;
  for (double radius_m : {0.1, 0.5, 1.0, 2.0, 4.0}) {
    const double cost = RadiusCost(radius_m, &result);
    EXPECT_LE(cost, previous * (1.0 + 1e-9)) << radius_m;
    EXPECT_LT(cost, hard_cost) << radius_m;  // an active radius lets the plan turn less
    previous = cost;
  }
}

// Active: the end lies on the circle with a positive multiplier, which is the cost's sensitivity
// to the radius (dJ/dr = -mu dc/dr = -mu on the circle), checked by central differences.
TEST(AcceptanceRadiusTest, ActiveRadiusPutsTheEndOnTheCircleWithItsMultiplier) {
  const double radius_m = 1.0, h = 1e-3;
  Result<PlanarUav> result;
  EndMultipliers<PlanarUav> multipliers;
  const double cost = RadiusCost(radius_m, &result, &multipliers);
  const double distance_m =
      std::hypot(result.segments[0].end_defect[0], result.segments[0].end_defect[1]);
  EXPECT_NEAR(distance_m, radius_m, 1e-6);
  ASSERT_EQ(multipliers.within[0].size(), 1u);
  const double mu = multipliers.within[0][0];
  EXPECT_GT(mu, 0.0);
  Result<PlanarUav> other;
  const double slope =
      (RadiusCost(radius_m + h, &other) - RadiusCost(radius_m - h, &other)) / (2 * h);
  EXPECT_NEAR(slope, -mu, 1e-3 * mu + 1e-6) << "cost " << cost;
  // A radius the plan keeps inside anyway is inactive: multiplier 0, the end strictly inside.
  // (Its heading fixed: with both free the split between the two segments would be arbitrary.)
  RadiusCost(40.0, &result, &multipliers, /*heading_free=*/false);
  EXPECT_EQ(multipliers.within[0][0], 0.0);
  EXPECT_LT(std::hypot(result.segments[0].end_defect[0], result.segments[0].end_defect[1]), 39.0);
  EXPECT_NEAR(RadToDeg(result.segments[0].end_state[2]), 60.0, 1e-4);
}

// The inequality's and its augmented-Lagrangian term's derivatives against central differences.
TEST(AcceptanceRadiusTest, DerivativesMatchFiniteDifferences) {
  const WithinRadius<PlanarUav> within(Eigen::Vector2d(1.0, -2.0), 1.5);
  const std::vector<const Inequality<PlanarUav>*> inequalities = {&within};
  const std::vector<double> multipliers = {0.7};
  internal::InequalityTerms<PlanarUav> terms;
  terms.inequalities = &inequalities;
  terms.multipliers = &multipliers;
  terms.penalty = 30.0;
  const double h = 1e-6;
  for (const PlanarUav::State& x :
       {PlanarUav::State(3.0, 0.5, 0.3), PlanarUav::State(1.2, -1.9, -2.0)}) {
    PlanarUav::State grad;
    PlanarUav::StateMatrix hess;
    within.Evaluate(x, &grad, &hess);
    PlanarUav::State term_grad = PlanarUav::State::Zero();
    PlanarUav::StateMatrix term_hess = PlanarUav::StateMatrix::Zero();
    terms.Add(x, &term_grad, &term_hess);
    for (int i = 0; i < 3; ++i) {
      PlanarUav::State up = x, down = x;
      up[i] += h;
      down[i] -= h;
      EXPECT_NEAR(
          grad[i],
          (within.Evaluate(up, nullptr, nullptr) - within.Evaluate(down, nullptr, nullptr)) /
              (2 * h),
          1e-6);
      EXPECT_NEAR(term_grad[i],
                  (terms.Add(up, nullptr, nullptr) - terms.Add(down, nullptr, nullptr)) / (2 * h),
                  1e-5);
      PlanarUav::State grad_up, grad_down, tg_up = PlanarUav::State::Zero(),
                                           tg_down = PlanarUav::State::Zero();
      PlanarUav::StateMatrix unused, unused_term = PlanarUav::StateMatrix::Zero();
      within.Evaluate(up, &grad_up, &unused);
      within.Evaluate(down, &grad_down, &unused);
      terms.Add(up, &tg_up, &unused_term);
      terms.Add(down, &tg_down, &unused_term);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(hess(k, i), (grad_up[k] - grad_down[k]) / (2 * h), 1e-5);
        EXPECT_NEAR(term_hess(k, i), (tg_up[k] - tg_down[k]) / (2 * h), 1e-3);
      }
    }
  }
}

}  // namespace
}  // namespace mspddp
