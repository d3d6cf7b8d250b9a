#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>

namespace mspddp {

// min 1/2 x^T H x + q^T x  s.t. lo <= x <= hi, by projected Newton (Tassa et al., "Control-limited
// differential dynamic programming", 2014). The clamped set decides which controls the feedback
// gains may move: the solution's free-subspace inverse of H is returned with clamped rows and
// columns zero, so that K = -free_inverse * Q_ux leaves clamped controls alone.
template <int N>
struct BoxQp {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  Vector x = Vector::Zero();
  Matrix free_inverse = Matrix::Zero();
  int clamped_count = 0;

  // False when H restricted to the free set is not positive definite.
  bool Solve(const Matrix& h, const Vector& q, const Vector& lo, const Vector& hi) {
    if constexpr (N == 1) return SolveScalar(h(0, 0), q[0], lo[0], hi[0]);
    x = Vector::Zero().cwiseMax(lo).cwiseMin(hi);
    Eigen::LLT<Matrix> llt;
    Eigen::Matrix<bool, N, 1> clamped;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
      const Vector gradient = q + h * x;
      MarkClamped(gradient, lo, hi, &clamped);
      if (!Factor(h, clamped, &llt)) return false;
      Vector free_gradient = gradient;
      for (int i = 0; i < N; ++i) {
        if (clamped[i]) free_gradient[i] = 0.0;
      }
      if (free_gradient.template lpNorm<Eigen::Infinity>() < 1e-13) break;
      if (!LineSearch(h, q, lo, hi, -llt.solve(free_gradient), gradient)) break;
    }
    MarkClamped(q + h * x, lo, hi, &clamped);
    if (!Factor(h, clamped, &llt)) return false;
    free_inverse = llt.solve(Matrix::Identity());
    clamped_count = 0;
    for (int i = 0; i < N; ++i) {
      if (!clamped[i]) continue;
      ++clamped_count;
      free_inverse.row(i).setZero();
      free_inverse.col(i).setZero();
    }
    return true;
  }

 private:
  static constexpr int kMaxIterations = 50;

  // One control: the unconstrained minimiser, clamped; no feedback where it is clamped.
  bool SolveScalar(double h, double q, double lo, double hi) {
    if (!(h > 0.0)) return false;
    const double unconstrained = -q / h;
    x[0] = std::clamp(unconstrained, lo, hi);
    const bool clamped = x[0] != unconstrained;
    clamped_count = clamped ? 1 : 0;
    free_inverse(0, 0) = clamped ? 0.0 : 1.0 / h;
    return true;
  }

  // A bound is active only where x sits on it and the gradient pushes outward.
  void MarkClamped(const Vector& gradient, const Vector& lo, const Vector& hi,
                   Eigen::Matrix<bool, N, 1>* clamped) const {
    for (int i = 0; i < N; ++i) {
      (*clamped)[i] = (x[i] <= lo[i] && gradient[i] > 0.0) || (x[i] >= hi[i] && gradient[i] < 0.0);
    }
  }

  // H with the clamped rows and columns replaced by the identity: block diagonal, so its inverse
  // holds the free block's inverse.
  static bool Factor(const Matrix& h, const Eigen::Matrix<bool, N, 1>& clamped,
                     Eigen::LLT<Matrix>* llt) {
    Matrix masked = h;
    for (int i = 0; i < N; ++i) {
      if (!clamped[i]) continue;
      masked.row(i).setZero();
      masked.col(i).setZero();
      masked(i, i) = 1.0;
    }
    llt->compute(masked);
    return llt->info() == Eigen::Success;
  }

  double Objective(const Matrix& h, const Vector& q, const Vector& v) const {
    return 0.5 * v.dot(h * v) + q.dot(v);
  }

  // Armijo search along the projected arc; false when no progress is possible.
  bool LineSearch(const Matrix& h, const Vector& q, const Vector& lo, const Vector& hi,
                  const Vector& direction, const Vector& gradient) {
    const double value = Objective(h, q, x);
    double step = 1.0;
    for (int trial = 0; trial < 30; ++trial, step *= 0.5) {
      const Vector candidate = (x + step * direction).cwiseMax(lo).cwiseMin(hi);
      if (Objective(h, q, candidate) <= value + 1e-4 * gradient.dot(candidate - x)) {
        const bool moved = (candidate - x).template lpNorm<Eigen::Infinity>() > 1e-15;
        x = candidate;
        return moved;
      }
    }
    return false;
  }
};

}  // namespace mspddp
