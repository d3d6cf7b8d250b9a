// A linear-quadratic problem: DDP's first step is the exact minimiser, so the solver must converge
// after one iteration to the solution of an independent discrete Riccati recursion.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/solver_impl.h"

namespace mspddp {
namespace {

// A double integrator with a damping term, xdot = A x + B u: linear, so all Hessians vanish.
struct LinearModel {
  static constexpr int kStateDim = 2;
  static constexpr int kControlDim = 1;
  using State = Eigen::Vector2d;
  using Control = Eigen::Matrix<double, 1, 1>;
  using StateMatrix = Eigen::Matrix2d;
  using InputMatrix = Eigen::Vector2d;
  using ControlMatrix = Eigen::Matrix<double, 1, 1>;
  StateMatrix a = (StateMatrix() << 0.0, 1.0, -0.5, -0.2).finished();
  InputMatrix b = InputMatrix(0.0, 1.0);

  State Derivative(const State& x, const Control& u) const { return a * x + b * u; }
  void Jacobians(const State&, const Control&, const State&, StateMatrix* f_x,
                 InputMatrix* f_u) const {
    *f_x = a;
    *f_u = b;
  }
  void AddHessianContraction(const State&, const Control&, const State&, const State&, StateMatrix*,
                             InputMatrix*, ControlMatrix*) const {}
  Control SteadyTurnControl(const State&, const State&, double, int) const {
    return Control::Zero();
  }
  State Difference(const State& x, const State& y) const { return x - y; }
};

Problem<LinearModel> LqProblem() {
  Problem<LinearModel> problem;
  problem.start = LinearModel::State(2.0, -1.0);
  problem.control_weight << 0.3;
  problem.state_weight = LinearModel::State(1.0, 0.5);
  Segment<LinearModel> segment;
  segment.steps = 50;
  segment.target.setZero();
  segment.endpoint_weight = LinearModel::State(30.0, 10.0);
  segment.initial_duration_s = 5.0;
  segment.duration_free = false;
  problem.segments.push_back(segment);
  return problem;
}

TEST(LinearQuadraticTest, ConvergesInOneIterationToTheRiccatiSolution) {
  const Problem<LinearModel> problem = LqProblem();
  const Segment<LinearModel>& segment = problem.segments[0];
  const double dt_s = segment.initial_duration_s / segment.steps;

  // Independent truth: the discrete Riccati recursion for x+ = Ad x + Bd u and the cost
  // sum 1/2 (x^T Q x + u^T R u) dt + 1/2 x_N^T W x_N.
  const Eigen::Matrix2d ad = Eigen::Matrix2d::Identity() + problem.model.a * dt_s;
  const Eigen::Vector2d bd = problem.model.b * dt_s;
  const Eigen::Matrix2d q = problem.state_weight.asDiagonal() * dt_s;
  const double r = problem.control_weight[0] * dt_s;
  Eigen::Matrix2d p = segment.endpoint_weight.asDiagonal();
  std::vector<Eigen::RowVector2d> gains(segment.steps);
  for (int k = segment.steps - 1; k >= 0; --k) {
    const double h = r + bd.dot(p * bd);
    gains[k] = (bd.transpose() * p * ad) / h;
    p = q + ad.transpose() * p * (ad - bd * gains[k]);
  }
  const double riccati_cost = 0.5 * problem.start.dot(p * problem.start);

  SolveOptions options;
  options.state_regularization = 0.0;  // regularisation would perturb the exact Newton step
  options.duration_regularization = 0.0;
  options.min_regularization = 0.0;
  options.tolerance = 1e-9;
  Solver<LinearModel> solver;
  absl::StatusOr<Result<LinearModel>> result = solver.Solve(problem, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->status, SolveStatus::kConverged) << result->message;
  EXPECT_EQ(result->iterations, 1);
  EXPECT_NEAR(result->cost, riccati_cost, 1e-10 * riccati_cost);

  Eigen::Vector2d x = problem.start;
  for (int k = 0; k < segment.steps; ++k) {
    const double u = -gains[k].dot(x);
    ASSERT_NEAR(result->controls[k][0], u, 1e-9) << "step " << k;
    ASSERT_LT((result->states[k] - x).norm(), 1e-9) << "step " << k;
    x = ad * x + bd * u;
  }
}

TEST(LinearQuadraticTest, GaussNewtonAndFullDdpAgreeOnLinearDynamics) {
  SolveOptions options;
  options.tolerance = 1e-9;
  Solver<LinearModel> solver;
  const Result<LinearModel> full = solver.Solve(LqProblem(), options).value();
  options.curvature = DynamicsCurvature::kGaussNewton;
  const Result<LinearModel> gauss_newton = solver.Solve(LqProblem(), options).value();
  EXPECT_NEAR(full.cost, gauss_newton.cost, 1e-12);
}

}  // namespace
}  // namespace mspddp
