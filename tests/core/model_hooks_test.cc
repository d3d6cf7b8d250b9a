// The planar UAV's fast hooks (core/model_hooks.h) against the generic defaults they replace: the
// sparse linearised step against the dense one, the rotating-heading rollout against plain Euler,
// and a whole solve through the hooks against one through the defaults.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/mission.h"
#include "core/solver_impl.h"

namespace mspddp {
namespace {

using State = PlanarUav::State;
using Control = PlanarUav::Control;
using StateMatrix = PlanarUav::StateMatrix;

// The planar UAV with only the basic model functions: the solver falls back to the defaults.
struct PlainPlanarUav {
  static constexpr int kStateDim = PlanarUav::kStateDim;
  static constexpr int kControlDim = PlanarUav::kControlDim;
  using State = PlanarUav::State;
  using Control = PlanarUav::Control;
  using StateMatrix = PlanarUav::StateMatrix;
  using InputMatrix = PlanarUav::InputMatrix;
  using ControlMatrix = PlanarUav::ControlMatrix;
  PlanarUav uav;

  State Derivative(const State& x, const Control& u) const { return uav.Derivative(x, u); }
  void Jacobians(const State& x, const Control& u, const State& xdot, StateMatrix* f_x,
                 InputMatrix* f_u) const {
    uav.Jacobians(x, u, xdot, f_x, f_u);
  }
  void AddHessianContraction(const State& x, const Control& u, const State& xdot,
                             const State& lambda, StateMatrix* h_xx, InputMatrix* h_xu,
                             ControlMatrix* h_uu) const {
    uav.AddHessianContraction(x, u, xdot, lambda, h_xx, h_xu, h_uu);
  }
  Control SteadyTurnControl(const State& from, const State& to, double duration_s,
                            int loops) const {
    return uav.SteadyTurnControl(from, to, duration_s, loops);
  }
  State Difference(const State& a, const State& b) const { return uav.Difference(a, b); }
  // The same first iterate as PlanarUav's: this test is about the other hooks.
  struct PathGuess : PlanarUav::PathGuess {
    PathGuess(const PlainPlanarUav& model, const State& from, const State& to, double duration_s,
              int loops)
        : PlanarUav::PathGuess(model.uav, from, to, duration_s, loops) {}
  };
};

static_assert(std::is_same_v<LinearStepOf<PlanarUav>::type, PlanarUav::LinearStep>);
static_assert(std::is_same_v<RolloutOf<PlanarUav>::type, PlanarUav::Rollout>);
static_assert(std::is_same_v<LinearStepOf<PlainPlanarUav>::type, DenseLinearStep<PlainPlanarUav>>);
static_assert(std::is_same_v<RolloutOf<PlainPlanarUav>::type, EulerRollout<PlainPlanarUav>>);
static_assert(std::is_same_v<PathGuessOf<PlanarUav>::type, PlanarUav::PathGuess>);

double MaxDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>();
}

class LinearStepTest : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(LinearStepTest, SparseProductsMatchTheDenseOnes) {
  const auto [speed_m_s, heading_rad, accel] = GetParam();
  PlanarUav model;
  model.speed_m_s = speed_m_s;
  const State x(3.0, -2.0, heading_rad);
  const Control u(accel);
  const State xdot = model.Derivative(x, u);
  const double dt_s = 0.37;
  PlanarUav::LinearStep sparse(model, dt_s);
  DenseLinearStep<PlanarUav> dense(model, dt_s);
  sparse.Linearize(x, u, xdot);
  dense.Linearize(x, u, xdot);

  const StateMatrix a = (StateMatrix() << 2.0, -0.3, 0.7, 0.1, 1.5, -0.4, 0.9, 0.2, 3.1).finished();
  const StateMatrix s = a + a.transpose();  // symmetric, as the value function's
  const State v(0.4, -1.7, 2.3);
  const PlanarUav::InputMatrix column(-0.6, 0.8, 1.9);
  EXPECT_LT(MaxDifference(sparse.PhiTransposeTimes(v), dense.PhiTransposeTimes(v)), 1e-14);
  EXPECT_LT(MaxDifference(sparse.PhiTransposeTimes(column), dense.PhiTransposeTimes(column)),
            1e-14);
  EXPECT_LT(MaxDifference(sparse.BetaTransposeTimes(v), dense.BetaTransposeTimes(v)), 1e-14);
  EXPECT_LT(MaxDifference(sparse.FxTransposeTimes(v), dense.FxTransposeTimes(v)), 1e-14);
  EXPECT_LT(MaxDifference(sparse.FuTransposeTimes(v), dense.FuTransposeTimes(v)), 1e-14);
  EXPECT_LT(MaxDifference(sparse.TimesBeta(s), dense.TimesBeta(s)), 1e-14);
  const StateMatrix congruence = sparse.Congruence(s);
  EXPECT_LT(MaxDifference(congruence, dense.Congruence(s)), 1e-13);
  EXPECT_EQ(congruence, congruence.transpose()) << "must stay exactly symmetric";
}

INSTANTIATE_TEST_SUITE_P(States, LinearStepTest,
                         ::testing::Values(std::make_tuple(1.0, 0.0, 0.0),
                                           std::make_tuple(1.0, 1.1, 0.3),
                                           std::make_tuple(2.5, -2.7, -0.5),
                                           std::make_tuple(0.4, 3.1, 0.2)));

// Both rollouts over `steps` steps of a control that sweeps back and forth; the largest
// difference in any state or derivative.
double RolloutDifference(double speed_m_s, double dt_s, double max_accel, int steps) {
  PlanarUav model;
  model.speed_m_s = speed_m_s;
  const State start(1.0, -2.0, 0.3);
  PlanarUav::Rollout fast(model, start);
  EulerRollout<PlanarUav> plain(model, start);
  double difference = 0.0;
  for (int k = 0; k < steps; ++k) {
    const Control u(max_accel * std::sin(0.013 * k));
    const State xdot_fast = fast.Step(u, dt_s);
    const State xdot_plain = plain.Step(u, dt_s);
    difference = std::max({difference, MaxDifference(xdot_fast, xdot_plain),
                           MaxDifference(fast.state(), plain.state())});
  }
  return difference;
}

TEST(RolloutTest, RotatedHeadingFollowsPlainEulerOverLongRollouts) {
  // Small heading steps (the rotation path): scenario 2's step at N = 180 and at N = 18 000.
  EXPECT_LT(RolloutDifference(1.0, 0.09, 0.52, 20000), 1e-11);
  EXPECT_LT(RolloutDifference(1.0, 0.0009, 0.52, 20000), 1e-11);
  EXPECT_LT(RolloutDifference(2.5, 0.09, 3.0, 2000), 1e-11);
}

TEST(RolloutTest, LargeHeadingStepsFallBackToSincos) {
  EXPECT_LT(RolloutDifference(1.0, 0.5, 3.0, 500), 1e-11);  // heading steps up to 1.5 rad
}

Problem<PlainPlanarUav> WithoutHooks(const Problem<PlanarUav>& problem) {
  Problem<PlainPlanarUav> plain;
  plain.model.uav = problem.model;
  plain.start = problem.start;
  for (const Segment<PlanarUav>& segment : problem.segments) {
    Segment<PlainPlanarUav> copy;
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
  plain.control_min = problem.control_min;
  plain.control_max = problem.control_max;
  plain.shooting = problem.shooting;
  plain.initial_guess = problem.initial_guess;
  plain.initial_controls = problem.initial_controls;
  return plain;
}

// A path cost's derivatives at nodes 1..steps as a zone's augmented-Lagrangian terms give them
// (rho dc dc^T, positive semidefinite) at about a third of the nodes, zero elsewhere; here with a
// heading part too, so that every entry the fast pass reads is exercised.
void RandomPathTerms(int steps, std::vector<State>* gradients, std::vector<StateMatrix>* hessians) {
  gradients->assign(steps, State::Zero());
  hessians->assign(steps, StateMatrix::Zero());
  for (int k = 0; k < steps; ++k) {
    if (k % 3 != 1) continue;
    const State dc(std::cos(0.7 * k), std::sin(0.7 * k), 0.2 * std::sin(1.3 * k));
    (*gradients)[k] = (0.5 + 0.4 * std::sin(0.3 * k)) * dc;
    (*hessians)[k] = 3.0 * dc * dc.transpose();
  }
}

// The backward pass's builds (core/planar_backward.h: the baseline and those with fused
// multiply-adds) on one segment whose controls reach both turn limits, so that the clamped steps
// (no feedback) and the free ones both run: the same gains, value and predicted decrease up to
// rounding.
TEST(BackwardBuildsTest, EveryBuildThisCpuHasAgreesWithTheBaseline) {
  using Backward = SegmentBackward<PlanarUav>;
  constexpr int kSteps = 60;  // the value stays positive definite over them
  const double speed_m_s = 25.0, limit = DegToRad(20.0) * speed_m_s;
  std::vector<Control> us(kSteps);
  std::vector<State> xdots(kSteps);
  double heading_rad = 0.3;
  for (int k = 0; k < kSteps; ++k) {
    us[k][0] = std::clamp(1.5 * limit * std::sin(0.1 * k), -limit, limit);
    xdots[k] = State(speed_m_s * std::cos(heading_rad), speed_m_s * std::sin(heading_rad),
                     us[k][0] / speed_m_s);
    heading_rad += 0.1 * xdots[k][2];
  }
  const Backward::Value end = {0.3, -0.2, 1.5,  40.0,  2.0, -1.0, 30.0,
                               0.5, 25.0, 0.01, -0.02, 0.3, 0.05, 2.0};
  std::vector<State> path_gradients;
  std::vector<StateMatrix> path_hessians;
  RandomPathTerms(kSteps, &path_gradients, &path_hessians);
  struct Out {
    bool ok = false;
    Backward::Value value;
    double linear = 0.0, quadratic = 0.0;
    std::vector<Control> ks = std::vector<Control>(kSteps);
    std::vector<Eigen::Matrix<double, 1, 3>> Ks = std::vector<Eigen::Matrix<double, 1, 3>>(kSteps);
    std::vector<Control> K_thetas = std::vector<Control>(kSteps);
  };
  const auto run = [&](Backward::Isa isa, bool second_order, bool path_cost) {
    Out out;
    out.value = end;
    const Backward::Args args{kSteps,
                              speed_m_s,
                              0.1,
                              1.0 / kSteps,
                              0.0,
                              0.0,
                              1.0,
                              1e-6,
                              -limit,
                              limit,
                              second_order,
                              us.data(),
                              xdots.data(),
                              out.ks.data(),
                              out.Ks.data(),
                              out.K_thetas.data(),
                              path_cost ? path_gradients.data() : nullptr,
                              path_cost ? path_hessians.data() : nullptr};
    out.ok = Backward::RunWith(isa, args, &out.value, &out.linear, &out.quadratic);
    return out;
  };
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * (1 + std::abs(b)); };
  int builds = 0;
  for (Backward::Isa isa : {Backward::Isa::kAvx2Fma, Backward::Isa::kAvx512Fma}) {
    if (!Backward::Supports(isa)) continue;
    ++builds;
    for (auto [second_order, path_cost] : {std::pair(true, false), std::pair(false, false),
                                           std::pair(true, true), std::pair(false, true)}) {
      SCOPED_TRACE(::testing::Message() << "build " << static_cast<int>(isa) << ", second order "
                                        << second_order << ", path cost " << path_cost);
      const Out base = run(Backward::Isa::kBaseline, second_order, path_cost);
      const Out fused = run(isa, second_order, path_cost);
      ASSERT_TRUE(base.ok);
      ASSERT_TRUE(fused.ok);
      int clamped = 0;
      for (int k = 0; k < kSteps; ++k) {
        clamped += base.Ks[k].isZero(0.0);
        EXPECT_PRED2(near, fused.ks[k][0], base.ks[k][0]) << "step " << k;
        EXPECT_PRED2(near, fused.K_thetas[k][0], base.K_thetas[k][0]) << "step " << k;
        for (int i = 0; i < 3; ++i) EXPECT_PRED2(near, fused.Ks[k][i], base.Ks[k][i]) << k;
      }
      EXPECT_GT(clamped, 5);
      EXPECT_LT(clamped, kSteps - 5);
      const double* f = &fused.value.s0;
      const double* b = &base.value.s0;
      for (int i = 0; i < 14; ++i) EXPECT_PRED2(near, f[i], b[i]) << "value entry " << i;
      EXPECT_PRED2(near, fused.linear, base.linear);
      EXPECT_PRED2(near, fused.quadratic, base.quadratic);
    }
  }
  if (builds == 0) GTEST_SKIP() << "this CPU has no fused build (no AVX2 with FMA)";
}

// One segment's backward pass with a path cost (a zone's terms): the planar fast pass against the
// generic one (ddp::BackwardSegment on the model without hooks), from the same value at its end
// and the same trajectory: the same gains, value and predicted decrease up to rounding.
TEST(BackwardPathCostTest, FastPassWithPathTermsMatchesTheGenericPass) {
  constexpr int kSteps = 90;
  Problem<PlanarUav> problem = BuildProblem(PaperScenario2(true)).value();
  problem.control_min[0] = -0.3;  // some steps clamp, so both of the QP's branches run
  problem.control_max[0] = 0.3;
  const Problem<PlainPlanarUav> plain = WithoutHooks(problem);
  std::vector<State> xs(kSteps + 1), xdots(kSteps), path_gradients;
  std::vector<Control> us(kSteps);
  std::vector<StateMatrix> path_hessians;
  RandomPathTerms(kSteps, &path_gradients, &path_hessians);
  const double dt_s = 0.15;
  xs[0] = State(1.0, -2.0, 0.4);
  for (int k = 0; k < kSteps; ++k) {
    us[k][0] = 0.45 * std::sin(0.08 * k);
    xdots[k] = problem.model.Derivative(xs[k], us[k]);
    xs[k + 1] = xs[k] + dt_s * xdots[k];
  }
  ddp::ValueExpansion<PlanarUav> end;
  end.s = State(0.3, -0.2, 1.5);
  end.S = (StateMatrix() << 40.0, 2.0, -1.0, 2.0, 30.0, 0.5, -1.0, 0.5, 25.0).finished();
  end.M = Eigen::RowVector3d(0.01, -0.02, 0.3);
  end.g = 0.05;
  end.G = 2.0;
  struct Out {
    ddp::ValueExpansion<PlanarUav> value;
    ddp::ExpectedDecrease expected;
    std::vector<Control> ks, K_thetas;
    std::vector<Eigen::Matrix<double, 1, 3>> Ks;
  };
  const auto run = [&](const auto& which, bool second_order) {
    using Model = typename std::decay_t<decltype(which)>::Model;
    Out out{.value = end,
            .expected = {},
            .ks = std::vector<Control>(kSteps),
            .K_thetas = std::vector<Control>(kSteps),
            .Ks = std::vector<Eigen::Matrix<double, 1, 3>>(kSteps)};
    ddp::SegmentPass<Model> pass;
    pass.steps = kSteps;
    pass.dt_s = dt_s;
    pass.inv_steps = 1.0 / kSteps;
    pass.regularization = 1e-6;
    pass.second_order = second_order;
    pass.path_gradients = path_gradients.data();
    pass.path_hessians = path_hessians.data();
    pass.xs = xs.data();
    pass.us = us.data();
    pass.xdots = xdots.data();
    pass.ks = out.ks.data();
    pass.Ks = out.Ks.data();
    pass.K_thetas = out.K_thetas.data();
    ddp::ValueExpansion<Model> value{.s = end.s, .S = end.S, .M = end.M, .g = end.g, .G = end.G};
    EXPECT_TRUE(
        ddp::BackwardSegment(which.problem, which.problem.segments[0], pass, &value, &out.expected)
            .ok());
    out.value = {.s = value.s, .S = value.S, .M = value.M, .g = value.g, .G = value.G};
    return out;
  };
  struct Fast {
    using Model = PlanarUav;
    const Problem<PlanarUav>& problem;
  };
  struct Generic {
    using Model = PlainPlanarUav;
    const Problem<PlainPlanarUav>& problem;
  };
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * (1 + std::abs(b)); };
  for (bool second_order : {true, false}) {
    SCOPED_TRACE(::testing::Message() << "second order " << second_order);
    const Out fast = run(Fast{problem}, second_order);
    const Out generic = run(Generic{plain}, second_order);
    int clamped = 0;
    for (int k = 0; k < kSteps; ++k) {
      clamped += generic.Ks[k].isZero(0.0);
      EXPECT_PRED2(near, fast.ks[k][0], generic.ks[k][0]) << "step " << k;
      EXPECT_PRED2(near, fast.K_thetas[k][0], generic.K_thetas[k][0]) << "step " << k;
      for (int i = 0; i < 3; ++i) EXPECT_PRED2(near, fast.Ks[k][i], generic.Ks[k][i]) << k;
    }
    EXPECT_GT(clamped, 5);
    EXPECT_LT(clamped, kSteps - 5);
    EXPECT_LT(MaxDifference(fast.value.s, generic.value.s), 1e-9 * generic.value.s.norm());
    EXPECT_LT(MaxDifference(fast.value.S, generic.value.S), 1e-9 * generic.value.S.norm());
    EXPECT_LT(MaxDifference(fast.value.M, generic.value.M), 1e-9 * (1 + generic.value.M.norm()));
    EXPECT_PRED2(near, fast.value.g, generic.value.g);
    EXPECT_PRED2(near, fast.value.G, generic.value.G);
    EXPECT_PRED2(near, fast.expected.linear, generic.expected.linear);
    EXPECT_PRED2(near, fast.expected.quadratic, generic.expected.quadratic);
  }
  // Without the path terms the value differs: the test sees them.
  std::vector<State> no_gradients(kSteps, State::Zero());
  std::vector<StateMatrix> no_hessians(kSteps, StateMatrix::Zero());
  path_gradients.swap(no_gradients);
  path_hessians.swap(no_hessians);
  const Out without = run(Fast{problem}, true);
  path_gradients.swap(no_gradients);
  path_hessians.swap(no_hessians);
  const Out with = run(Fast{problem}, true);
  EXPECT_GT(MaxDifference(with.value.S, without.value.S), 1e-3);
}

// Scenario 2 solved with the model's hooks (its LinearStep, Rollout and backward pass,
// core/planar_backward.h) and without (the generic code), in both shooting modes, with and
// without free durations, and in variants that reach the kernel's other branches: a turn limit
// that binds (clamped controls, no feedback), and the 18 s steady-turn start, far enough from the
// optimum that full DDP meets indefinite steps and falls back to Gauss-Newton.
enum class Variant { kDefault, kTightTurnLimit, kSteadyTurnFrom18s };

class HooksSolveTest : public ::testing::TestWithParam<std::tuple<ShootingMode, Variant>> {};

TEST_P(HooksSolveTest, Scenario2SolvesAlikeWithAndWithoutTheHooks) {
  const auto [shooting, variant] = GetParam();
  for (bool free_durations : {true, false}) {
    Mission mission = PaperScenario2(free_durations);
    mission.shooting = shooting;
    if (variant == Variant::kTightTurnLimit) mission.max_lateral_accel_deg_s2 = 8.0;
    if (variant == Variant::kSteadyTurnFrom18s) mission.initial_segment_duration_s = 18.0;
    Problem<PlanarUav> problem = BuildProblem(mission).value();
    if (variant == Variant::kSteadyTurnFrom18s) problem.initial_guess = InitialGuess::kSteadyTurn;
    const Result<PlanarUav> fast = Solver<PlanarUav>().Solve(problem, SolveOptions()).value();
    const Result<PlainPlanarUav> plain =
        Solver<PlainPlanarUav>().Solve(WithoutHooks(problem), SolveOptions()).value();
    ASSERT_EQ(fast.status, SolveStatus::kConverged) << fast.message;
    ASSERT_EQ(plain.status, SolveStatus::kConverged) << plain.message;
    // Alike to the solver's accuracy, not bit for bit: the arithmetic differs in its last bits,
    // and a segment's final Newton step of ~1e-9 whose merit change is at rounding level (1e-16)
    // can be taken by one and refused by the other (a 1.2e-9 s duration difference was seen).
    EXPECT_EQ(fast.iterations, plain.iterations);
    EXPECT_NEAR(fast.cost, plain.cost, 1e-12 * plain.cost);
    for (size_t j = 0; j < plain.segments.size(); ++j) {
      EXPECT_NEAR(fast.segments[j].duration_s, plain.segments[j].duration_s, 1e-7)
          << "segment " << j;
      EXPECT_LT(MaxDifference(fast.segments[j].end_defect, plain.segments[j].end_defect), 1e-7)
          << "segment " << j;
    }
    if (variant == Variant::kTightTurnLimit) {
      const double limit = DegToRad(8.0);
      int at_limit = 0;
      for (const auto& u : fast.controls) at_limit += std::abs(u[0]) > limit * (1 - 1e-9);
      EXPECT_GT(at_limit, 10);  // the limit binds, so the clamped branch ran
    }
  }
}

std::string HooksCaseName(const ::testing::TestParamInfo<HooksSolveTest::ParamType>& info) {
  static constexpr const char* kVariants[] = {"Default", "TightTurnLimit", "SteadyTurnFrom18s"};
  const bool continuous = std::get<0>(info.param) == ShootingMode::kContinuous;
  return std::string(continuous ? "Continuous" : "Pinned") +
         kVariants[static_cast<int>(std::get<1>(info.param))];
}

INSTANTIATE_TEST_SUITE_P(Modes, HooksSolveTest,
                         ::testing::Combine(::testing::Values(ShootingMode::kPinnedAtWaypoints,
                                                              ShootingMode::kContinuous),
                                            ::testing::Values(Variant::kDefault,
                                                              Variant::kTightTurnLimit,
                                                              Variant::kSteadyTurnFrom18s)),
                         HooksCaseName);

}  // namespace
}  // namespace mspddp
