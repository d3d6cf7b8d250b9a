// Wind and altitude against independent truth: a constant-control Euler rollout in wind against
// its closed form (both models, the generic rollout and each model's own); a 3D mission at one
// altitude against the planar mission; zero wind against no wind; and a leg's minimum flight time
// in wind against the virtual-target construction with OMPL's Dubins lengths (an independent
// implementation) and a root search of its own, then against the solver's minimum-time plan.
#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/airplane_mission.h"
#include "core/angles.h"
#include "core/dubins_airplane.h"
#include "core/mission.h"
#include "core/model_hooks.h"
#include "core/planar_uav.h"

namespace mspddp {
namespace {

// ---- (a) Constant-control Euler rollout against its closed form ----

// One constant-control case: N steps of dt from (x0, y0, psi0, z0) at a_y and climb rate w.
struct ConstantControl {
  double speed_m_s, wind_x_m_s, wind_y_m_s;
  double x0_m, y0_m, heading0_rad, z0_m;
  double accel, climb_m_s, dt_s;
  int steps;
  const char* name;
};

// The Euler sums in closed form: psi_k = psi_0 + k a with a = (a_y / V) dt, so
// x_N = x_0 + V dt sum_k cos(psi_k) + N dt w_x with sum_{k<N} cos(psi_0 + k a) =
// sin(N a / 2) / sin(a / 2) cos(psi_0 + (N - 1) a / 2) (N where a = 0), likewise y with sin.
std::vector<double> ClosedForm(const ConstantControl& c) {
  const double a = c.accel / c.speed_m_s * c.dt_s;
  const double n = c.steps;
  const double ratio = a == 0.0 ? n : std::sin(n * a / 2) / std::sin(a / 2);
  const double mid_rad = c.heading0_rad + (n - 1) * a / 2;
  return {c.x0_m + c.speed_m_s * c.dt_s * ratio * std::cos(mid_rad) + n * c.dt_s * c.wind_x_m_s,
          c.y0_m + c.speed_m_s * c.dt_s * ratio * std::sin(mid_rad) + n * c.dt_s * c.wind_y_m_s,
          c.heading0_rad + n * a, c.z0_m + n * c.dt_s * c.climb_m_s};
}

template <class Model>
Model ModelOf(const ConstantControl& c) {
  Model model;
  model.speed_m_s = c.speed_m_s;
  model.wind_x_m_s = c.wind_x_m_s;
  model.wind_y_m_s = c.wind_y_m_s;
  return model;
}

// The end state of `Rollout` (EulerRollout<Model> or Model::Rollout) under the constant control.
template <class Model, class Rollout>
typename Model::State RollOut(const ConstantControl& c) {
  const Model model = ModelOf<Model>(c);
  typename Model::State start;
  typename Model::Control u;
  if constexpr (Model::kStateDim == 4) {
    start << c.x0_m, c.y0_m, c.heading0_rad, c.z0_m;
    u << c.accel, c.climb_m_s;
  } else {
    start << c.x0_m, c.y0_m, c.heading0_rad;
    u << c.accel;
  }
  Rollout rollout(model, start);
  for (int k = 0; k < c.steps; ++k) rollout.Step(u, c.dt_s);
  return rollout.state();
}

// To 1e-12 relative to the end point's coordinates (at least 1 m): the rollout adds N rounded
// terms.
template <class Model, class Rollout>
void ExpectClosedForm(const ConstantControl& c, const char* name) {
  SCOPED_TRACE(name);
  const typename Model::State end = RollOut<Model, Rollout>(c);
  const std::vector<double> truth = ClosedForm(c);
  const double scale = std::max({1.0, std::abs(truth[0]), std::abs(truth[1]), std::abs(truth[3])});
  for (int i = 0; i < Model::kStateDim; ++i) {
    EXPECT_NEAR(end[i], truth[i], 1e-12 * scale) << "component " << i;
  }
}

class ClosedFormTest : public ::testing::TestWithParam<ConstantControl> {};

TEST_P(ClosedFormTest, EulerRolloutInWindMatchesTheClosedForm) {
  const ConstantControl& c = GetParam();
  ExpectClosedForm<PlanarUav, EulerRollout<PlanarUav>>(c, "planar, generic");
  ExpectClosedForm<PlanarUav, PlanarUav::Rollout>(c, "planar, own");
  ExpectClosedForm<DubinsAirplane, EulerRollout<DubinsAirplane>>(c, "airplane, generic");
  ExpectClosedForm<DubinsAirplane, DubinsAirplane::Rollout>(c, "airplane, own");
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ClosedFormTest,
    ::testing::Values(
        // Paper scale in the 0.4 m/s crosswind: scenario 2's step, a left turn, a climb.
        ConstantControl{1.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.3, 0.5, 0.09, 180,
                        "PaperCrosswindLeftClimbing"},
        // A right turn in a quartering wind, sinking, over 2 000 steps.
        ConstantControl{1.0, -0.3, 0.25, 3.0, -2.0, 2.0, 10.0, -0.45, -0.2, 0.05, 2000,
                        "QuarteringWindRightSinking"},
        // Straight (a = 0: the sums are N cos psi_0).
        ConstantControl{1.0, 0.2, -0.1, 1.0, 1.0, -1.0, 5.0, 0.0, 1.0, 0.1, 300, "Straight"},
        // Fixed-wing scale: 15 m/s in a 4 m/s crosswind, a 40 m turn radius (5.625 m/s^2).
        ConstantControl{15.0, 0.0, 4.0, 100.0, -50.0, 0.7, 120.0, 5.625, 3.0, 0.2, 500,
                        "FixedWingCrosswind"},
        // Heading steps of 0.5 rad: the own rollouts' sincos fallback.
        ConstantControl{2.0, 1.5, 0.5, 0.0, 0.0, 3.0, 0.0, 2.0, -1.0, 0.5, 400,
                        "HalfRadianHeadingSteps"}),
    [](const ::testing::TestParamInfo<ConstantControl>& info) { return info.param.name; });

// ---- (b) A 3D mission at one altitude flies the planar mission ----

Mission AtOneAltitude(Mission mission, double z_m) {
  mission.start.z_m = z_m;
  for (Pose2D& waypoint : mission.waypoints) waypoint.z_m = z_m;
  mission.goal.z_m = z_m;
  return mission;
}

class OneAltitudeTest : public ::testing::TestWithParam<std::tuple<ShootingMode, double>> {};

TEST_P(OneAltitudeTest, Scenario2AtOneAltitudeGivesThePlanarAnswer) {
  const auto [shooting, crosswind_m_s] = GetParam();
  Mission planar_mission = PaperScenario2(true);
  planar_mission.shooting = shooting;
  planar_mission.wind = {0.0, crosswind_m_s};
  const Mission airplane_mission = AtOneAltitude(planar_mission, 10.0);
  Solver<PlanarUav> planar_solver;
  Result<PlanarUav> planar;
  ASSERT_TRUE(SolveMission(planar_mission, SolveOptions{}, &planar_solver, &planar).ok());
  Solver<DubinsAirplane> airplane_solver;
  Result<DubinsAirplane> airplane;
  ASSERT_TRUE(
      SolveAirplaneMission(airplane_mission, SolveOptions{}, &airplane_solver, &airplane).ok());
  ASSERT_EQ(planar.status, SolveStatus::kConverged) << planar.message;
  ASSERT_EQ(airplane.status, SolveStatus::kConverged) << airplane.message;
  EXPECT_NEAR(airplane.cost, planar.cost, 1e-9);
  // The durations to 1e-9 in both modes: the airplane's backward pass runs the planar model's
  // own for the horizontal part (core/airplane_backward.h), the same arithmetic. (Through the
  // generic pass the pinned mode's durations came out 2.5e-8 s apart: whether a last ~1e-8 s
  // Newton step, its merit change at rounding level, is taken depends on the last bits.)
  const double duration_tolerance_s = 1e-9;
  ASSERT_EQ(airplane.segments.size(), planar.segments.size());
  for (size_t j = 0; j < planar.segments.size(); ++j) {
    EXPECT_NEAR(airplane.segments[j].duration_s, planar.segments[j].duration_s,
                duration_tolerance_s)
        << j;
    const PlanarUav::State end = DubinsAirplane::Horizontal(airplane.segments[j].end_state);
    EXPECT_LT((end - planar.segments[j].end_state).lpNorm<Eigen::Infinity>(), 1e-9) << j;
    EXPECT_EQ(airplane.segments[j].end_state[3], 10.0) << j;  // never leaves its altitude
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, OneAltitudeTest,
                         ::testing::Combine(::testing::Values(ShootingMode::kPinnedAtWaypoints,
                                                              ShootingMode::kContinuous),
                                            ::testing::Values(0.0, 0.4)),
                         [](const ::testing::TestParamInfo<OneAltitudeTest::ParamType>& info) {
                           const bool continuous =
                               std::get<0>(info.param) == ShootingMode::kContinuous;
                           return std::string(continuous ? "Continuous" : "Pinned") +
                                  (std::get<1>(info.param) > 0.0 ? "Crosswind" : "Calm");
                         });

// ---- (c) Zero wind computes what no wind did ----

TEST(ZeroWindTest, ExplicitZeroWindIsBitIdenticalToTheDefault) {
  for (ShootingMode shooting : {ShootingMode::kPinnedAtWaypoints, ShootingMode::kContinuous}) {
    Mission calm = PaperScenario2(true);
    calm.shooting = shooting;
    Mission zero = calm;
    zero.wind = {0.0, 0.0};
    Solver<PlanarUav> solver;
    Result<PlanarUav> a, b;
    ASSERT_TRUE(SolveMission(calm, SolveOptions{}, &solver, &a).ok());
    ASSERT_TRUE(SolveMission(zero, SolveOptions{}, &solver, &b).ok());
    ASSERT_EQ(a.status, SolveStatus::kConverged) << a.message;
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.cost, b.cost);
    ASSERT_EQ(a.segments.size(), b.segments.size());
    for (size_t j = 0; j < a.segments.size(); ++j) {
      EXPECT_EQ(a.segments[j].duration_s, b.segments[j].duration_s) << j;
    }
    EXPECT_EQ(a.states, b.states);
  }
}

// ---- (d) A leg's minimum flight time in wind: the virtual-target construction ----

double OmplLength(const PlanarUav::State& from, const PlanarUav::State& to, double radius_m) {
  auto space = std::make_shared<ompl::base::DubinsStateSpace>(radius_m);
  ompl::base::ScopedState<ompl::base::DubinsStateSpace> a(space), b(space);
  a->setXY(from[0], from[1]);
  a->setYaw(from[2]);
  b->setXY(to[0], to[1]);
  b->setYaw(to[2]);
  return space->distance(a.get(), b.get());
}

// The least T with L(air target at T) <= V T, L by OMPL: g(T) = L - V T falls at >= V - |w|
// between the jumps of L, so its first non-positive value is found by a fine scan from 0 (a grid
// not the planner's, of 20 000 points up to a looser bound) and then bisection.
double IndependentFlightTime(const PlanarUav& model, const PlanarUav::State& from,
                             const PlanarUav::State& to, double max_accel) {
  const double v = model.speed_m_s, radius_m = v * v / max_accel;
  const double wind_m_s = std::hypot(model.wind_x_m_s, model.wind_y_m_s);
  const auto reached = [&](double t_s) {
    const PlanarUav::State air(to[0] - model.wind_x_m_s * t_s, to[1] - model.wind_y_m_s * t_s,
                               to[2]);
    return OmplLength(from, air, radius_m) <= v * t_s;
  };
  const double upper_s =
      2.0 * ((to.head<2>() - from.head<2>()).norm() + 5.0 * std::numbers::pi * radius_m) /
      (v - wind_m_s);
  constexpr int kScan = 20000;
  double lo_s = 0.0, hi_s = std::numeric_limits<double>::quiet_NaN();
  for (int i = 1; i <= kScan; ++i) {
    const double t_s = upper_s * i / kScan;
    if (reached(t_s)) {
      hi_s = t_s;
      break;
    }
    lo_s = t_s;
  }
  if (std::isnan(hi_s)) return hi_s;
  for (int i = 0; i < 200 && hi_s - lo_s > 1e-14 * hi_s; ++i) {
    const double mid_s = 0.5 * (lo_s + hi_s);
    (reached(mid_s) ? hi_s : lo_s) = mid_s;
  }
  return hi_s;
}

TEST(FlightTimeTest, AgreesWithTheVirtualTargetConstructionOnOmplLengths) {
  std::mt19937 rng(16122026);
  std::uniform_real_distribution<double> position(-15.0, 15.0), heading(-M_PI, M_PI),
      fraction(0.0, 0.9), speed(0.5, 20.0), radius(0.5, 5.0);
  int checked = 0, jumps = 0;
  for (int i = 0; i < 40; ++i) {
    SCOPED_TRACE(i);
    PlanarUav model;
    model.speed_m_s = i % 2 == 0 ? 1.0 : speed(rng);
    const double wind_m_s = fraction(rng) * model.speed_m_s, wind_rad = heading(rng);
    model.wind_x_m_s = wind_m_s * std::cos(wind_rad);
    model.wind_y_m_s = wind_m_s * std::sin(wind_rad);
    const double radius_m = (i % 2 == 0 ? 1.909859 : radius(rng)) * (i % 4 == 1 ? 10.0 : 1.0);
    const double max_accel = model.speed_m_s * model.speed_m_s / radius_m;
    const double scale = i % 4 == 1 ? 30.0 : 1.0;  // fixed-wing legs of ~500 m
    const PlanarUav::State from(scale * position(rng), scale * position(rng), heading(rng));
    const PlanarUav::State to(scale * position(rng), scale * position(rng), heading(rng));
    const double planner_s = PlanarUav::ShortestPathGuess::FlightTime(model, from, to, max_accel);
    const double truth_s = IndependentFlightTime(model, from, to, max_accel);
    ASSERT_TRUE(std::isfinite(truth_s));
    EXPECT_NEAR(planner_s, truth_s, 1e-6 * truth_s)
        << "wind " << model.wind_x_m_s << ", " << model.wind_y_m_s << " V " << model.speed_m_s
        << " r " << radius_m;
    // The least such T: reached at T, not just before. Where L is continuous there L = V T; L
    // also jumps (targets within 4 r of the start, where a turn's wrap flips: seed 16122026's leg
    // 38 jumps from 17.33 m to 5.96 m at T = 16.09 s), and then L < V T and the leg is flown on
    // a path longer than the shortest (a detour on its straight).
    const auto length_at = [&](double t_s) {
      return OmplLength(from, model.AirTarget(to, t_s), radius_m);
    };
    const double before_s = planner_s * (1.0 - 1e-6);
    EXPECT_LE(length_at(planner_s), model.speed_m_s * planner_s * (1.0 + 1e-12));
    EXPECT_GT(length_at(before_s), model.speed_m_s * before_s);
    jumps += length_at(planner_s) < model.speed_m_s * planner_s * (1.0 - 1e-6);
    ++checked;
  }
  EXPECT_EQ(checked, 40);
  EXPECT_LT(jumps, checked / 4) << "most legs end where L is continuous";
}

// In still air the least time is the shortest path's length over the airspeed (OMPL's Dubins
// length), which the scan and bisection found before the closed form replaced them.
TEST(FlightTimeTest, InStillAirItIsTheDubinsLengthOverTheAirspeed) {
  std::mt19937 rng(24122026);
  std::uniform_real_distribution<double> position(-500.0, 500.0), heading(-M_PI, M_PI),
      speed(0.5, 20.0), radius(0.5, 80.0);
  for (int i = 0; i < 40; ++i) {
    SCOPED_TRACE(i);
    PlanarUav model;
    model.speed_m_s = speed(rng);
    const double radius_m = radius(rng);
    const double max_accel = model.speed_m_s * model.speed_m_s / radius_m;
    const PlanarUav::State from(position(rng), position(rng), heading(rng));
    const PlanarUav::State to(position(rng), position(rng), heading(rng));
    const double planner_s = PlanarUav::ShortestPathGuess::FlightTime(model, from, to, max_accel);
    const double ompl_s = OmplLength(from, to, radius_m) / model.speed_m_s;
    EXPECT_NEAR(planner_s, ompl_s, 1e-9 * ompl_s);
    // And the search with wind, as it was, with a wind too slight to move the answer far.
    PlanarUav breeze = model;
    breeze.wind_x_m_s = 1e-9 * model.speed_m_s;
    EXPECT_NEAR(PlanarUav::ShortestPathGuess::FlightTime(breeze, from, to, max_accel), ompl_s,
                1e-6 * ompl_s);
  }
}

TEST(FlightTimeTest, NoTimeWhereTheWindIsNotBelowTheAirspeed) {
  PlanarUav model;
  model.wind_y_m_s = 1.0;  // = V
  EXPECT_TRUE(std::isnan(PlanarUav::ShortestPathGuess::FlightTime(
      model, PlanarUav::State(0, 0, 0), PlanarUav::State(10, 0, 0), 1.0)));
}

// One hard leg flown as fast as the turn limit allows (tests/core/min_time_test.cc's calm
// mission), in wind.
Mission MinimumTimeLeg(const Pose2D& to, Wind wind) {
  Mission mission;
  mission.start = {0.0, 0.0, 0.0};
  mission.goal = to;
  mission.goal_spec.hard = true;
  mission.shooting = ShootingMode::kContinuous;
  mission.time_weight = 10.0;
  mission.control_weight = 1e-2;
  mission.steps_per_segment = 400;
  mission.wind = wind;
  return mission;
}

struct WindLeg {
  const char* name;
  Pose2D to;
  Wind wind;
  double speed_m_s = 1.0;
  double max_lateral_accel_deg_s2 = 30.0;
};

class WindLimitTest : public ::testing::TestWithParam<WindLeg> {};

// The calm test's bounds (tests/core/min_time_test.cc): near the limit the control is bang-bang
// and switches inside an Euler step, so the discretised plan may beat the continuous time by a
// few steps' O(dt); the control weight keeps it from the limit by well under 1 %.
TEST_P(WindLimitTest, DurationTendsToTheFlightTimeInWind) {
  const WindLeg& leg = GetParam();
  Mission mission = MinimumTimeLeg(leg.to, leg.wind);
  mission.speed_m_s = leg.speed_m_s;
  mission.max_lateral_accel_deg_s2 = leg.max_lateral_accel_deg_s2;
  mission.leg_duration_bounds = leg.speed_m_s > 1.0;  // the paper's 5-38 s suit 1 m/s only
  PlanarUav model;
  model.speed_m_s = leg.speed_m_s;
  model.wind_x_m_s = leg.wind.east_m_s;
  model.wind_y_m_s = leg.wind.north_m_s;
  const PlanarUav::State to(leg.to.x_m, leg.to.y_m, WrapAngle(DegToRad(leg.to.heading_deg)));
  const double flight_s = PlanarUav::ShortestPathGuess::FlightTime(
      model, PlanarUav::State::Zero(), to, DegToRad(leg.max_lateral_accel_deg_s2));
  ASSERT_TRUE(std::isfinite(flight_s));
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions{}, &solver, &result).ok());
  EXPECT_TRUE(result.status == SolveStatus::kConverged ||
              result.status == SolveStatus::kMaxIterations)
      << SolveStatusName(result.status) << ": " << result.message;
  const double scale_m = std::max(1.0, to.head<2>().norm());
  EXPECT_LT(result.segments[0].end_defect.head<2>().lpNorm<Eigen::Infinity>(), 1e-5 * scale_m);
  EXPECT_LT(std::abs(result.segments[0].end_defect[2]), 1e-5);
  const double duration_s = result.segments[0].duration_s;
  const double dt_s = duration_s / mission.steps_per_segment;
  EXPECT_GE(duration_s, flight_s - 3.0 * dt_s) << "flight time " << flight_s;
  EXPECT_LE(duration_s, flight_s * 1.01) << "flight time " << flight_s;
}

// 30 deg/s^2 at 1 m/s: the paper's 1.91 m radius; 322.3 deg/s^2 at 15 m/s: 40 m.
constexpr double kFixedWingAccel_deg_s2 = 322.2817;

INSTANTIATE_TEST_SUITE_P(
    Legs, WindLimitTest,
    ::testing::Values(
        // min_time_test's issue legs in the 0.4 m/s crosswind, and in a headwind and a tailwind.
        WindLeg{"PaperLegUTurnCrosswind", {0.0, 4.0, 180.0}, {0.0, 0.4}},
        WindLeg{"PaperLegQuarterTurnCrosswind", {10.0, 10.0, 90.0}, {0.0, 0.4}},
        WindLeg{"PaperLegFarUTurnCrosswind", {10.0, 0.0, 180.0}, {0.0, 0.4}},
        WindLeg{"PaperLegNearUTurnCrosswind", {2.0, 0.0, 180.0}, {0.0, 0.4}},
        WindLeg{"PaperLegQuarterTurnHeadwind", {10.0, 10.0, 90.0}, {-0.4, 0.0}},
        WindLeg{"PaperLegQuarterTurnTailwind", {10.0, 10.0, 90.0}, {0.4, 0.0}},
        // A fixed-wing's 500 m legs in a 4 m/s crosswind.
        WindLeg{"FixedWingStraightCrosswind",
                {500.0, 0.0, 0.0},
                {0.0, 4.0},
                15.0,
                kFixedWingAccel_deg_s2},
        WindLeg{"FixedWingDiagonalCrosswind",
                {400.0, 300.0, 90.0},
                {0.0, 4.0},
                15.0,
                kFixedWingAccel_deg_s2},
        WindLeg{"FixedWingNorthUTurnCrosswind",
                {0.0, 500.0, 180.0},
                {0.0, 4.0},
                15.0,
                kFixedWingAccel_deg_s2}),
    [](const ::testing::TestParamInfo<WindLeg>& info) { return info.param.name; });

}  // namespace
}  // namespace mspddp
