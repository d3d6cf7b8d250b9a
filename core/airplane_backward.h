#pragma once

// The backward pass over one segment (eqs. 12-17) for the Dubins airplane, in two chains: the
// horizontal states and a_y by the planar model's own pass (core/planar_backward.h), the altitude
// and the climb rate by a scalar one here. They are exact parts of the generic pass where the
// value at the segment's end does not couple z with the horizontal states (S's z row zero off its
// diagonal): z' = w is independent of (x, y, psi, a_y) and they of it, the costs are diagonal, so
// Q_uu is block diagonal, the box QP separates, and S keeps its z row zero from step to step; the
// duration's g and G gather both chains' terms. That holds in the pinned mode (each segment's end
// value is its own end cost) and for the continuous mode's last segment; elsewhere the next
// segment's duration, minimised out at the node, couples them, and the solver runs its generic
// pass (Applies). tests/core/airplane_model_test.cc compares whole solves with the generic path.

#include <vector>

#include "core/ddp/value.h"
#include "core/dubins_airplane.h"
#include "core/model_hooks.h"
#include "core/planar_backward.h"
#include "core/problem.h"

namespace mspddp {

template <>
struct SegmentBackward<DubinsAirplane> {
  static constexpr bool kAvailable = true;
  static constexpr bool kTakesPathCost = false;  // zones' terms go to the generic pass

  static bool Applies(const ddp::ValueExpansion<DubinsAirplane>& value) {
    return (value.S.row(3).head<3>().array() == 0.0).all() &&
           (value.S.col(3).head<3>().array() == 0.0).all();
  }

  static bool Run(const Problem<DubinsAirplane>& problem,
                  const ddp::SegmentPass<DubinsAirplane>& pass,
                  ddp::ValueExpansion<DubinsAirplane>* value, ddp::ExpectedDecrease* expected) {
    using Planar = SegmentBackward<PlanarUav>;
    const int n = pass.steps;
    // The planar pass reads and writes its own layouts: the horizontal slices copied in and out
    // (per thread, grown once: no allocation per iteration).
    thread_local std::vector<PlanarUav::Control> us, ks, k_thetas;
    thread_local std::vector<PlanarUav::State> xdots;
    thread_local std::vector<Eigen::Matrix<double, 1, 3>> gains;
    if (static_cast<int>(us.size()) < n) {
      us.resize(n);
      ks.resize(n);
      k_thetas.resize(n);
      xdots.resize(n);
      gains.resize(n);
    }
    for (int k = 0; k < n; ++k) {
      us[k][0] = pass.us[k][0];
      xdots[k] = pass.xdots[k].head<3>();
    }
    const Planar::Args args{n,
                            problem.model.speed_m_s,
                            pass.dt_s,
                            pass.inv_steps,
                            problem.model.wind_x_m_s,
                            problem.model.wind_y_m_s,
                            problem.control_weight[0],
                            pass.regularization,
                            problem.control_min[0],
                            problem.control_max[0],
                            pass.second_order,
                            us.data(),
                            xdots.data(),
                            ks.data(),
                            gains.data(),
                            k_thetas.data(),
                            nullptr,
                            nullptr};
    Planar::Value horizontal{.s0 = value->s[0],
                             .s1 = value->s[1],
                             .s2 = value->s[2],
                             .S00 = value->S(0, 0),
                             .S01 = value->S(0, 1),
                             .S02 = value->S(0, 2),
                             .S11 = value->S(1, 1),
                             .S12 = value->S(1, 2),
                             .S22 = value->S(2, 2),
                             .M0 = value->M[0],
                             .M1 = value->M[1],
                             .M2 = value->M[2],
                             .g = value->g,
                             .G = value->G};
    if (!Planar::Run(args, &horizontal, &expected->linear, &expected->quadratic)) return false;
    Vertical z{value->s[3], value->S(3, 3), value->M[3], 0.0, 0.0};
    if (!RunVertical(problem, pass, &z, expected)) return false;
    for (int k = 0; k < n; ++k) {
      pass.ks[k][0] = ks[k][0];
      pass.Ks[k].row(0) << gains[k], 0.0;
      pass.K_thetas[k][0] = k_thetas[k][0];
    }
    value->s << horizontal.s0, horizontal.s1, horizontal.s2, z.s;
    value->S << horizontal.S00, horizontal.S01, horizontal.S02, 0.0,  //
        horizontal.S01, horizontal.S11, horizontal.S12, 0.0,          //
        horizontal.S02, horizontal.S12, horizontal.S22, 0.0,          //
        0.0, 0.0, 0.0, z.S;
    value->M << horizontal.M0, horizontal.M1, horizontal.M2, z.M;
    value->g = horizontal.g + z.g;
    value->G = horizontal.G + z.G;
    return true;
  }

 private:
  // The altitude's part of the value: s, S and M on z, and its share of g and G.
  struct Vertical {
    double s, S, M, g, G;
  };

  // The generic pass's steps for x = z, u = w: Phi = 1, beta = dt, gamma = w / N (dz_{k+1} /
  // dtheta), running cost 1/2 R_w w^2 dt, and in full DDP the one second derivative of the step,
  // d2 z_{k+1} / dw dtheta = 1 / N, weighted by s.
  static bool RunVertical(const Problem<DubinsAirplane>& problem,
                          const ddp::SegmentPass<DubinsAirplane>& pass, Vertical* v,
                          ddp::ExpectedDecrease* expected) {
    const double dt = pass.dt_s, n_inv = pass.inv_steps, rho = pass.regularization;
    const double R = problem.control_weight[1];
    const double u_min = problem.control_min[1], u_max = problem.control_max[1];
    double s = v->s, S = v->S, M = v->M, g = v->g, G = v->G;
    for (int k = pass.steps - 1; k >= 0; --k) {
      const double u = pass.us[k][1];
      const double gamma = pass.xdots[k][3] * n_inv;
      const double Ru = R * u;
      const double Qx = s, Qxx = S;
      const double Qu = Ru * dt + dt * s;
      const double Quu = R * dt + dt * dt * S;
      const double Qux = S * dt;
      const double sgm = S * gamma + M;
      const double Qxt = sgm;
      double Qut = Ru * n_inv + dt * sgm;
      if (pass.second_order) Qut += n_inv * s;
      const double Qtt = G + gamma * S * gamma + 2.0 * M * gamma;
      const double Qt = 0.5 * u * Ru * n_inv + gamma * s + g;
      const double H = Quu + rho;
      if (!(H > 0.0)) return false;
      const double lo = u_min - u, hi = u_max - u;
      const bool clamped = -Qu < lo * H || -Qu > hi * H;
      const double inv_h = 1.0 / H;
      const double kff = std::clamp(-Qu * inv_h, lo, hi);
      const double free_inv = clamped ? 0.0 : inv_h;
      pass.ks[k][1] = kff;
      pass.Ks[k].row(1) << 0.0, 0.0, 0.0, -free_inv * Qux;
      pass.K_thetas[k][1] = -free_inv * Qut;
      expected->linear += kff * Qu;
      expected->quadratic += 0.5 * kff * Quu * kff;
      const double C = Quu + 2.0 * rho;
      const double f2 = free_inv * free_inv;
      const double kappa = kff - free_inv * (Quu * kff + Qu);
      s = Qx + Qux * kappa;
      S = (Qxx + rho) - f2 * C * Qux * Qux;
      M = Qxt - f2 * C * Qux * Qut;
      g = Qt + Qut * kappa;
      G = Qtt - f2 * C * Qut * Qut;
    }
    *v = {s, S, M, g, G};
    return true;
  }
};

}  // namespace mspddp
