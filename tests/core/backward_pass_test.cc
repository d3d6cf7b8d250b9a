// The backward pass as a unit (core/ddp/backward_pass.h): one step's Q expansion against central
// finite differences of the step's cost-to-go, rolled out through the model's Euler step; and the
// value one step earlier against the closed-form minimisation over the control.
#include "core/ddp/backward_pass.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/planar_uav.h"

namespace mspddp::ddp {
namespace {

using State = PlanarUav::State;
using Control = PlanarUav::Control;
using Value = ValueExpansion<PlanarUav>;
constexpr int kNx = 3, kNz = kNx + 1 + 1;  // z = (dx, du, dtheta)
using Vector = Eigen::Matrix<double, kNz, 1>;
using Matrix = Eigen::Matrix<double, kNz, kNz>;

struct StepCase {
  Problem<PlanarUav> problem;
  State x;
  Control u;
  double theta_s = 0.0;
  int steps = 0;
  Value next;
};

StepCase RandomCase(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  StepCase c;
  c.problem.model.speed_m_s = 2.0 + unit(rng);
  c.problem.control_weight = Control(1.5 + unit(rng));
  c.problem.state_weight = State(0.3, 0.2, 0.5) * (seed % 2);  // with and without a state cost
  Segment<PlanarUav> segment;
  segment.target = State(3.0 * unit(rng), 3.0 * unit(rng), unit(rng));
  c.problem.segments.push_back(segment);
  c.x = State(unit(rng), unit(rng), 3.0 * unit(rng));
  c.u = Control(unit(rng));
  c.theta_s = 10.0 + 5.0 * unit(rng);
  c.steps = 20;
  c.next.s = State(unit(rng), unit(rng), unit(rng));
  const Eigen::Matrix3d a = Eigen::Matrix3d::Random();
  c.next.S = a * a.transpose() + Eigen::Matrix3d::Identity();
  c.next.M << unit(rng), unit(rng), unit(rng);
  c.next.g = unit(rng);
  c.next.G = 2.0 + unit(rng);
  return c;
}

// The step's cost-to-go at (x + dx, u + du, theta + dtheta): the running cost over the step plus
// the next value at the step's end, relative to the nominal end.
double CostToGo(const StepCase& c, const Vector& z) {
  const PlanarUav& model = c.problem.model;
  const State x = c.x + z.head<kNx>();
  const Control u = c.u + z.segment<1>(kNx);
  const double dtheta = z[kNx + 1];
  const double dt = (c.theta_s + dtheta) / c.steps, dt0 = c.theta_s / c.steps;
  const State end = x + model.Derivative(x, u) * dt;
  const State end0 = c.x + model.Derivative(c.x, c.u) * dt0;
  const State d = model.Difference(end, end0);
  const State e = model.Difference(x, c.problem.segments[0].target);
  const double running = 0.5 *
                         (u.dot(c.problem.control_weight.cwiseProduct(u)) +
                          e.dot(c.problem.state_weight.cwiseProduct(e))) *
                         dt;
  const Value& v = c.next;
  return running + v.s.dot(d) + 0.5 * d.dot(v.S * d) + dtheta * v.M.dot(d) + v.g * dtheta +
         0.5 * v.G * dtheta * dtheta;
}

template <class LinearStep>
QExpansion<PlanarUav> Expand(const StepCase& c, bool second_order) {
  const double dt = c.theta_s / c.steps;
  LinearStep step(c.problem.model, dt);
  const State xdot = c.problem.model.Derivative(c.x, c.u);
  step.Linearize(c.x, c.u, xdot);
  return ExpandStep(c.problem, c.problem.segments[0], step, c.x, c.u, xdot, c.next, dt,
                    1.0 / c.steps, second_order);
}

Vector Gradient(const QExpansion<PlanarUav>& q) {
  Vector g;
  g << q.Qx, q.Qu, q.Qtheta;
  return g;
}

Matrix Hessian(const QExpansion<PlanarUav>& q) {
  Matrix h;
  h.topLeftCorner<3, 3>() = q.Qxx;
  h.block<1, 3>(3, 0) = q.Qux;
  h.block<3, 1>(0, 3) = q.Qux.transpose();
  h(3, 3) = q.Quu(0, 0);
  h.block<3, 1>(0, 4) = q.Qxtheta;
  h.block<1, 3>(4, 0) = q.Qxtheta.transpose();
  h(3, 4) = h(4, 3) = q.Qutheta[0];
  h(4, 4) = q.Qthetatheta;
  return h;
}

// StepBack's outputs for one step.
struct StepBackOut {
  absl::Status status;
  Control k;
  SegmentPass<PlanarUav>::Gain K;
  Control K_theta;
  Value value;
  ExpectedDecrease expected;
};

StepBackOut RunStepBack(const StepCase& c, const QExpansion<PlanarUav>& q, double rho) {
  BoxQp<1> qp;
  StepBackOut out;
  out.status = StepBack(c.problem, q, c.u, rho, &qp, &out.k, &out.K, &out.K_theta, &out.value,
                        &out.expected);
  return out;
}

Vector FiniteGradient(const StepCase& c) {
  const double h = 1e-6;
  Vector g;
  for (int i = 0; i < kNz; ++i) {
    Vector e = Vector::Zero();
    e[i] = h;
    g[i] = (CostToGo(c, e) - CostToGo(c, -e)) / (2 * h);
  }
  return g;
}

Matrix FiniteHessian(const StepCase& c) {
  const double h = 1e-4;
  Matrix H;
  for (int i = 0; i < kNz; ++i) {
    for (int j = 0; j < kNz; ++j) {
      Vector a = Vector::Zero(), b = Vector::Zero();
      a[i] = h;
      b[j] = h;
      H(i, j) =
          (CostToGo(c, a + b) - CostToGo(c, a - b) - CostToGo(c, b - a) + CostToGo(c, -a - b)) /
          (4 * h * h);
    }
  }
  return H;
}

TEST(BackwardPassTest, QExpansionMatchesFiniteDifferencesOfTheCostToGo) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const StepCase c = RandomCase(seed);
    const Vector fd_gradient = FiniteGradient(c);
    const Matrix fd_hessian = FiniteHessian(c);
    // The model's sparse step and the generic dense one give the same expansion.
    for (const QExpansion<PlanarUav>& q :
         {Expand<PlanarUav::LinearStep>(c, true), Expand<DenseLinearStep<PlanarUav>>(c, true)}) {
      EXPECT_LT((Gradient(q) - fd_gradient).lpNorm<Eigen::Infinity>(),
                1e-7 * (1 + fd_gradient.norm()));
      EXPECT_LT((Hessian(q) - fd_hessian).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + fd_hessian.norm()))
          << "expansion\n"
          << Hessian(q) << "\nfinite differences\n"
          << fd_hessian;
    }
    // Gauss-Newton keeps the gradient and leaves out only the dynamics' curvature.
    const QExpansion<PlanarUav> gn = Expand<PlanarUav::LinearStep>(c, false);
    EXPECT_LT((Gradient(gn) - fd_gradient).lpNorm<Eigen::Infinity>(),
              1e-7 * (1 + fd_gradient.norm()));
    EXPECT_GT((Hessian(gn) - fd_hessian).lpNorm<Eigen::Infinity>(), 1e-3);
  }
}

// Without control limits and regularisation, the value one step earlier is Q minimised over du:
// the Schur complement of Quu, in the state and the duration together.
TEST(BackwardPassTest, StepBackMinimisesQOverTheControl) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const StepCase c = RandomCase(seed);
    const QExpansion<PlanarUav> q = Expand<PlanarUav::LinearStep>(c, true);
    ASSERT_GT(q.Quu(0, 0), 0.0);
    const StepBackOut out = RunStepBack(c, q, /*rho=*/0.0);
    ASSERT_TRUE(out.status.ok());
    const Value& value = out.value;
    const Matrix H = Hessian(q);
    const Vector g = Gradient(q);
    // Reorder to (dx, dtheta | du) and eliminate du.
    Eigen::Matrix<double, 4, 4> A;
    Eigen::Matrix<double, 4, 1> B, a;
    const int y[4] = {0, 1, 2, 4};
    for (int r = 0; r < 4; ++r) {
      a[r] = g[y[r]];
      B[r] = H(y[r], 3);
      for (int s = 0; s < 4; ++s) A(r, s) = H(y[r], y[s]);
    }
    const double quu = H(3, 3), qu = g[3];
    const Eigen::Matrix<double, 4, 4> schur = A - B * B.transpose() / quu;
    const Eigen::Matrix<double, 4, 1> grad = a - B * qu / quu;
    EXPECT_NEAR(out.k[0], -qu / quu, 1e-12);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(value.s[r], grad[r], 1e-9 * (1 + std::abs(grad[r])));
      EXPECT_NEAR(value.M[r], schur(3, r), 1e-9 * (1 + std::abs(schur(3, r))));
      for (int s = 0; s < 3; ++s) {
        EXPECT_NEAR(value.S(r, s), schur(r, s), 1e-9 * (1 + std::abs(schur(r, s))));
      }
    }
    EXPECT_NEAR(value.g, grad[3], 1e-9 * (1 + std::abs(grad[3])));
    EXPECT_NEAR(value.G, schur(3, 3), 1e-9 * (1 + std::abs(schur(3, 3))));
    EXPECT_NEAR(out.expected.linear + out.expected.quadratic, -0.5 * qu * qu / quu, 1e-12);
  }
}

// A control Hessian that is not positive definite is reported as a status, with no value.
TEST(BackwardPassTest, StepBackReportsAnIndefiniteControlHessian) {
  const StepCase c = RandomCase(3);
  QExpansion<PlanarUav> q = Expand<PlanarUav::LinearStep>(c, true);
  q.Quu(0, 0) = -1.0;
  const StepBackOut out = RunStepBack(c, q, /*rho=*/0.5);
  EXPECT_EQ(out.status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(out.expected.linear, 0.0);
}

}  // namespace
}  // namespace mspddp::ddp
