// The Ipopt peer's derivatives (gradient, constraint Jacobian, Hessian of the Lagrangian) against
// central finite differences of its own cost and defects, and Ipopt's derivative checker.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench/ipopt_peer.h"
#include "core/angles.h"
#include "core/mission.h"
#include "core/solver.h"
#include "core/validation.h"

namespace mspddp::peer {
namespace {

using State = PlanarUav::State;

// A small problem with every cost term active (state weight, uneven endpoint weights, speed != 1)
// and a heading target near +-pi, so that the wrapped heading error is exercised.
Problem<PlanarUav> SmallProblem(ShootingMode shooting = ShootingMode::kPinnedAtWaypoints) {
  Problem<PlanarUav> problem;
  problem.shooting = shooting;
  problem.model.speed_m_s = 1.7;
  problem.start = State(0.5, -1.0, 0.3);
  problem.control_weight << 0.8;
  problem.state_weight = State(0.3, 0.2, 0.5);
  problem.control_min << -0.6;
  problem.control_max << 0.7;
  Segment<PlanarUav> first;
  first.steps = 4;
  first.target = State(5.0, 3.0, DegToRad(179.0));
  first.endpoint_weight = State(20.0, 15.0, 7.0);
  first.initial_duration_s = 6.0;
  Segment<PlanarUav> second = first;
  second.steps = 3;
  second.target = State(2.0, 8.0, DegToRad(-100.0));
  second.initial_duration_s = 9.0;
  problem.segments = {first, second};
  return problem;
}

// A point away from the initial guess, so every derivative term is non-zero.
std::vector<double> TestPoint(const PlanarUavTranscription& nlp) {
  std::vector<double> x(nlp.num_variables());
  nlp.InitialPoint(x.data());
  for (int i = 0; i < nlp.num_variables(); ++i) x[i] += 0.1 * std::sin(1.3 * i + 0.4);
  return x;
}

std::vector<double> Dense(const SparsityPattern& pattern, const std::vector<double>& values,
                          int rows, int cols, bool symmetric) {
  std::vector<double> dense(static_cast<size_t>(rows) * cols, 0.0);
  for (size_t e = 0; e < values.size(); ++e) {
    const int r = pattern.rows[e];
    const int c = pattern.cols[e];
    dense[r * cols + c] += values[e];
    if (symmetric && r != c) dense[c * cols + r] += values[e];
  }
  return dense;
}

// Every derivative test runs for the pinned (paper) and the continuous shooting mode.
class PeerTranscriptionModes : public ::testing::TestWithParam<ShootingMode> {};

INSTANTIATE_TEST_SUITE_P(Shooting, PeerTranscriptionModes,
                         ::testing::Values(ShootingMode::kPinnedAtWaypoints,
                                           ShootingMode::kContinuous));

constexpr double kStep = 1e-6;
constexpr double kTolerance = 1e-6;

TEST_P(PeerTranscriptionModes, GradientMatchesFiniteDifferences) {
  auto nlp = PlanarUavTranscription::Create(SmallProblem(GetParam()));
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  std::vector<double> x = TestPoint(*nlp);
  std::vector<double> gradient(nlp->num_variables());
  nlp->ObjectiveGradient(x.data(), gradient.data());
  for (int i = 0; i < nlp->num_variables(); ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] += kStep;
    minus[i] -= kStep;
    const double fd = (nlp->Objective(plus.data()) - nlp->Objective(minus.data())) / (2 * kStep);
    EXPECT_NEAR(gradient[i], fd, kTolerance * (1 + std::abs(fd))) << "variable " << i;
  }
}

TEST_P(PeerTranscriptionModes, JacobianMatchesFiniteDifferences) {
  auto nlp = PlanarUavTranscription::Create(SmallProblem(GetParam()));
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  const int n = nlp->num_variables();
  const int m = nlp->num_constraints();
  std::vector<double> x = TestPoint(*nlp);
  std::vector<double> values(nlp->JacobianPattern().rows.size());
  nlp->JacobianValues(x.data(), values.data());
  const std::vector<double> jacobian = Dense(nlp->JacobianPattern(), values, m, n, false);
  std::vector<double> c_plus(m), c_minus(m);
  for (int i = 0; i < n; ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] += kStep;
    minus[i] -= kStep;
    nlp->Constraints(plus.data(), c_plus.data());
    nlp->Constraints(minus.data(), c_minus.data());
    for (int r = 0; r < m; ++r) {
      const double fd = (c_plus[r] - c_minus[r]) / (2 * kStep);
      EXPECT_NEAR(jacobian[r * n + i], fd, kTolerance * (1 + std::abs(fd)))
          << "row " << r << " variable " << i;
    }
  }
}

// The Hessian of sigma * cost + lambda . defects, differenced from the analytic gradients.
TEST_P(PeerTranscriptionModes, LagrangianHessianMatchesFiniteDifferences) {
  auto nlp = PlanarUavTranscription::Create(SmallProblem(GetParam()));
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  const int n = nlp->num_variables();
  const int m = nlp->num_constraints();
  const double sigma = 0.7;
  std::vector<double> lambda(m);
  for (int r = 0; r < m; ++r) lambda[r] = std::cos(0.9 * r + 0.2);
  auto lagrangian_gradient = [&](const std::vector<double>& x) {
    std::vector<double> g(n);
    nlp->ObjectiveGradient(x.data(), g.data());
    for (double& value : g) value *= sigma;
    std::vector<double> jac(nlp->JacobianPattern().rows.size());
    nlp->JacobianValues(x.data(), jac.data());
    for (size_t e = 0; e < jac.size(); ++e) {
      g[nlp->JacobianPattern().cols[e]] += lambda[nlp->JacobianPattern().rows[e]] * jac[e];
    }
    return g;
  };
  std::vector<double> x = TestPoint(*nlp);
  std::vector<double> values(nlp->HessianPattern().rows.size());
  nlp->HessianValues(x.data(), sigma, lambda.data(), values.data());
  for (size_t e = 0; e < values.size(); ++e) {
    ASSERT_GE(nlp->HessianPattern().rows[e], nlp->HessianPattern().cols[e]) << "upper entry " << e;
  }
  const std::vector<double> hessian = Dense(nlp->HessianPattern(), values, n, n, true);
  for (int i = 0; i < n; ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] += kStep;
    minus[i] -= kStep;
    const std::vector<double> g_plus = lagrangian_gradient(plus);
    const std::vector<double> g_minus = lagrangian_gradient(minus);
    for (int r = 0; r < n; ++r) {
      const double fd = (g_plus[r] - g_minus[r]) / (2 * kStep);
      EXPECT_NEAR(hessian[r * n + i], fd, kTolerance * (1 + std::abs(fd)))
          << "entry (" << r << ", " << i << ")";
    }
  }
}

TEST_P(PeerTranscriptionModes, InitialPointSatisfiesTheDefectsAndBounds) {
  auto nlp = PlanarUavTranscription::Create(SmallProblem(GetParam()));
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  std::vector<double> x(nlp->num_variables()), lower(x.size()), upper(x.size());
  nlp->InitialPoint(x.data());
  nlp->VariableBounds(lower.data(), upper.data());
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_LE(lower[i], x[i]) << i;
    EXPECT_LE(x[i], upper[i]) << i;
  }
  std::vector<double> defects(nlp->num_constraints());
  nlp->Constraints(x.data(), defects.data());
  // The second segment starts at the first one's target, as core's first iterate does; it is
  // pinned there only in the paper's mode.
  EXPECT_DOUBLE_EQ(x[nlp->StateIndex(1, 0)], 5.0);
  const int heading = nlp->StateIndex(1, 0) + 2;
  if (GetParam() == ShootingMode::kPinnedAtWaypoints) {
    EXPECT_EQ(nlp->num_constraints(), 3 * 7);
    EXPECT_DOUBLE_EQ(lower[heading], upper[heading]);
  } else {
    EXPECT_EQ(nlp->num_constraints(), 3 * 7 + 3);
    EXPECT_LT(lower[heading], upper[heading]);
    // The only violated constraints are the link rows, by the initial gap.
    const State gap =
        State(x[nlp->StateIndex(1, 0)], x[nlp->StateIndex(1, 0) + 1], x[heading]) -
        State(x[nlp->StateIndex(0, 4)], x[nlp->StateIndex(0, 4) + 1], x[nlp->StateIndex(0, 4) + 2]);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(defects[3 * 7 + i], gap[i], 1e-12);
    defects.resize(3 * 7);
  }
  for (double d : defects) EXPECT_NEAR(d, 0.0, 1e-12);
}

TEST(PeerTranscription, EndDefectWrapsTheHeading) {
  Problem<PlanarUav> problem = SmallProblem();
  problem.segments.resize(1);
  problem.start = State(0.0, 0.0, DegToRad(-179.0));
  problem.segments[0].target = State(0.0, 0.0, DegToRad(179.0));
  problem.initial_guess = InitialGuess::kZero;
  auto nlp = PlanarUavTranscription::Create(problem);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  std::vector<double> x(nlp->num_variables());
  nlp->InitialPoint(x.data());  // u = 0: the heading stays at -179 deg
  EXPECT_NEAR(nlp->EndDefect(x.data(), 0)[2], DegToRad(2.0), 1e-12);
}

// Ipopt's own finite-difference checker over first and second derivatives, at the start point.
// Its forward differences lose digits to cancellation when the cost is large, so the endpoint
// weights are scaled down to keep the cost near 1.
TEST_P(PeerTranscriptionModes, IpoptDerivativeCheckerFindsNoErrors) {
  Problem<PlanarUav> problem = SmallProblem(GetParam());
  for (auto& segment : problem.segments) segment.endpoint_weight *= 1e-3;
  // One file per parameter: ctest runs the two instances at once.
  const std::string journal = ::testing::TempDir() + "peer_derivative_check_" +
                              std::to_string(static_cast<int>(GetParam())) + ".txt";
  std::remove(journal.c_str());
  IpoptPeerOptions options;
  options.derivative_test = "second-order";
  options.max_iterations = 0;
  options.output_file = journal;
  auto result = SolveWithIpopt(problem, options);
  ASSERT_TRUE(result.ok()) << result.status();
  std::ifstream file(journal);
  std::stringstream text;
  text << file.rdbuf();
  ASSERT_NE(text.str().find("Starting derivative checker for second derivatives"),
            std::string::npos)
      << text.str();
  EXPECT_NE(text.str().find("No errors detected by derivative checker."), std::string::npos)
      << text.str();
}

TEST(PeerTranscription, RejectsBadProblemsNamingTheField) {
  struct Case {
    const char* field;
    void (*spoil)(Problem<PlanarUav>*);
  };
  const Case cases[] = {
      {"segments is empty", [](Problem<PlanarUav>* p) { p->segments.clear(); }},
      {"segments[1].steps", [](Problem<PlanarUav>* p) { p->segments[1].steps = 0; }},
      {"segments[0].target", [](Problem<PlanarUav>* p) { p->segments[0].target[1] = NAN; }},
      {"segments[1].endpoint_weight",
       [](Problem<PlanarUav>* p) { p->segments[1].endpoint_weight[2] = -1.0; }},
      {"segments[0].initial_duration_s",
       [](Problem<PlanarUav>* p) { p->segments[0].initial_duration_s = 0.0; }},
      {"segments[1].min_duration_s",
       [](Problem<PlanarUav>* p) { p->segments[1].min_duration_s = 10.0; }},
      {"model.speed_m_s", [](Problem<PlanarUav>* p) { p->model.speed_m_s = 0.0; }},
      {"start", [](Problem<PlanarUav>* p) { p->start[0] = INFINITY; }},
      {"control_min", [](Problem<PlanarUav>* p) { p->control_min << 1.0; }},
      {"state_weight", [](Problem<PlanarUav>* p) { p->state_weight[0] = -1.0; }},
      {"initial_controls",
       [](Problem<PlanarUav>* p) { p->initial_controls.assign(3, PlanarUav::Control::Zero()); }},
  };
  for (const Case& c : cases) {
    Problem<PlanarUav> problem = SmallProblem();
    c.spoil(&problem);
    auto nlp = PlanarUavTranscription::Create(problem);
    ASSERT_FALSE(nlp.ok()) << c.field;
    EXPECT_EQ(nlp.status().code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_NE(nlp.status().message().find(c.field), std::string::npos) << nlp.status();
    EXPECT_FALSE(SolveWithIpopt(problem, IpoptPeerOptions()).ok()) << c.field;
  }
}

// The peer's rules are the core's (core/validation.h): what the core's solver refuses, the peer
// refuses too (it used to accept a control weight of 0 and any positive speed), all at once.
TEST(PeerTranscription, RefusesWhatTheCoreRefuses) {
  Problem<PlanarUav> problem = SmallProblem();
  problem.control_weight << 0.0;
  auto nlp = PlanarUavTranscription::Create(problem);
  ASSERT_FALSE(nlp.ok());
  EXPECT_EQ(nlp.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(nlp.status().message().find("control_weight"), std::string::npos) << nlp.status();
  EXPECT_EQ(nlp.status(), ViolationsStatus("problem", ProblemViolations(problem)));
  Solver<PlanarUav> solver;
  EXPECT_EQ(solver.Solve(problem, SolveOptions()).status().code(),
            absl::StatusCode::kInvalidArgument);

  problem = SmallProblem();
  problem.model.speed_m_s = kMinSpeed_m_s / 10;  // the turn rate a_y / V would overflow
  EXPECT_NE(PlanarUavTranscription::Create(problem).status().message().find("model.speed_m_s"),
            std::string::npos);

  problem = SmallProblem();
  problem.control_weight << 0.0;
  problem.segments[1].steps = 0;
  const absl::Status both = PlanarUavTranscription::Create(problem).status();
  EXPECT_NE(both.message().find("control_weight"), std::string::npos) << both;
  EXPECT_NE(both.message().find("segments[1].steps"), std::string::npos) << both;
  EXPECT_TRUE(PlanarUavTranscription::Create(SmallProblem()).ok());
}

TEST(PeerTranscription, RejectsBadOptions) {
  IpoptPeerOptions options;
  options.tolerance = 0.0;
  auto result = SolveWithIpopt(SmallProblem(), options);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("tolerance"), std::string::npos);
  options = IpoptPeerOptions();
  options.max_iterations = -1;
  result = SolveWithIpopt(SmallProblem(), options);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("max_iterations"), std::string::npos);
}

}  // namespace
}  // namespace mspddp::peer
