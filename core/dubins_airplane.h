#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "core/angles.h"
#include "core/planar_uav.h"

namespace mspddp {

// The Dubins airplane: the planar UAV (core/planar_uav.h) with an altitude and a climb rate. State
// (x_m, y_m, heading_rad, z_m), controls (a_y m/s^2, w m/s), constant airspeed V, constant wind
// (w_x, w_y):
//   x' = V cos(psi) + w_x, y' = V sin(psi) + w_y, psi' = a_y / V, z' = w.
// The state keeps the planar model's first three components in its order (z last), so that what
// reads a pose's position and heading (zones, verdicts, the planar guesses) reads this one too;
// the horizontal motion does not depend on z or w, so a mission at one altitude flies exactly the
// planar model's path with w = 0. The climb rate's bounds are the control box's second row
// (Problem::control_min/max: -sink, climb).
//
// A VehicleModel (core/vehicle_model.h) with its own LinearStep and Rollout (core/model_hooks.h,
// checked against the generic ones in tests/core/airplane_model_test.cc); no backward pass of its
// own: the solver's generic one runs (docs/performance.md, "3D and wind").
struct DubinsAirplane {
  static constexpr int kStateDim = 4;
  static constexpr int kControlDim = 2;
  using State = Eigen::Matrix<double, 4, 1>;
  using Control = Eigen::Matrix<double, 2, 1>;
  using StateMatrix = Eigen::Matrix<double, 4, 4>;
  using InputMatrix = Eigen::Matrix<double, 4, 2>;
  using ControlMatrix = Eigen::Matrix<double, 2, 2>;

  double speed_m_s = 1.0;
  double wind_x_m_s = 0.0;  // the wind along x (east in a geographic frame), m/s
  double wind_y_m_s = 0.0;  // along y (north)

  // The horizontal part as the planar model, for the guesses it shares.
  PlanarUav Planar() const {
    PlanarUav planar;
    planar.speed_m_s = speed_m_s;
    planar.wind_x_m_s = wind_x_m_s;
    planar.wind_y_m_s = wind_y_m_s;
    return planar;
  }
  static PlanarUav::State Horizontal(const State& x) { return x.head<3>(); }

  State Derivative(const State& x, const Control& u) const {
    return State(speed_m_s * std::cos(x[2]) + wind_x_m_s, speed_m_s * std::sin(x[2]) + wind_y_m_s,
                 u[0] / speed_m_s, u[1]);
  }

  // F_x has only the heading column's (-V sin, V cos), read off xdot less the wind; F_u is
  // constant: 1 / V on the heading, 1 on z.
  void Jacobians(const State& /*x*/, const Control& /*u*/, const State& xdot, StateMatrix* f_x,
                 InputMatrix* f_u) const {
    f_x->setZero();
    (*f_x)(0, 2) = -(xdot[1] - wind_y_m_s);
    (*f_x)(1, 2) = xdot[0] - wind_x_m_s;
    f_u->setZero();
    (*f_u)(2, 0) = 1.0 / speed_m_s;
    (*f_u)(3, 1) = 1.0;
  }

  // Only d2F/dpsi2 = (-V cos, -V sin, 0, 0) is non-zero.
  void AddHessianContraction(const State& /*x*/, const Control& /*u*/, const State& xdot,
                             const State& lambda, StateMatrix* h_xx, InputMatrix* /*h_xu*/,
                             ControlMatrix* /*h_uu*/) const {
    (*h_xx)(2, 2) -= lambda[0] * (xdot[0] - wind_x_m_s) + lambda[1] * (xdot[1] - wind_y_m_s);
  }

  // The linearised Euler step for the backward pass, with DenseLinearStep's members
  // (core/model_hooks.h), sparse as PlanarUav::LinearStep's: Phi = I + p e_psi^T with
  // p = (F_x(0, 2), F_x(1, 2), 0, 0) dt, and beta has only (2, 0) = dt / V and (3, 1) = dt.
  class LinearStep {
   public:
    LinearStep(const DubinsAirplane& model, double dt_s)
        : dt_s_(dt_s),
          fu_(1.0 / model.speed_m_s),
          b_(fu_ * dt_s),
          wind_x_(model.wind_x_m_s),
          wind_y_(model.wind_y_m_s) {}

    void Linearize(const State& /*x*/, const Control& /*u*/, const State& xdot) {
      fx0_ = -(xdot[1] - wind_y_);
      fx1_ = xdot[0] - wind_x_;
      p0_ = fx0_ * dt_s_;
      p1_ = fx1_ * dt_s_;
    }

    // Phi^T v: only the heading row changes.
    template <class Derived>
    Eigen::Matrix<double, 4, Derived::ColsAtCompileTime> PhiTransposeTimes(
        const Eigen::MatrixBase<Derived>& v) const {
      Eigen::Matrix<double, 4, Derived::ColsAtCompileTime> out = v;
      out.row(2) += p0_ * v.row(0) + p1_ * v.row(1);
      return out;
    }
    template <class Derived>
    Eigen::Matrix<double, 2, Derived::ColsAtCompileTime> BetaTransposeTimes(
        const Eigen::MatrixBase<Derived>& v) const {
      Eigen::Matrix<double, 2, Derived::ColsAtCompileTime> out;
      out.row(0) = b_ * v.row(2);
      out.row(1) = dt_s_ * v.row(3);
      return out;
    }
    State FxTransposeTimes(const State& v) const {
      return State(0.0, 0.0, fx0_ * v[0] + fx1_ * v[1], 0.0);
    }
    Control FuTransposeTimes(const State& v) const { return Control(fu_ * v[2], v[3]); }
    template <class Derived>
    InputMatrix TimesBeta(const Eigen::MatrixBase<Derived>& s) const {
      InputMatrix out;
      out.col(0) = b_ * s.col(2);
      out.col(1) = dt_s_ * s.col(3);
      return out;
    }
    // Phi^T S Phi = S + w e_psi^T + e_psi w^T + (p^T w) e_psi e_psi^T with w = S p (S symmetric).
    template <class Derived>
    StateMatrix Congruence(const Eigen::MatrixBase<Derived>& s) const {
      const State w = p0_ * s.col(0) + p1_ * s.col(1);
      StateMatrix out = s;
      out.col(2) += w;
      out.row(2) += w.transpose();
      out(2, 2) += p0_ * w[0] + p1_ * w[1];
      return out;
    }

   private:
    double dt_s_;
    double fu_, b_;  // F_u(2, 0) and beta's
    double wind_x_, wind_y_;
    double fx0_ = 0.0, fx1_ = 0.0;  // F_x(0, 2), F_x(1, 2)
    double p0_ = 0.0, p1_ = 0.0;    // Phi's
  };

  // The forward-Euler rollout, with EulerRollout's members (core/model_hooks.h): the horizontal
  // motion by PlanarUav::Rollout (its rotated heading, no sincos per step), z by z += w dt (z' = w
  // does not depend on the state, so the order of the updates does not matter).
  class Rollout {
   public:
    Rollout(const DubinsAirplane& model, const State& start)
        : planar_(model.Planar(), Horizontal(start)), z_m_(start[3]) {}

    State state() const {
      const PlanarUav::State h = planar_.state();
      return State(h[0], h[1], h[2], z_m_);
    }
    State Step(const Control& u, double dt_s) {
      const PlanarUav::State h = planar_.Step(PlanarUav::Control(u[0]), dt_s);
      z_m_ += u[1] * dt_s;
      return State(h[0], h[1], h[2], u[1]);
    }

   private:
    PlanarUav::Rollout planar_;  // keeps copies of the model's numbers, not a reference
    double z_m_;
  };

  State Difference(const State& a, const State& b) const {
    return State(a[0] - b[0], a[1] - b[1], WrapAngle(a[2] - b[2]), a[3] - b[3]);
  }

  // The planar steady turn, climbing steadily by the altitude change.
  Control SteadyTurnControl(const State& from, const State& to, double duration_s,
                            int loops) const {
    const PlanarUav::Control turn =
        Planar().SteadyTurnControl(Horizontal(from), Horizontal(to), duration_s, loops);
    return Control(turn[0], (to[3] - from[3]) / duration_s);
  }

  // The first iterates (core/model_hooks.h, core/initial_guess.h): the planar model's path
  // guesses for the horizontal motion (wind included), a steady climb for the vertical.
  template <class PlanarGuess>
  class WithSteadyClimb {
   public:
    template <class... Extra>
    WithSteadyClimb(const DubinsAirplane& model, const State& from, const State& to,
                    double duration_s, Extra... extra)
        : planar_(model.Planar(), Horizontal(from), Horizontal(to), duration_s, extra...),
          climb_m_s_((to[3] - from[3]) / duration_s) {}

    Control At(double fraction) const { return Control(planar_.At(fraction)[0], climb_m_s_); }

   private:
    PlanarGuess planar_;
    double climb_m_s_;
  };
  using PathGuess = WithSteadyClimb<PlanarUav::PathGuess>;
  using ShortestPathGuess = WithSteadyClimb<PlanarUav::ShortestPathGuess>;
};

}  // namespace mspddp

// The backward-pass specialisation must be seen wherever DubinsAirplane's solver is instantiated.
#include "core/airplane_backward.h"  // IWYU pragma: export
