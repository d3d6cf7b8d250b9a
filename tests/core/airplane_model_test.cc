// The Dubins airplane's (core/dubins_airplane.h) and the planar UAV's analytic derivatives in wind
// against central differences of their Derivative (and of their Jacobians for the Hessian
// contraction) at random states and controls; Difference wrapping the heading alone; and the
// airplane's fast hooks (LinearStep, Rollout) against the generic ones they replace
// (core/model_hooks.h), alone and in whole solves. tests/core/model_test.cc checks the planar
// model in still air.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "core/airplane_mission.h"
#include "core/angles.h"
#include "core/dubins_airplane.h"
#include "core/mission.h"
#include "core/model_hooks.h"
#include "core/planar_uav.h"
#include "core/solver_impl.h"

namespace mspddp {
namespace {

constexpr double kStep = 1e-6;

double MaxDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>();
}

// A model at a random airspeed in a random wind below it.
template <class Model>
Model RandomModel(std::mt19937* rng) {
  std::uniform_real_distribution<double> speed(0.5, 25.0), fraction(0.05, 0.95),
      direction(-std::numbers::pi, std::numbers::pi);
  Model model;
  model.speed_m_s = speed(*rng);
  const double wind_m_s = fraction(*rng) * model.speed_m_s, wind_rad = direction(*rng);
  model.wind_x_m_s = wind_m_s * std::cos(wind_rad);
  model.wind_y_m_s = wind_m_s * std::sin(wind_rad);
  return model;
}

// A random state (headings beyond +-pi too: nothing may assume them wrapped) and control (a_y up
// to a 1 rad/s turn, climb rates up to 5 m/s).
template <class Model>
std::pair<typename Model::State, typename Model::Control> RandomPoint(const Model& model,
                                                                      std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  typename Model::State x;
  for (int i = 0; i < Model::kStateDim; ++i) x[i] = 100.0 * unit(*rng);
  x[2] = 2.0 * std::numbers::pi * unit(*rng);
  typename Model::Control u;
  u[0] = model.speed_m_s * unit(*rng);
  for (int i = 1; i < Model::kControlDim; ++i) u[i] = 5.0 * unit(*rng);
  return {x, u};
}

// Central differences carry rounding of ~eps |F| / h: F's entries are up to ~V + |w| < 2 V.
template <class Model>
double Tolerance(const Model& model) {
  return 1e-8 * (1.0 + 2.0 * model.speed_m_s);
}

template <class Model>
void ExpectJacobiansMatchFiniteDifferences(const Model& model, const typename Model::State& x,
                                           const typename Model::Control& u) {
  using State = typename Model::State;
  using Control = typename Model::Control;
  typename Model::StateMatrix f_x;
  typename Model::InputMatrix f_u;
  model.Jacobians(x, u, model.Derivative(x, u), &f_x, &f_u);
  for (int i = 0; i < Model::kStateDim; ++i) {
    const State dx = State::Unit(i) * kStep;
    const State column = (model.Derivative(x + dx, u) - model.Derivative(x - dx, u)) / (2 * kStep);
    EXPECT_LT(MaxDifference(column, f_x.col(i)), Tolerance(model)) << "F_x column " << i;
  }
  for (int i = 0; i < Model::kControlDim; ++i) {
    const Control du = Control::Unit(i) * kStep;
    const State column = (model.Derivative(x, u + du) - model.Derivative(x, u - du)) / (2 * kStep);
    EXPECT_LT(MaxDifference(column, f_u.col(i)), Tolerance(model)) << "F_u column " << i;
  }
}

// H = d/d(x, u) of (F_x^T lambda, F_u^T lambda), by central differences of the Jacobians.
template <class Model>
void ExpectHessianContractionMatchesFiniteDifferences(const Model& model,
                                                      const typename Model::State& x,
                                                      const typename Model::Control& u,
                                                      const typename Model::State& lambda) {
  using State = typename Model::State;
  using Control = typename Model::Control;
  typename Model::StateMatrix h_xx = Model::StateMatrix::Zero();
  typename Model::InputMatrix h_xu = Model::InputMatrix::Zero();
  typename Model::ControlMatrix h_uu = Model::ControlMatrix::Zero();
  model.AddHessianContraction(x, u, model.Derivative(x, u), lambda, &h_xx, &h_xu, &h_uu);
  const auto gradient = [&](const State& xs, const Control& us) {
    typename Model::StateMatrix f_x;
    typename Model::InputMatrix f_u;
    model.Jacobians(xs, us, model.Derivative(xs, us), &f_x, &f_u);
    return std::pair<State, Control>(f_x.transpose() * lambda, f_u.transpose() * lambda);
  };
  const double tolerance = Tolerance(model) * (1.0 + lambda.template lpNorm<Eigen::Infinity>());
  for (int i = 0; i < Model::kStateDim; ++i) {
    const State dx = State::Unit(i) * kStep;
    const auto plus = gradient(x + dx, u), minus = gradient(x - dx, u);
    EXPECT_LT(MaxDifference((plus.first - minus.first) / (2 * kStep), h_xx.col(i)), tolerance)
        << "H_xx column " << i;
    EXPECT_LT(MaxDifference((plus.second - minus.second) / (2 * kStep), h_xu.row(i).transpose()),
              tolerance)
        << "H_xu row " << i;
  }
  for (int i = 0; i < Model::kControlDim; ++i) {
    const Control du = Control::Unit(i) * kStep;
    const auto plus = gradient(x, u + du), minus = gradient(x, u - du);
    EXPECT_LT(MaxDifference((plus.first - minus.first) / (2 * kStep), h_xu.col(i)), tolerance)
        << "H_ux column " << i;
    EXPECT_LT(MaxDifference((plus.second - minus.second) / (2 * kStep), h_uu.col(i)), tolerance)
        << "H_uu column " << i;
  }
}

template <class Model>
class InWindTest : public ::testing::Test {};
using Models = ::testing::Types<DubinsAirplane, PlanarUav>;
TYPED_TEST_SUITE(InWindTest, Models);

TYPED_TEST(InWindTest, JacobiansMatchFiniteDifferencesOfTheDerivative) {
  std::mt19937 rng(20261216);
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE(trial);
    const TypeParam model = RandomModel<TypeParam>(&rng);
    ASSERT_GT(std::hypot(model.wind_x_m_s, model.wind_y_m_s), 0.0);
    const auto point = RandomPoint(model, &rng);
    ExpectJacobiansMatchFiniteDifferences(model, point.first, point.second);
  }
}

TYPED_TEST(InWindTest, HessianContractionMatchesFiniteDifferencesOfTheJacobians) {
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE(trial);
    const TypeParam model = RandomModel<TypeParam>(&rng);
    const auto point = RandomPoint(model, &rng);
    typename TypeParam::State lambda;
    for (int i = 0; i < TypeParam::kStateDim; ++i) lambda[i] = 3.0 * unit(rng);
    ExpectHessianContractionMatchesFiniteDifferences(model, point.first, point.second, lambda);
  }
}

// Only the heading wraps: position (and altitude) differences of several 2 pi stay as they are.
TYPED_TEST(InWindTest, DifferenceWrapsTheHeadingOnly) {
  using State = typename TypeParam::State;
  const TypeParam model;
  State a = State::Constant(40.0), b = State::Constant(-3.0);
  a[2] = DegToRad(350.0);
  b[2] = DegToRad(-10.0);
  State expected = State::Constant(43.0);
  expected[2] = 0.0;
  EXPECT_LT(MaxDifference(model.Difference(a, b), expected), 1e-12);
  a[2] = DegToRad(5.0);
  b[2] = DegToRad(355.0 + 720.0);
  expected[2] = DegToRad(10.0);
  EXPECT_LT(MaxDifference(model.Difference(a, b), expected), 1e-12);
  // A difference of exactly 2 pi in a non-heading component is kept.
  a = State::Zero();
  b = State::Zero();
  for (int i = 0; i < TypeParam::kStateDim; ++i) {
    if (i != 2) a[i] = 2.0 * std::numbers::pi;
  }
  EXPECT_EQ(model.Difference(a, b), a);
}

static_assert(std::is_same_v<LinearStepOf<DubinsAirplane>::type, DubinsAirplane::LinearStep>);
static_assert(std::is_same_v<RolloutOf<DubinsAirplane>::type, DubinsAirplane::Rollout>);

// The sparse step's products against the dense ones (I + F_x dt, F_u dt from the Jacobians) at
// random steps, on a symmetric S both whole and as the block of a larger matrix (as the backward
// pass passes it).
TEST(AirplaneLinearStepTest, SparseProductsMatchTheDenseOnesAtRandomSteps) {
  using Model = DubinsAirplane;
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> dt(1e-4, 0.5);
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE(trial);
    const Model model = RandomModel<Model>(&rng);
    const auto [x, u] = RandomPoint(model, &rng);
    const Model::State xdot = model.Derivative(x, u);
    const double dt_s = dt(rng);
    Model::LinearStep sparse(model, dt_s);
    DenseLinearStep<Model> dense(model, dt_s);
    sparse.Linearize(x, u, xdot);
    dense.Linearize(x, u, xdot);
    const Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
    const Eigen::Matrix<double, 6, 6> padded = a + a.transpose();
    const Model::StateMatrix s = padded.topLeftCorner<4, 4>();
    const Model::State v = Model::State::Random() * 10.0;
    const Model::InputMatrix columns = Model::InputMatrix::Random() * 10.0;
    // Entries reach ~|S| V dt ~ 25: 1e-12 is a few hundred roundings at most.
    const double tolerance = 1e-12;
    EXPECT_LT(MaxDifference(sparse.PhiTransposeTimes(v), dense.PhiTransposeTimes(v)), tolerance);
    EXPECT_LT(MaxDifference(sparse.PhiTransposeTimes(columns), dense.PhiTransposeTimes(columns)),
              tolerance);
    EXPECT_LT(MaxDifference(sparse.BetaTransposeTimes(v), dense.BetaTransposeTimes(v)), tolerance);
    EXPECT_LT(MaxDifference(sparse.BetaTransposeTimes(columns), dense.BetaTransposeTimes(columns)),
              tolerance);
    EXPECT_LT(MaxDifference(sparse.FxTransposeTimes(v), dense.FxTransposeTimes(v)), tolerance);
    EXPECT_LT(MaxDifference(sparse.FuTransposeTimes(v), dense.FuTransposeTimes(v)), tolerance);
    EXPECT_LT(MaxDifference(sparse.TimesBeta(s), dense.TimesBeta(s)), tolerance);
    EXPECT_LT(MaxDifference(sparse.TimesBeta(padded.topLeftCorner<4, 4>()), dense.TimesBeta(s)),
              tolerance);
    const Model::StateMatrix congruence = sparse.Congruence(s);
    EXPECT_LT(MaxDifference(congruence, dense.Congruence(s)), tolerance);
    EXPECT_EQ(sparse.Congruence(padded.topLeftCorner<4, 4>()), congruence);
    EXPECT_EQ(congruence, congruence.transpose()) << "must stay exactly symmetric";
  }
}

// The airplane's rollout against plain Euler, step by step, over random controls and steps: small
// ones (the planar rollout's rotated heading) and large ones (its sincos fallback).
TEST(AirplaneRolloutTest, FollowsPlainEulerOverRandomSteps) {
  using Model = DubinsAirplane;
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), log_dt(std::log(1e-3), std::log(0.5));
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    const Model model = RandomModel<Model>(&rng);
    const Model::State start = RandomPoint(model, &rng).first;
    Model::Rollout fast(model, start);
    EulerRollout<Model> plain(model, start);
    ASSERT_EQ(fast.state(), plain.state());
    for (int k = 0; k < 2000; ++k) {
      const Model::Control u(model.speed_m_s * unit(rng), 5.0 * unit(rng));
      const double dt_s = std::exp(log_dt(rng));
      const Model::State xdot_fast = fast.Step(u, dt_s);
      const Model::State xdot_plain = plain.Step(u, dt_s);
      // Relative to the state's size: positions reach a few km, where 1e-12 m is below a rounding.
      const double scale = std::max(1.0, plain.state().lpNorm<Eigen::Infinity>());
      ASSERT_LT(MaxDifference(xdot_fast, xdot_plain), 1e-12 * (1.0 + model.speed_m_s)) << k;
      ASSERT_LT(MaxDifference(fast.state(), plain.state()), 1e-12 * scale) << k;
    }
  }
}

// The airplane with only the basic model functions (and its first iterate): the solver falls back
// to DenseLinearStep and EulerRollout.
struct PlainAirplane {
  static constexpr int kStateDim = DubinsAirplane::kStateDim;
  static constexpr int kControlDim = DubinsAirplane::kControlDim;
  using State = DubinsAirplane::State;
  using Control = DubinsAirplane::Control;
  using StateMatrix = DubinsAirplane::StateMatrix;
  using InputMatrix = DubinsAirplane::InputMatrix;
  using ControlMatrix = DubinsAirplane::ControlMatrix;
  DubinsAirplane airplane;

  State Derivative(const State& x, const Control& u) const { return airplane.Derivative(x, u); }
  void Jacobians(const State& x, const Control& u, const State& xdot, StateMatrix* f_x,
                 InputMatrix* f_u) const {
    airplane.Jacobians(x, u, xdot, f_x, f_u);
  }
  void AddHessianContraction(const State& x, const Control& u, const State& xdot,
                             const State& lambda, StateMatrix* h_xx, InputMatrix* h_xu,
                             ControlMatrix* h_uu) const {
    airplane.AddHessianContraction(x, u, xdot, lambda, h_xx, h_xu, h_uu);
  }
  Control SteadyTurnControl(const State& from, const State& to, double duration_s,
                            int loops) const {
    return airplane.SteadyTurnControl(from, to, duration_s, loops);
  }
  State Difference(const State& a, const State& b) const { return airplane.Difference(a, b); }
  struct PathGuess : DubinsAirplane::PathGuess {
    PathGuess(const PlainAirplane& model, const State& from, const State& to, double duration_s,
              int loops)
        : DubinsAirplane::PathGuess(model.airplane, from, to, duration_s, loops) {}
  };
};

static_assert(std::is_same_v<LinearStepOf<PlainAirplane>::type, DenseLinearStep<PlainAirplane>>);
static_assert(std::is_same_v<RolloutOf<PlainAirplane>::type, EulerRollout<PlainAirplane>>);

Problem<PlainAirplane> WithoutHooks(const Problem<DubinsAirplane>& problem) {
  Problem<PlainAirplane> plain;
  plain.model.airplane = problem.model;
  plain.start = problem.start;
  for (const Segment<DubinsAirplane>& segment : problem.segments) {
    Segment<PlainAirplane> copy;
    copy.steps = segment.steps;
    copy.target = segment.target;
    copy.endpoint_weight = segment.endpoint_weight;
    copy.endpoint_multiplier = segment.endpoint_multiplier;
    copy.initial_duration_s = segment.initial_duration_s;
    copy.min_duration_s = segment.min_duration_s;
    copy.max_duration_s = segment.max_duration_s;
    copy.duration_free = segment.duration_free;
    plain.segments.push_back(copy);
  }
  plain.control_weight = problem.control_weight;
  plain.state_weight = problem.state_weight;
  plain.time_weight = problem.time_weight;
  plain.control_min = problem.control_min;
  plain.control_max = problem.control_max;
  plain.shooting = problem.shooting;
  plain.initial_guess = problem.initial_guess;
  plain.initial_controls = problem.initial_controls;
  plain.initial_starts = problem.initial_starts;
  return plain;
}

// Scenario 2 with altitudes (climbs of 20 m at up to 2 m/s), calm and in the 0.4 m/s crosswind,
// in both shooting modes, solved through the airplane's hooks and through the generic code: alike
// to the solver's accuracy (as tests/core/model_hooks_test.cc's planar solves, for the same
// reason: the arithmetic differs in its last bits).
class AirplaneHooksSolveTest : public ::testing::TestWithParam<std::tuple<ShootingMode, double>> {};

TEST_P(AirplaneHooksSolveTest, Scenario2WithAltitudesSolvesAlikeWithAndWithoutTheHooks) {
  Mission mission = PaperScenario2(true);
  mission.shooting = std::get<0>(GetParam());
  mission.wind = {0.0, std::get<1>(GetParam())};
  mission.start.z_m = 0.0;
  mission.waypoints[0].z_m = 20.0;
  mission.waypoints[1].z_m = 40.0;
  mission.goal.z_m = 30.0;
  mission.max_climb_rate_m_s = 2.0;
  mission.max_sink_rate_m_s = 2.0;
  const Problem<DubinsAirplane> problem = BuildAirplaneProblem(mission).value();
  const Result<DubinsAirplane> fast =
      Solver<DubinsAirplane>().Solve(problem, SolveOptions()).value();
  const Result<PlainAirplane> plain =
      Solver<PlainAirplane>().Solve(WithoutHooks(problem), SolveOptions()).value();
  ASSERT_EQ(fast.status, SolveStatus::kConverged) << fast.message;
  ASSERT_EQ(plain.status, SolveStatus::kConverged) << plain.message;
  EXPECT_EQ(fast.iterations, plain.iterations);
  EXPECT_NEAR(fast.cost, plain.cost, 1e-12 * plain.cost);
  ASSERT_EQ(fast.segments.size(), plain.segments.size());
  for (size_t j = 0; j < plain.segments.size(); ++j) {
    EXPECT_NEAR(fast.segments[j].duration_s, plain.segments[j].duration_s, 1e-7) << j;
    EXPECT_LT(MaxDifference(fast.segments[j].end_defect, plain.segments[j].end_defect), 1e-7) << j;
  }
}

// Not the continuous mode in the crosswind: solved alone (penalised ends, no augmented Lagrangian)
// it ends at the iteration limit with and without the hooks alike (399 iterations over two
// attempts, 2026-12-16), and a comparison at an arbitrary stopping point is no check.
INSTANTIATE_TEST_SUITE_P(
    Modes, AirplaneHooksSolveTest,
    ::testing::Values(std::make_tuple(ShootingMode::kPinnedAtWaypoints, 0.0),
                      std::make_tuple(ShootingMode::kPinnedAtWaypoints, 0.4),
                      std::make_tuple(ShootingMode::kContinuous, 0.0)),
    [](const ::testing::TestParamInfo<AirplaneHooksSolveTest::ParamType>& info) {
      const bool continuous = std::get<0>(info.param) == ShootingMode::kContinuous;
      return std::string(continuous ? "Continuous" : "Pinned") +
             (std::get<1>(info.param) > 0.0 ? "Crosswind" : "Calm");
    });

}  // namespace
}  // namespace mspddp
