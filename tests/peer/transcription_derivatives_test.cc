// The Ipopt peer's derivatives (gradient, constraint Jacobian, Hessian of the Lagrangian) against
// central finite differences of its own cost and constraints, and Ipopt's derivative checker; with
// and without end constraints (equalities on end-defect components, inequalities on end states)
// and path inequalities (at every node after a segment's first), a time weight and endpoint
// multipliers.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "bench/ipopt_peer.h"
#include "core/angles.h"
#include "core/augmented_lagrangian.h"
#include "core/inequality.h"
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
  second.endpoint_multiplier = State(0.4, -0.3, 0.2);
  problem.segments = {first, second};
  problem.time_weight = 0.37;
  return problem;
}

// An inequality whose Hessian is full (off-diagonal terms in every position), unlike a radius.
class Skewed final : public Inequality<PlanarUav> {
 public:
  double Evaluate(const State& x, State* gradient, PlanarUav::StateMatrix* hessian) const override {
    const double s = std::sin(x[2]), c = std::cos(x[2]);
    if (gradient != nullptr)
      *gradient = State(0.3 * x[1] + s, 0.3 * x[0] + 0.2 * x[2], c * x[0] + 0.2 * x[1]);
    if (hessian != nullptr) {
      *hessian << 0.0, 0.3, c, 0.3, 0.0, 0.2, c, 0.2, -s * x[0];
    }
    return 0.3 * x[0] * x[1] + s * x[0] + 0.2 * x[1] * x[2] - 2.0;
  }
};

// Keep the position outside a circle: c = r - |p - centre|, with its exact gradient and Hessian
// (-(I - n n^T) / |p - centre| on the position, n the unit vector from the centre; undefined at
// the centre, which the tests keep away from). A zone's shape, not smooth, and concave.
template <class Model>
class OutsideCircle final : public Inequality<Model> {
 public:
  using ModelState = typename Model::State;
  OutsideCircle(const Eigen::Vector2d& centre, double radius_m)
      : centre_(centre), radius_m_(radius_m) {}

  double Evaluate(const ModelState& x, ModelState* gradient,
                  typename Model::StateMatrix* hessian) const override {
    const Eigen::Vector2d d = x.template head<2>() - centre_;
    const double distance_m = d.norm();
    const Eigen::Vector2d unit = d / distance_m;
    if (gradient != nullptr) {
      gradient->setZero();
      gradient->template head<2>() = -unit;
    }
    if (hessian != nullptr) {
      hessian->setZero();
      hessian->template topLeftCorner<2, 2>() =
          -(Eigen::Matrix2d::Identity() - unit * unit.transpose()) / distance_m;
    }
    return radius_m_ - distance_m;
  }

 private:
  Eigen::Vector2d centre_;
  double radius_m_;
};

// Segment 0: x and heading hard; segment 1: within 1.5 m of its target and the skewed inequality.
EndConstraints<PlanarUav> SmallConstraints() {
  static const WithinRadius<PlanarUav> radius(Eigen::Vector2d(2.0, 8.0), 1.5);
  static const Skewed skewed;
  EndConstraints<PlanarUav> constraints;
  constraints.equal = {State(1.0, 0.0, 1.0), State::Zero()};
  constraints.within = {{}, {&radius, &skewed}};
  return constraints;
}

// SmallConstraints with path inequalities: at every node of segment 0 within a 9 m circle and
// outside a 1 m one (its centre well away from every node of the test point), at every node of
// segment 1 the skewed inequality (a full 3x3 Hessian, added to the end inequalities' at the end).
EndConstraints<PlanarUav> PathConstraints() {
  static const WithinRadius<PlanarUav> fence(Eigen::Vector2d(3.0, 4.0), 9.0);
  static const OutsideCircle<PlanarUav> zone(Eigen::Vector2d(-2.0, 5.0), 1.0);
  static const Skewed skewed;
  EndConstraints<PlanarUav> constraints = SmallConstraints();
  constraints.along = {{&fence, &zone}, {&skewed}};
  return constraints;
}

// The constraint sets the derivative tests run with.
enum class ConstraintSet { kNone, kEnd, kEndAndPath };

// A point away from the initial guess, so every derivative term is non-zero.
template <class Nlp>
std::vector<double> TestPoint(const Nlp& nlp) {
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

class PeerTranscriptionModes : public ::testing::TestWithParam<ShootingMode> {};

INSTANTIATE_TEST_SUITE_P(Shooting, PeerTranscriptionModes,
                         ::testing::Values(ShootingMode::kPinnedAtWaypoints,
                                           ShootingMode::kContinuous));

// Every derivative test runs for the pinned (paper) and the continuous shooting mode, without and
// with the end constraints, and with the end constraints and path inequalities.
class PeerTranscriptionDerivatives
    : public ::testing::TestWithParam<std::tuple<ShootingMode, ConstraintSet>> {
 protected:
  Problem<PlanarUav> TestProblem() const { return SmallProblem(std::get<0>(GetParam())); }
  EndConstraints<PlanarUav> TestConstraints() const {
    switch (std::get<1>(GetParam())) {
      case ConstraintSet::kNone:
        return {};
      case ConstraintSet::kEnd:
        return SmallConstraints();
      case ConstraintSet::kEndAndPath:
        return PathConstraints();
    }
    return {};
  }
  absl::StatusOr<PlanarUavTranscription> Nlp() const {
    return PlanarUavTranscription::Create(TestProblem(), TestConstraints());
  }
};

INSTANTIATE_TEST_SUITE_P(ShootingAndConstraints, PeerTranscriptionDerivatives,
                         ::testing::Combine(::testing::Values(ShootingMode::kPinnedAtWaypoints,
                                                              ShootingMode::kContinuous),
                                            ::testing::Values(ConstraintSet::kNone,
                                                              ConstraintSet::kEnd,
                                                              ConstraintSet::kEndAndPath)));

constexpr double kStep = 1e-6;
constexpr double kTolerance = 1e-6;

// The checks, for either model's transcription.
template <class Nlp>
void ExpectGradientMatchesFiniteDifferences(const Nlp& nlp) {
  std::vector<double> x = TestPoint(nlp);
  std::vector<double> gradient(nlp.num_variables());
  nlp.ObjectiveGradient(x.data(), gradient.data());
  for (int i = 0; i < nlp.num_variables(); ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] += kStep;
    minus[i] -= kStep;
    const double fd = (nlp.Objective(plus.data()) - nlp.Objective(minus.data())) / (2 * kStep);
    EXPECT_NEAR(gradient[i], fd, kTolerance * (1 + std::abs(fd))) << "variable " << i;
  }
}

template <class Nlp>
void ExpectJacobianMatchesFiniteDifferences(const Nlp& nlp) {
  const int n = nlp.num_variables();
  const int m = nlp.num_constraints();
  std::vector<double> x = TestPoint(nlp);
  std::vector<double> values(nlp.JacobianPattern().rows.size());
  nlp.JacobianValues(x.data(), values.data());
  const std::vector<double> jacobian = Dense(nlp.JacobianPattern(), values, m, n, false);
  std::vector<double> c_plus(m), c_minus(m);
  for (int i = 0; i < n; ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] += kStep;
    minus[i] -= kStep;
    nlp.Constraints(plus.data(), c_plus.data());
    nlp.Constraints(minus.data(), c_minus.data());
    for (int r = 0; r < m; ++r) {
      const double fd = (c_plus[r] - c_minus[r]) / (2 * kStep);
      EXPECT_NEAR(jacobian[r * n + i], fd, kTolerance * (1 + std::abs(fd)))
          << "row " << r << " variable " << i;
    }
  }
}

// The Hessian of sigma * cost + lambda . defects, differenced from the analytic gradients.
template <class Nlp>
void ExpectLagrangianHessianMatchesFiniteDifferences(const Nlp& nlp) {
  const int n = nlp.num_variables();
  const int m = nlp.num_constraints();
  const double sigma = 0.7;
  std::vector<double> lambda(m);
  for (int r = 0; r < m; ++r) lambda[r] = std::cos(0.9 * r + 0.2);
  auto lagrangian_gradient = [&](const std::vector<double>& x) {
    std::vector<double> g(n);
    nlp.ObjectiveGradient(x.data(), g.data());
    for (double& value : g) value *= sigma;
    std::vector<double> jac(nlp.JacobianPattern().rows.size());
    nlp.JacobianValues(x.data(), jac.data());
    for (size_t e = 0; e < jac.size(); ++e) {
      g[nlp.JacobianPattern().cols[e]] += lambda[nlp.JacobianPattern().rows[e]] * jac[e];
    }
    return g;
  };
  std::vector<double> x = TestPoint(nlp);
  std::vector<double> values(nlp.HessianPattern().rows.size());
  nlp.HessianValues(x.data(), sigma, lambda.data(), values.data());
  for (size_t e = 0; e < values.size(); ++e) {
    ASSERT_GE(nlp.HessianPattern().rows[e], nlp.HessianPattern().cols[e]) << "upper entry " << e;
  }
  const std::vector<double> hessian = Dense(nlp.HessianPattern(), values, n, n, true);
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

// Ipopt's own finite-difference checker over first and second derivatives, at the start point.
// Its forward differences lose digits to cancellation when the cost is large, so the endpoint
// weights are scaled down to keep the cost near 1.
template <class Model>
void ExpectIpoptDerivativeCheckerFindsNoErrors(Problem<Model> problem,
                                               const EndConstraints<Model>& constraints,
                                               const std::string& journal) {
  for (auto& segment : problem.segments) segment.endpoint_weight *= 1e-3;
  std::remove(journal.c_str());
  IpoptPeerOptions options;
  options.derivative_test = "second-order";
  options.max_iterations = 0;
  options.output_file = journal;
  auto result = SolveWithIpopt(problem, constraints, options);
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

TEST_P(PeerTranscriptionDerivatives, GradientMatchesFiniteDifferences) {
  auto nlp = Nlp();
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ExpectGradientMatchesFiniteDifferences(*nlp);
}

TEST_P(PeerTranscriptionDerivatives, JacobianMatchesFiniteDifferences) {
  auto nlp = Nlp();
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ExpectJacobianMatchesFiniteDifferences(*nlp);
}

TEST_P(PeerTranscriptionDerivatives, LagrangianHessianMatchesFiniteDifferences) {
  auto nlp = Nlp();
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ExpectLagrangianHessianMatchesFiniteDifferences(*nlp);
}

// The planar transcription in a wind: the wind enters the defects' duration column.
TEST_P(PeerTranscriptionModes, DerivativesInWindMatchFiniteDifferences) {
  Problem<PlanarUav> problem = SmallProblem(GetParam());
  problem.model.wind_x_m_s = -0.6;
  problem.model.wind_y_m_s = 0.45;
  auto nlp = PlanarUavTranscription::Create(problem, PathConstraints());
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ExpectGradientMatchesFiniteDifferences(*nlp);
  ExpectJacobianMatchesFiniteDifferences(*nlp);
  ExpectLagrangianHessianMatchesFiniteDifferences(*nlp);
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

TEST_P(PeerTranscriptionDerivatives, IpoptDerivativeCheckerFindsNoErrors) {
  // One file per parameter: ctest runs the instances at once.
  ExpectIpoptDerivativeCheckerFindsNoErrors(
      TestProblem(), TestConstraints(),
      ::testing::TempDir() + "peer_derivative_check_" +
          std::to_string(static_cast<int>(std::get<0>(GetParam()))) + "_" +
          std::to_string(static_cast<int>(std::get<1>(GetParam()))) + ".txt");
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

// The objective's new terms against their definitions: time_weight * sum theta_j, lambda^T e_N,
// and a zero weight on the equality-masked components (evaluated independently of Objective's own
// sums by differences between problems that differ only in the term).
TEST(PeerTranscription, ObjectiveTermsAreTheProblemsCost) {
  const Problem<PlanarUav> problem = SmallProblem(ShootingMode::kContinuous);
  Problem<PlanarUav> bare = problem;
  bare.time_weight = 0.0;
  for (auto& segment : bare.segments) segment.endpoint_multiplier.setZero();
  auto full = PlanarUavTranscription::Create(problem);
  auto plain = PlanarUavTranscription::Create(bare);
  auto constrained = PlanarUavTranscription::Create(problem, SmallConstraints());
  ASSERT_TRUE(full.ok() && plain.ok() && constrained.ok());
  const std::vector<double> x = TestPoint(*full);
  double expected = 0.0;
  for (int j = 0; j < 2; ++j) {
    const State e = full->EndDefect(x.data(), j);
    expected += problem.time_weight * x[full->DurationIndex(j)] +
                problem.segments[j].endpoint_multiplier.dot(e);
  }
  EXPECT_NEAR(full->Objective(x.data()) - plain->Objective(x.data()), expected, 1e-12);
  // Segment 0's x and heading are constraints: their penalties leave the cost.
  const State e0 = full->EndDefect(x.data(), 0);
  const State& w0 = problem.segments[0].endpoint_weight;
  EXPECT_NEAR(full->Objective(x.data()) - constrained->Objective(x.data()),
              0.5 * (w0[0] * e0[0] * e0[0] + w0[2] * e0[2] * e0[2]), 1e-12);
}

// The end rows: their count, bounds and values (the masked defect components, c(x_{j,N})).
TEST_P(PeerTranscriptionModes, EndConstraintRows) {
  const EndConstraints<PlanarUav> constraints = SmallConstraints();
  auto bare = PlanarUavTranscription::Create(SmallProblem(GetParam()));
  auto nlp = PlanarUavTranscription::Create(SmallProblem(GetParam()), constraints);
  ASSERT_TRUE(bare.ok() && nlp.ok());
  const int m = nlp->num_constraints();
  ASSERT_EQ(m, bare->num_constraints() + 4);
  EXPECT_EQ(nlp->EqualityCount(0), 2);
  EXPECT_EQ(nlp->InequalityCount(0), 0);
  EXPECT_EQ(nlp->EqualityCount(1), 0);
  EXPECT_EQ(nlp->InequalityCount(1), 2);
  EXPECT_EQ(nlp->EndRow(0), bare->num_constraints());
  EXPECT_EQ(nlp->EndRow(1), bare->num_constraints() + 2);
  std::vector<double> lower(m), upper(m), g(m), g_bare(bare->num_constraints());
  nlp->ConstraintBounds(lower.data(), upper.data());
  for (int r = 0; r < m; ++r) {
    EXPECT_EQ(upper[r], 0.0) << r;
    EXPECT_EQ(lower[r], r >= nlp->EndRow(1) ? -1e19 : 0.0) << r;
  }
  const std::vector<double> x = TestPoint(*nlp);
  nlp->Constraints(x.data(), g.data());
  bare->Constraints(x.data(), g_bare.data());
  for (int r = 0; r < bare->num_constraints(); ++r) EXPECT_EQ(g[r], g_bare[r]) << r;
  const double* end0 = x.data() + nlp->StateIndex(0, 4);
  EXPECT_NEAR(g[nlp->EndRow(0)], end0[0] - 5.0, 1e-15);
  EXPECT_NEAR(g[nlp->EndRow(0) + 1], WrapAngle(end0[2] - DegToRad(179.0)), 1e-15);
  const double* end1 = x.data() + nlp->StateIndex(1, 3);
  const double distance = std::hypot(end1[0] - 2.0, end1[1] - 8.0);
  EXPECT_NEAR(g[nlp->EndRow(1)], (distance * distance - 1.5 * 1.5) / 3.0, 1e-12);
  // Multipliers map back row by row.
  std::vector<double> lambda(m);
  for (int r = 0; r < m; ++r) lambda[r] = r + 1.0;
  const EndMultipliers<PlanarUav> mult = nlp->Multipliers(lambda.data());
  EXPECT_EQ(mult.equal[0], State(nlp->EndRow(0) + 1.0, 0.0, nlp->EndRow(0) + 2.0));
  EXPECT_EQ(mult.equal[1], State::Zero());
  ASSERT_EQ(mult.within[1].size(), 2u);
  EXPECT_EQ(mult.within[1][1], nlp->EndRow(1) + 2.0);
  EXPECT_TRUE(mult.within[0].empty());
}

// The path rows: after every other row (the end rows unchanged), PathInequalityCount(j) per node
// k = 1..N_j, bounded above by 0, their values c_i(x_{j,k}), their multipliers mapped back.
TEST_P(PeerTranscriptionModes, PathConstraintRows) {
  const EndConstraints<PlanarUav> constraints = PathConstraints();
  auto ends = PlanarUavTranscription::Create(SmallProblem(GetParam()), SmallConstraints());
  auto nlp = PlanarUavTranscription::Create(SmallProblem(GetParam()), constraints);
  ASSERT_TRUE(ends.ok() && nlp.ok());
  const int m = nlp->num_constraints();
  const int m_ends = ends->num_constraints();
  ASSERT_EQ(m, m_ends + 4 * 2 + 3 * 1);
  EXPECT_EQ(nlp->PathInequalityCount(0), 2);
  EXPECT_EQ(nlp->PathInequalityCount(1), 1);
  EXPECT_EQ(nlp->PathRow(0, 1), m_ends);
  EXPECT_EQ(nlp->PathRow(0, 4), m_ends + 6);
  EXPECT_EQ(nlp->PathRow(1, 1), m_ends + 8);
  EXPECT_EQ(nlp->PathRow(1, 3), m_ends + 10);
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(nlp->EndRow(j), ends->EndRow(j));
    EXPECT_EQ(nlp->InequalityCount(j), ends->InequalityCount(j));
  }
  std::vector<double> lower(m), upper(m), g(m), g_ends(m_ends);
  nlp->ConstraintBounds(lower.data(), upper.data());
  for (int r = m_ends; r < m; ++r) {
    EXPECT_EQ(upper[r], 0.0) << r;
    EXPECT_EQ(lower[r], -1e19) << r;
  }
  const std::vector<double> x = TestPoint(*nlp);
  nlp->Constraints(x.data(), g.data());
  ends->Constraints(x.data(), g_ends.data());
  for (int r = 0; r < m_ends; ++r) EXPECT_EQ(g[r], g_ends[r]) << r;
  const int steps[2] = {4, 3};
  for (int j = 0; j < 2; ++j) {
    for (int k = 1; k <= steps[j]; ++k) {
      const double* s = x.data() + nlp->StateIndex(j, k);
      const State state(s[0], s[1], s[2]);
      for (int i = 0; i < nlp->PathInequalityCount(j); ++i) {
        EXPECT_EQ(g[nlp->PathRow(j, k) + i],
                  constraints.along[j][i]->Evaluate(state, nullptr, nullptr))
            << j << " " << k << " " << i;
      }
    }
  }
  // Segment 0's second inequality is the 1 m keep-out circle around (-2, 5).
  const double* s = x.data() + nlp->StateIndex(0, 2);
  EXPECT_NEAR(g[nlp->PathRow(0, 2) + 1], 1.0 - std::hypot(s[0] + 2.0, s[1] - 5.0), 1e-12);
  std::vector<double> lambda(m);
  for (int r = 0; r < m; ++r) lambda[r] = r + 1.0;
  // Core's layout: along[j][(k - 1) * n + i].
  const EndMultipliers<PlanarUav> mult = nlp->Multipliers(lambda.data());
  ASSERT_EQ(mult.along.size(), 2u);
  ASSERT_EQ(mult.along[0].size(), 4u * 2);
  ASSERT_EQ(mult.along[1].size(), 3u * 1);
  EXPECT_EQ(mult.along[0][2 * 2 + 0], m_ends + 5.0);  // node 3, the fence
  EXPECT_EQ(mult.along[0][2 * 2 + 1], m_ends + 6.0);  // node 3, the keep-out circle
  EXPECT_EQ(mult.along[1][2], m_ends + 11.0);         // node 3
  // The end multipliers are the end rows' still.
  EXPECT_EQ(mult.within[1][1], nlp->EndRow(1) + 2.0);
  // No path inequalities: no path multipliers.
  const EndMultipliers<PlanarUav> none = ends->Multipliers(lambda.data());
  ASSERT_EQ(none.along.size(), 2u);
  for (const auto& segment : none.along) EXPECT_TRUE(segment.empty());
}

// The straight-line start: positions evenly along each chord, headings along it, zero controls,
// durations chord / speed within the bounds, the fixed states at their bounds.
TEST_P(PeerTranscriptionModes, StraightLinePointFollowsTheChords) {
  Problem<PlanarUav> problem = SmallProblem(GetParam());
  problem.segments[1].min_duration_s = 4.0;  // the 6.7 m chord's 3.95 s at 1.7 m/s is clamped
  auto nlp = PlanarUavTranscription::Create(problem);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  std::vector<double> x(nlp->num_variables()), lower(x.size()), upper(x.size());
  nlp->StraightLinePoint(x.data());
  nlp->VariableBounds(lower.data(), upper.data());
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_LE(lower[i], x[i]) << i;
    EXPECT_LE(x[i], upper[i]) << i;
  }
  const double from[2][2] = {{0.5, -1.0}, {5.0, 3.0}};
  const double to[2][2] = {{5.0, 3.0}, {2.0, 8.0}};
  const int steps[2] = {4, 3};
  for (int j = 0; j < 2; ++j) {
    const double dx = to[j][0] - from[j][0], dy = to[j][1] - from[j][1];
    const double length = std::hypot(dx, dy);
    EXPECT_NEAR(x[nlp->DurationIndex(j)], std::max(length / 1.7, j == 1 ? 4.0 : 5.0), 1e-12);
    const bool fixed = j == 0 || GetParam() == ShootingMode::kPinnedAtWaypoints;
    for (int k = fixed ? 1 : 0; k <= steps[j]; ++k) {
      const double* s = x.data() + nlp->StateIndex(j, k);
      EXPECT_NEAR(s[0], from[j][0] + dx * k / steps[j], 1e-12) << j << " " << k;
      EXPECT_NEAR(s[1], from[j][1] + dy * k / steps[j], 1e-12) << j << " " << k;
      EXPECT_NEAR(WrapAngle(s[2] - std::atan2(dy, dx)), 0.0, 1e-12) << j << " " << k;
      if (k < steps[j]) {
        EXPECT_EQ(x[nlp->ControlIndex(j, k)], 0.0);
      }
    }
  }
  EXPECT_EQ(x[nlp->StateIndex(0, 0) + 2], 0.3);
}

TEST(PeerTranscription, RejectsBadConstraints) {
  const Problem<PlanarUav> problem = SmallProblem();
  EndConstraints<PlanarUav> constraints = SmallConstraints();
  constraints.equal.pop_back();
  EXPECT_NE(PlanarUavTranscription::Create(problem, constraints)
                .status()
                .message()
                .find("constraints.equal"),
            std::string::npos);
  constraints = SmallConstraints();
  constraints.equal[1][1] = 0.5;
  EXPECT_NE(PlanarUavTranscription::Create(problem, constraints)
                .status()
                .message()
                .find("constraints.equal[1][1]"),
            std::string::npos);
  constraints = SmallConstraints();
  constraints.within[1][0] = nullptr;
  EXPECT_NE(PlanarUavTranscription::Create(problem, constraints)
                .status()
                .message()
                .find("constraints.within[1][0]"),
            std::string::npos);
  EXPECT_FALSE(SolveWithIpopt(problem, constraints, IpoptPeerOptions()).ok());
  constraints = PathConstraints();
  constraints.along.push_back({});
  absl::Status status = PlanarUavTranscription::Create(problem, constraints).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("constraints.along"), std::string::npos) << status;
  constraints = PathConstraints();
  constraints.along[0][1] = nullptr;
  status = PlanarUavTranscription::Create(problem, constraints).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("constraints.along[0][1]"), std::string::npos) << status;
  EXPECT_FALSE(SolveWithIpopt(problem, constraints, IpoptPeerOptions()).ok());
  constraints = PathConstraints();
  constraints.along[1].clear();  // an empty entry: no path inequalities on that segment
  EXPECT_TRUE(PlanarUavTranscription::Create(problem, constraints).ok());
  Problem<PlanarUav> with_cost = problem;
  internal::InequalityTerms<PlanarUav> terms;
  with_cost.segments[1].end_cost = &terms;
  EXPECT_NE(
      PlanarUavTranscription::Create(with_cost).status().message().find("segments[1].end_cost"),
      std::string::npos);
  Problem<PlanarUav> with_path_cost = problem;
  internal::PathTerms<PlanarUav> path_terms;
  with_path_cost.segments[0].path_cost = &path_terms;
  EXPECT_NE(PlanarUavTranscription::Create(with_path_cost)
                .status()
                .message()
                .find("segments[0].path_cost"),
            std::string::npos);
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
  options = IpoptPeerOptions();
  options.bound_relax_factor = -1e-8;
  result = SolveWithIpopt(SmallProblem(), options);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("bound_relax_factor"), std::string::npos);
}

// The Dubins airplane's transcription (4 states, z last; 2 controls, the climb rate second) in a
// wind: SmallProblem lifted, with uneven weights and bounds on z and w, so that every altitude
// term (z's defects, w's cost and its duration coupling, z's end weight, mask and multiplier) and
// the wind in the defects' duration column are exercised.
using AirplaneState = DubinsAirplane::State;

Problem<DubinsAirplane> SmallAirplaneProblem(ShootingMode shooting) {
  Problem<DubinsAirplane> problem;
  problem.shooting = shooting;
  problem.model.speed_m_s = 1.7;
  problem.model.wind_x_m_s = 0.3;
  problem.model.wind_y_m_s = -0.5;
  problem.start = AirplaneState(0.5, -1.0, 0.3, 2.0);
  problem.control_weight << 0.8, 1.3;
  problem.state_weight = AirplaneState(0.3, 0.2, 0.5, 0.4);
  problem.control_min << -0.6, -0.8;
  problem.control_max << 0.7, 1.1;
  Segment<DubinsAirplane> first;
  first.steps = 4;
  first.target = AirplaneState(5.0, 3.0, DegToRad(179.0), 6.0);
  first.endpoint_weight = AirplaneState(20.0, 15.0, 7.0, 12.0);
  first.initial_duration_s = 6.0;
  Segment<DubinsAirplane> second = first;
  second.steps = 3;
  second.target = AirplaneState(2.0, 8.0, DegToRad(-100.0), 1.0);
  second.initial_duration_s = 9.0;
  second.endpoint_multiplier = AirplaneState(0.4, -0.3, 0.2, -0.25);
  problem.segments = {first, second};
  problem.time_weight = 0.37;
  return problem;
}

// A full 4x4 Hessian, z coupled to every other component.
class SkewedInAltitude final : public Inequality<DubinsAirplane> {
 public:
  double Evaluate(const AirplaneState& x, AirplaneState* gradient,
                  DubinsAirplane::StateMatrix* hessian) const override {
    const double s = std::sin(x[2]), c = std::cos(x[2]);
    if (gradient != nullptr) {
      *gradient = AirplaneState(0.3 * x[1] + s + 0.1 * x[3], 0.3 * x[0] + 0.2 * x[2] + 0.15 * x[3],
                                c * x[0] + 0.2 * x[1] + 0.05 * x[3] * x[3],
                                0.1 * x[0] + 0.15 * x[1] + 0.1 * x[3] * x[2]);
    }
    if (hessian != nullptr) {
      *hessian << 0.0, 0.3, c, 0.1,       //
          0.3, 0.0, 0.2, 0.15,            //
          c, 0.2, -s * x[0], 0.1 * x[3],  //
          0.1, 0.15, 0.1 * x[3], 0.1 * x[2];
    }
    return 0.3 * x[0] * x[1] + s * x[0] + 0.2 * x[1] * x[2] + 0.1 * x[3] * x[0] +
           0.15 * x[3] * x[1] + 0.05 * x[3] * x[3] * x[2] - 2.0;
  }
};

// Segment 0: x, heading and z hard; segment 1 within 1.5 m of its target (horizontally) and the
// skewed inequality. Path: a fence and a keep-out circle on segment 0's nodes (they read x and y
// only, as the zones do), the skewed inequality on segment 1's.
EndConstraints<DubinsAirplane> AirplaneConstraints(ConstraintSet set) {
  static const WithinRadius<DubinsAirplane> radius(Eigen::Vector2d(2.0, 8.0), 1.5);
  static const WithinRadius<DubinsAirplane> fence(Eigen::Vector2d(3.0, 4.0), 9.0);
  static const OutsideCircle<DubinsAirplane> zone(Eigen::Vector2d(-2.0, 5.0), 1.0);
  static const SkewedInAltitude skewed;
  EndConstraints<DubinsAirplane> constraints;
  if (set == ConstraintSet::kNone) return constraints;
  constraints.equal = {AirplaneState(1.0, 0.0, 1.0, 1.0), AirplaneState::Zero()};
  constraints.within = {{}, {&radius, &skewed}};
  if (set == ConstraintSet::kEndAndPath) constraints.along = {{&fence, &zone}, {&skewed}};
  return constraints;
}

class PeerAirplaneTranscriptionDerivatives
    : public ::testing::TestWithParam<std::tuple<ShootingMode, ConstraintSet>> {
 protected:
  Problem<DubinsAirplane> TestProblem() const {
    return SmallAirplaneProblem(std::get<0>(GetParam()));
  }
  EndConstraints<DubinsAirplane> TestConstraints() const {
    return AirplaneConstraints(std::get<1>(GetParam()));
  }
  absl::StatusOr<AirplaneTranscription> Nlp() const {
    return AirplaneTranscription::Create(TestProblem(), TestConstraints());
  }
};

INSTANTIATE_TEST_SUITE_P(ShootingAndConstraints, PeerAirplaneTranscriptionDerivatives,
                         ::testing::Combine(::testing::Values(ShootingMode::kPinnedAtWaypoints,
                                                              ShootingMode::kContinuous),
                                            ::testing::Values(ConstraintSet::kNone,
                                                              ConstraintSet::kEnd,
                                                              ConstraintSet::kEndAndPath)));

TEST_P(PeerAirplaneTranscriptionDerivatives, GradientMatchesFiniteDifferences) {
  auto nlp = Nlp();
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ExpectGradientMatchesFiniteDifferences(*nlp);
}

TEST_P(PeerAirplaneTranscriptionDerivatives, JacobianMatchesFiniteDifferences) {
  auto nlp = Nlp();
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ExpectJacobianMatchesFiniteDifferences(*nlp);
}

TEST_P(PeerAirplaneTranscriptionDerivatives, LagrangianHessianMatchesFiniteDifferences) {
  auto nlp = Nlp();
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ExpectLagrangianHessianMatchesFiniteDifferences(*nlp);
}

TEST_P(PeerAirplaneTranscriptionDerivatives, IpoptDerivativeCheckerFindsNoErrors) {
  ExpectIpoptDerivativeCheckerFindsNoErrors(
      TestProblem(), TestConstraints(),
      ::testing::TempDir() + "peer_airplane_derivative_check_" +
          std::to_string(static_cast<int>(std::get<0>(GetParam()))) + "_" +
          std::to_string(static_cast<int>(std::get<1>(GetParam()))) + ".txt");
}

// The layout and the defects against their definitions: 4 states and 2 controls a node, the
// Euler defects with the wind (x' = V cos psi + w_x, y' = V sin psi + w_y, psi' = a_y / V,
// z' = w), the climb rate's bounds from the control box's second row, z's end row.
TEST(PeerAirplaneTranscription, LayoutBoundsAndDefects) {
  const Problem<DubinsAirplane> problem = SmallAirplaneProblem(ShootingMode::kContinuous);
  auto nlp = AirplaneTranscription::Create(problem, AirplaneConstraints(ConstraintSet::kEnd));
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  EXPECT_EQ(nlp->num_variables(), (4 * 5 + 2 * 4 + 1) + (4 * 4 + 2 * 3 + 1));
  EXPECT_EQ(nlp->ControlIndex(0, 1), 4 * 5 + 2);
  EXPECT_EQ(nlp->DurationIndex(0), 4 * 5 + 2 * 4);
  EXPECT_EQ(nlp->StateIndex(1, 0), 4 * 5 + 2 * 4 + 1);
  EXPECT_EQ(nlp->EqualityCount(0), 3);
  // Defects 4 * 7, links 4, end rows 3 + 2.
  EXPECT_EQ(nlp->num_constraints(), 4 * 7 + 4 + 3 + 2);
  std::vector<double> lower(nlp->num_variables()), upper(lower.size());
  nlp->VariableBounds(lower.data(), upper.data());
  EXPECT_EQ(lower[nlp->ControlIndex(1, 2) + 1], -0.8);
  EXPECT_EQ(upper[nlp->ControlIndex(1, 2) + 1], 1.1);
  EXPECT_EQ(lower[nlp->ControlIndex(1, 2)], -0.6);
  EXPECT_EQ(lower[nlp->StateIndex(0, 0) + 3], 2.0);
  EXPECT_EQ(upper[nlp->StateIndex(0, 0) + 3], 2.0);
  EXPECT_LT(lower[nlp->StateIndex(1, 0) + 3], upper[nlp->StateIndex(1, 0) + 3]);
  const std::vector<double> x = TestPoint(*nlp);
  std::vector<double> g(nlp->num_constraints());
  nlp->Constraints(x.data(), g.data());
  const double v = 1.7, dt_s = x[nlp->DurationIndex(1)] / 3;
  const double* s = x.data() + nlp->StateIndex(1, 1);
  const double* next = x.data() + nlp->StateIndex(1, 2);
  const double* u = x.data() + nlp->ControlIndex(1, 1);
  const double* defect = g.data() + 4 * 4 + 4 * 1;  // segment 1's defects after segment 0's
  EXPECT_NEAR(defect[0], next[0] - s[0] - dt_s * (v * std::cos(s[2]) + 0.3), 1e-14);
  EXPECT_NEAR(defect[1], next[1] - s[1] - dt_s * (v * std::sin(s[2]) - 0.5), 1e-14);
  EXPECT_NEAR(defect[2], next[2] - s[2] - dt_s * u[0] / v, 1e-14);
  EXPECT_NEAR(defect[3], next[3] - s[3] - dt_s * u[1], 1e-14);
  // Segment 0's end rows: x, heading (wrapped) and z.
  const double* end0 = x.data() + nlp->StateIndex(0, 4);
  EXPECT_NEAR(g[nlp->EndRow(0)], end0[0] - 5.0, 1e-15);
  EXPECT_NEAR(g[nlp->EndRow(0) + 1], WrapAngle(end0[2] - DegToRad(179.0)), 1e-15);
  EXPECT_NEAR(g[nlp->EndRow(0) + 2], end0[3] - 6.0, 1e-15);
  std::vector<double> lambda(nlp->num_constraints());
  for (size_t r = 0; r < lambda.size(); ++r) lambda[r] = r + 1.0;
  const EndMultipliers<DubinsAirplane> mult = nlp->Multipliers(lambda.data());
  EXPECT_EQ(mult.equal[0],
            AirplaneState(nlp->EndRow(0) + 1.0, 0.0, nlp->EndRow(0) + 2.0, nlp->EndRow(0) + 3.0));
}

// The straight line climbs evenly to each target's altitude, at the climb rate that takes.
TEST(PeerAirplaneTranscription, StraightLinePointClimbs) {
  const Problem<DubinsAirplane> problem = SmallAirplaneProblem(ShootingMode::kPinnedAtWaypoints);
  auto nlp = AirplaneTranscription::Create(problem);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  std::vector<double> x(nlp->num_variables());
  nlp->StraightLinePoint(x.data());
  const double from_z[2] = {2.0, 6.0}, to_z[2] = {6.0, 1.0};
  const int steps[2] = {4, 3};
  for (int j = 0; j < 2; ++j) {
    const double climb_m_s =
        std::clamp((to_z[j] - from_z[j]) / x[nlp->DurationIndex(j)], -0.8, 1.1);
    for (int k = 0; k <= steps[j]; ++k) {
      EXPECT_NEAR(x[nlp->StateIndex(j, k) + 3], from_z[j] + (to_z[j] - from_z[j]) * k / steps[j],
                  1e-12)
          << j << " " << k;
      if (k < steps[j]) {
        EXPECT_EQ(x[nlp->ControlIndex(j, k)], 0.0);
        EXPECT_NEAR(x[nlp->ControlIndex(j, k) + 1], climb_m_s, 1e-15);
      }
    }
  }
}

// The airplane's problems and options are refused as the planar ones: by core's rules (a climb
// rate's bounds crossed) and the peer's own.
TEST(PeerAirplaneTranscription, RejectsBadProblemsAndOptions) {
  Problem<DubinsAirplane> problem = SmallAirplaneProblem(ShootingMode::kPinnedAtWaypoints);
  EXPECT_TRUE(AirplaneTranscription::Create(problem).ok());
  problem.control_min[1] = 2.0;  // above control_max[1]
  const absl::Status status = AirplaneTranscription::Create(problem).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("control_min"), std::string::npos) << status;
  EXPECT_FALSE(SolveWithIpopt(problem, IpoptPeerOptions()).ok());
  IpoptPeerOptions options;
  options.bound_relax_factor = -1e-8;
  auto result = SolveWithIpopt(SmallAirplaneProblem(ShootingMode::kPinnedAtWaypoints), options);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("bound_relax_factor"), std::string::npos);
}

}  // namespace
}  // namespace mspddp::peer
