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
