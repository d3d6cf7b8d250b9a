// The planar UAV's analytic derivatives against central finite differences, including the
// discrete step's derivative in the segment duration (f_theta = F / N).
#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/planar_uav.h"

namespace mspddp {
namespace {

using State = PlanarUav::State;
using Control = PlanarUav::Control;
constexpr double kStep = 1e-6;

// Forward Euler over one of N steps of a segment of duration theta (eq. 7).
State EulerStep(const PlanarUav& model, const State& x, const Control& u, double theta_s, int n) {
  return x + model.Derivative(x, u) * theta_s / n;
}

class PlanarUavTest : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(PlanarUavTest, JacobiansMatchFiniteDifferences) {
  PlanarUav model;
  model.speed_m_s = std::get<0>(GetParam());
  const State x(3.0, -2.0, std::get<1>(GetParam()));
  const Control u(std::get<2>(GetParam()));
  PlanarUav::StateMatrix f_x;
  PlanarUav::InputMatrix f_u;
  model.Jacobians(x, u, model.Derivative(x, u), &f_x, &f_u);
  for (int i = 0; i < 3; ++i) {
    State dx = State::Zero();
    dx[i] = kStep;
    const State column = (model.Derivative(x + dx, u) - model.Derivative(x - dx, u)) / (2 * kStep);
    EXPECT_LT((column - f_x.col(i)).lpNorm<Eigen::Infinity>(), 1e-8) << "F_x column " << i;
  }
  const Control du(kStep);
  const State column = (model.Derivative(x, u + du) - model.Derivative(x, u - du)) / (2 * kStep);
  EXPECT_LT((column - f_u).lpNorm<Eigen::Infinity>(), 1e-8) << "F_u";
}

TEST_P(PlanarUavTest, DurationDerivativeOfTheStepIsFOverN) {
  PlanarUav model;
  model.speed_m_s = std::get<0>(GetParam());
  const State x(1.0, 4.0, std::get<1>(GetParam()));
  const Control u(std::get<2>(GetParam()));
  const int n = 180;
  const double theta_s = 16.5;
  const State fd =
      (EulerStep(model, x, u, theta_s + kStep, n) - EulerStep(model, x, u, theta_s - kStep, n)) /
      (2 * kStep);
  const State f_theta = model.Derivative(x, u) / n;
  EXPECT_LT((fd - f_theta).lpNorm<Eigen::Infinity>(), 1e-9);
}

TEST_P(PlanarUavTest, HessianContractionMatchesFiniteDifferencesOfJacobians) {
  PlanarUav model;
  model.speed_m_s = std::get<0>(GetParam());
  const State x(0.5, 0.5, std::get<1>(GetParam()));
  const Control u(std::get<2>(GetParam()));
  const State lambda(0.7, -1.3, 2.1);
  PlanarUav::StateMatrix h_xx = PlanarUav::StateMatrix::Zero();
  PlanarUav::InputMatrix h_xu = PlanarUav::InputMatrix::Zero();
  PlanarUav::ControlMatrix h_uu = PlanarUav::ControlMatrix::Zero();
  model.AddHessianContraction(x, u, model.Derivative(x, u), lambda, &h_xx, &h_xu, &h_uu);
  // d/dx of lambda^T F_x, column by column.
  const auto gradient = [&](const State& xs, const Control& us) {
    PlanarUav::StateMatrix f_x;
    PlanarUav::InputMatrix f_u;
    model.Jacobians(xs, us, model.Derivative(xs, us), &f_x, &f_u);
    return std::pair<State, Control>(f_x.transpose() * lambda, f_u.transpose() * lambda);
  };
  for (int i = 0; i < 3; ++i) {
    State dx = State::Zero();
    dx[i] = kStep;
    const State column = (gradient(x + dx, u).first - gradient(x - dx, u).first) / (2 * kStep);
    EXPECT_LT((column - h_xx.col(i)).lpNorm<Eigen::Infinity>(), 1e-7) << "H_xx column " << i;
  }
  const Control du(kStep);
  const State h_ux = (gradient(x, u + du).first - gradient(x, u - du).first) / (2 * kStep);
  EXPECT_LT((h_ux - h_xu).lpNorm<Eigen::Infinity>(), 1e-7);
  const Control h_uu_fd = (gradient(x, u + du).second - gradient(x, u - du).second) / (2 * kStep);
  EXPECT_LT(std::abs(h_uu_fd[0] - h_uu(0, 0)), 1e-7);
}

INSTANTIATE_TEST_SUITE_P(States, PlanarUavTest,
                         ::testing::Values(std::make_tuple(1.0, 0.0, 0.0),
                                           std::make_tuple(1.0, 1.1, 0.3),
                                           std::make_tuple(2.5, -2.7, -0.5),
                                           std::make_tuple(0.4, 3.1, 0.2)));

TEST(AnglesTest, WrapsIntoHalfOpenInterval) {
  EXPECT_NEAR(WrapAngle(DegToRad(350.0)), DegToRad(-10.0), 1e-12);
  EXPECT_NEAR(WrapAngle(DegToRad(-190.0)), DegToRad(170.0), 1e-12);
  EXPECT_DOUBLE_EQ(WrapAngle(-std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(WrapAngle(std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(WrapAngle(7.0 * std::numbers::pi), std::numbers::pi, 1e-12);
}

TEST(PlanarUavDifferenceTest, HeadingOf350DegEqualsMinus10) {
  PlanarUav model;
  const State a(1.0, 2.0, DegToRad(350.0));
  const State b(1.0, 2.0, DegToRad(-10.0));
  EXPECT_LT(model.Difference(a, b).norm(), 1e-12);
  EXPECT_NEAR(model.Difference(State(0, 0, DegToRad(5)), State(0, 0, DegToRad(355)))[2],
              DegToRad(10.0), 1e-12);
}

}  // namespace
}  // namespace mspddp
