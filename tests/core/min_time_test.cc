// Minimum time: with hard waypoints, a large time weight and a vanishing control weight, each
// leg's duration tends to its Dubins path length / V at the turn-rate limit. The Dubins lengths
// come from OMPL's DubinsStateSpace (an independent implementation) and from the issue's figures.
#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>

#include <cmath>
#include <vector>

#include "core/angles.h"
#include "core/mission.h"

namespace mspddp {
namespace {

// V^2 / a_max at the paper's V = 1 m/s, a_max = 30 deg/s^2.
constexpr double kTurnRadius_m = 1.909859;

double DubinsLength(const Pose2D& from, const Pose2D& to) {
  auto space = std::make_shared<ompl::base::DubinsStateSpace>(kTurnRadius_m);
  ompl::base::ScopedState<ompl::base::DubinsStateSpace> a(space), b(space);
  a->setXY(from.x_m, from.y_m);
  a->setYaw(DegToRad(from.heading_deg));
  b->setXY(to.x_m, to.y_m);
  b->setYaw(DegToRad(to.heading_deg));
  return space->distance(a.get(), b.get());
}

// One hard leg flown as fast as the turn-rate limit allows.
Mission MinimumTimeLeg(const Pose2D& to, bool heading_free) {
  Mission mission;
  mission.start = {0.0, 0.0, 0.0};
  mission.goal = to;
  mission.goal_spec.hard = true;
  mission.goal_spec.heading_free = heading_free;
  mission.shooting = ShootingMode::kContinuous;
  mission.time_weight = 10.0;
  mission.control_weight = 1e-2;
  mission.steps_per_segment = 400;
  return mission;
}

// Near the limit the optimal control is bang-bang, switching inside an Euler step, and an inner
// solve can end at its iteration limit still moving the switch by less than a step (the legs to
// (10, 10) both ways): the answer is the limit's all the same, which the bounds below check.
void ExpectSolvedNearTheLimit(const Result<PlanarUav>& result) {
  EXPECT_TRUE(result.status == SolveStatus::kConverged ||
              result.status == SolveStatus::kMaxIterations)
      << SolveStatusName(result.status) << ": " << result.message;
}

struct Leg {
  Pose2D to;
  double issue_length_m;  // the issue's figure
};

class DubinsLimitTest : public ::testing::TestWithParam<Leg> {};

TEST_P(DubinsLimitTest, DurationTendsToTheDubinsTime) {
  const Leg& leg = GetParam();
  const double length_m = DubinsLength({0.0, 0.0, 0.0}, leg.to);
  EXPECT_NEAR(length_m, leg.issue_length_m, 1e-5);  // OMPL and the issue agree
  const Mission mission = MinimumTimeLeg(leg.to, false);
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
  ExpectSolvedNearTheLimit(result);
  EXPECT_LT(result.segments[0].end_defect.lpNorm<Eigen::Infinity>(), 1e-5);
  const double duration_s = result.segments[0].duration_s;
  const double dt_s = duration_s / mission.steps_per_segment;
  EXPECT_GE(duration_s, length_m / mission.speed_m_s - 3.0 * dt_s);
  EXPECT_LE(duration_s, length_m / mission.speed_m_s * 1.01);
}

INSTANTIATE_TEST_SUITE_P(IssueLegs, DubinsLimitTest,
                         ::testing::Values(Leg{{0.0, 4.0, 180.0}, 6.180281},
                                           Leg{{10.0, 10.0, 90.0}, 14.441187},
                                           Leg{{10.0, 0.0, 180.0}, 16.738798},
                                           Leg{{2.0, 0.0, 180.0}, 13.418651}));

// Golden-section search for the minimum of f on [lo, hi] to `tolerance` (f unimodal there).
template <class F>
double GoldenSectionMin(F f, double lo, double hi, double tolerance, double* argmin) {
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < 200 && b - a > tolerance; ++i) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - ratio * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd, d = a + ratio * (b - a), fd = f(d);
    }
  }
  *argmin = (a + b) / 2.0;
  return f(*argmin);
}

// Heading free at the end: the shortest Dubins path over every end heading (OMPL's lengths,
// minimised over the heading: a grid, then golden-section search around its best).
TEST(DubinsLimitTest, FreeHeadingLegTendsToTheShortestPathOverAllHeadings) {
  const auto length_at = [](double heading_deg) {
    return DubinsLength({0.0, 0.0, 0.0}, {10.0, 10.0, heading_deg});
  };
  double best_deg = 0.0;
  for (double h = -180.0; h < 180.0; h += 1.0) {
    if (length_at(h) < length_at(best_deg)) best_deg = h;
  }
  double argmin_deg = 0.0;
  const double length_m =
      GoldenSectionMin(length_at, best_deg - 1.0, best_deg + 1.0, 1e-7, &argmin_deg);
  EXPECT_NEAR(length_m, 14.303913, 1e-5);  // the issue's figure

  const Mission mission = MinimumTimeLeg({10.0, 10.0, 0.0}, true);
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
  ExpectSolvedNearTheLimit(result);
  EXPECT_LT(std::hypot(result.segments[0].end_defect[0], result.segments[0].end_defect[1]), 1e-5);
  const double duration_s = result.segments[0].duration_s;
  const double dt_s = duration_s / mission.steps_per_segment;
  EXPECT_GE(duration_s, length_m - 3.0 * dt_s);
  EXPECT_LE(duration_s, length_m * 1.01);
  // It arrives with about the heading of the shortest path.
  EXPECT_NEAR(RadToDeg(result.segments[0].end_state[2]), argmin_deg, 2.0);
}

// No hard leg is flown faster than its Dubins time from where it starts (the previous waypoint,
// met exactly), less the Euler discretisation's O(dt), whatever the time weight.
TEST(DubinsLimitTest, NoHardLegIsShorterThanItsDubinsTime) {
  Mission mission = PaperScenario2(true);
  mission.shooting = ShootingMode::kContinuous;  // every target hard by default
  for (double time_weight : {0.0, 0.3, 3.0}) {
    SCOPED_TRACE(time_weight);
    mission.time_weight = time_weight;
    Solver<PlanarUav> solver;
    Result<PlanarUav> result;
    ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
    ASSERT_EQ(result.status, SolveStatus::kConverged) << result.message;
    Pose2D from = mission.start;
    for (size_t j = 0; j < result.segments.size(); ++j) {
      const Pose2D to = j < mission.waypoints.size() ? mission.waypoints[j] : mission.goal;
      const double duration_s = result.segments[j].duration_s;
      const double dt_s = duration_s / mission.steps_per_segment;
      EXPECT_GE(duration_s, DubinsLength(from, to) / mission.speed_m_s - 3.0 * dt_s) << j;
      from = to;
    }
  }
}

}  // namespace
}  // namespace mspddp
