#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "core/angles.h"
#include "core/biarc.h"
#include "core/dubins.h"

namespace mspddp {

// The paper's planar UAV (eq. 20): state (x_m, y_m, heading_rad), control the lateral
// acceleration a_y, constant airspeed V, in a constant wind (w_x, w_y) (zero: the paper's model):
//   x' = V cos(psi) + w_x, y' = V sin(psi) + w_y, psi' = a_y / V.
// psi is the air heading (where the nose points); the ground velocity is the air velocity plus
// the wind. With zero wind every member computes exactly what it did without the wind terms.
//
// A VehicleModel (core/vehicle_model.h), with the optional faster forms of what the solver
// otherwise builds from its members: LinearStep, Rollout, PathGuess (core/model_hooks.h) and a
// whole segment's backward pass (core/planar_backward.h, included below).
struct PlanarUav {
  static constexpr int kStateDim = 3;
  static constexpr int kControlDim = 1;
  using State = Eigen::Matrix<double, 3, 1>;
  using Control = Eigen::Matrix<double, 1, 1>;
  using StateMatrix = Eigen::Matrix<double, 3, 3>;
  using InputMatrix = Eigen::Matrix<double, 3, 1>;
  using ControlMatrix = Eigen::Matrix<double, 1, 1>;

  double speed_m_s = 1.0;
  double wind_x_m_s = 0.0;  // the wind along x (east in a geographic frame), m/s
  double wind_y_m_s = 0.0;  // along y (north)

  State Derivative(const State& x, const Control& u) const {
    return State(speed_m_s * std::cos(x[2]) + wind_x_m_s, speed_m_s * std::sin(x[2]) + wind_y_m_s,
                 u[0] / speed_m_s);
  }

  // The heading column of F_x is (-V sin, V cos): read off xdot less the wind, so no trigonometry
  // is recomputed.
  void Jacobians(const State& /*x*/, const Control& /*u*/, const State& xdot, StateMatrix* f_x,
                 InputMatrix* f_u) const {
    f_x->setZero();
    (*f_x)(0, 2) = -(xdot[1] - wind_y_m_s);
    (*f_x)(1, 2) = xdot[0] - wind_x_m_s;
    *f_u << 0.0, 0.0, 1.0 / speed_m_s;
  }

  // Where `to` lies in the air: moved against the wind by the drift over duration_s. Flying to it
  // through still air and adding the drift lands on `to`, so the path guesses below fly there.
  State AirTarget(const State& to, double duration_s) const {
    return State(to[0] - wind_x_m_s * duration_s, to[1] - wind_y_m_s * duration_s, to[2]);
  }

  // The linearised Euler step for the solver's backward pass, with DenseLinearStep's members
  // (core/model_hooks.h). F_x has only (0, 2) = -V sin(psi) and (1, 2) = V cos(psi), F_u only
  // (2, 0) = 1 / V: Phi = I + p e_psi^T with p = (F_x(0, 2), F_x(1, 2), 0) dt, beta = b e_psi.
  class LinearStep {
   public:
    LinearStep(const PlanarUav& model, double dt_s)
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
    Eigen::Matrix<double, 3, Derived::ColsAtCompileTime> PhiTransposeTimes(
        const Eigen::MatrixBase<Derived>& v) const {
      Eigen::Matrix<double, 3, Derived::ColsAtCompileTime> out = v;
      out.row(2) += p0_ * v.row(0) + p1_ * v.row(1);
      return out;
    }
    template <class Derived>
    Eigen::Matrix<double, 1, Derived::ColsAtCompileTime> BetaTransposeTimes(
        const Eigen::MatrixBase<Derived>& v) const {
      return b_ * v.row(2);
    }
    State FxTransposeTimes(const State& v) const {
      return State(0.0, 0.0, fx0_ * v[0] + fx1_ * v[1]);
    }
    Control FuTransposeTimes(const State& v) const { return Control(fu_ * v[2]); }
    template <class Derived>
    InputMatrix TimesBeta(const Eigen::MatrixBase<Derived>& s) const {
      return b_ * s.col(2);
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

  // The forward-Euler rollout for the solver, with EulerRollout's members (core/model_hooks.h).
  // Its cos and sin of the heading follow the heading by rotations through its step d (a few
  // polynomial terms while |d| <= kMaxRotation_rad) instead of a sincos per step; a fresh sincos
  // every kResyncSteps steps keeps the rounding from adding up (then within ~1e-15).
  class Rollout {
   public:
    Rollout(const PlanarUav& model, const State& start)
        : speed_m_s_(model.speed_m_s),
          inv_speed_(1.0 / model.speed_m_s),
          wind_x_(model.wind_x_m_s),
          wind_y_(model.wind_y_m_s),
          x_m_(start[0]),
          y_m_(start[1]),
          heading_rad_(start[2]) {
      Resync();
    }

    State state() const { return State(x_m_, y_m_, heading_rad_); }
    // (cos, sin) of the heading, as the steps keep them (no trigonometry).
    Eigen::Vector2d heading() const { return {cos_, sin_}; }
    State Step(const Control& u, double dt_s) {
      const double vx = speed_m_s_ * cos_ + wind_x_, vy = speed_m_s_ * sin_ + wind_y_;
      const double heading_rate = u[0] * inv_speed_;
      const double d = heading_rate * dt_s;
      x_m_ += vx * dt_s;
      y_m_ += vy * dt_s;
      heading_rad_ += d;
      if (++since_resync_ < kResyncSteps && std::abs(d) <= kMaxRotation_rad) {
        Rotate(d);
      } else {
        Resync();
      }
      return State(vx, vy, heading_rate);
    }

   private:
    static constexpr int kResyncSteps = 16;
    static constexpr double kMaxRotation_rad = 0.1;

    void Resync() {
      cos_ = std::cos(heading_rad_);
      sin_ = std::sin(heading_rad_);
      since_resync_ = 0;
    }
    // Taylor series to d^9 and d^10, evaluated in pairs (Estrin) for a short dependency chain:
    // the remainders are below 3e-19 for |d| <= 0.1.
    void Rotate(double d) {
      const double d2 = d * d, d3 = d2 * d, d4 = d2 * d2;
      const double sin_d =
          d + d3 * ((-1.0 / 6 + d2 * (1.0 / 120)) + d4 * (-1.0 / 5040 + d2 * (1.0 / 362880)));
      const double cos_d_minus_1 =
          d2 * ((-0.5 + d2 * (1.0 / 24)) +
                d4 * ((-1.0 / 720 + d2 * (1.0 / 40320)) + d4 * (-1.0 / 3628800)));
      const double c = cos_, s = sin_;
      cos_ = c + (c * cos_d_minus_1 - s * sin_d);
      sin_ = s + (s * cos_d_minus_1 + c * sin_d);
    }

    double speed_m_s_, inv_speed_;
    double wind_x_, wind_y_;
    double x_m_, y_m_, heading_rad_;
    double cos_ = 1.0, sin_ = 0.0;
    int since_resync_ = 0;
  };

  // The first iterate's controls for a segment, with PathGuessOf's members (core/model_hooks.h):
  // along the biarc from `from` to `to` (core/biarc.h), its length flown in duration_s (so that
  // the heading turns as the biarc's does even when the length does not match), plus `loops`
  // full turns spread evenly. A steady turn where no biarc exists. In wind, to the air target.
  class PathGuess {
   public:
    PathGuess(const PlanarUav& model, const State& from, const State& ground_to, double duration_s,
              int loops) {
      const State to = model.AirTarget(ground_to, duration_s);
      const std::optional<Biarc> biarc = FitBiarc(from[0], from[1], from[2], to[0], to[1], to[2]);
      if (!biarc || !(biarc->length_m() > 0.0)) {
        first_ = second_ = model.SteadyTurnControl(from, to, duration_s, loops);
        return;
      }
      // a_y = V dpsi/dt with dpsi/dt = curvature * (length / duration), constant on each arc.
      const double length_m = biarc->length_m();
      const double loop_rad = 2.0 * std::numbers::pi * loops;
      const auto control = [&](double s_m) {
        const double turn_rad = biarc->CurvatureAt(s_m) * length_m + loop_rad;
        return Control(model.speed_m_s * turn_rad / duration_s);
      };
      first_ = control(0.0);
      second_ = control(length_m);
      first_fraction_ = biarc->length1_m / length_m;
    }

    // The lateral acceleration a fraction of the way through the segment's duration.
    Control At(double fraction) const { return fraction < first_fraction_ ? first_ : second_; }

   private:
    Control first_, second_;       // on the first arc and on the second
    double first_fraction_ = 1.0;  // of the duration, on the first arc
  };

  // The minimum-time first iterate (InitialGuess::kShortestPath): along the shortest path at the
  // turn-rate limit (core/dubins.h, radius V^2 / a_max), its length flown in duration_s as
  // PathGuess flies the biarc's; PathGuess where there is none. In wind, to the air target.
  // With `fill_duration`, the turn radius is widened instead until the shortest path lasts the
  // duration: a wide turn at the gentlest controls that still meets the target at its end.
  class ShortestPathGuess {
   public:
    ShortestPathGuess(const PlanarUav& model, const State& from, const State& to, double duration_s,
                      double max_accel, bool fill_duration = false)
        : path_(fill_duration ? FillingPath(model, from, model.AirTarget(to, duration_s), max_accel,
                                            model.speed_m_s * duration_s)
                              : AirPath(model, from, model.AirTarget(to, duration_s), max_accel)),
          fallback_(model, from, to, duration_s, 0),
          speed_m_s_(model.speed_m_s),
          duration_s_(duration_s) {}

    // The shortest path's length in still air (no wind is applied to `to`).
    static double Length(const PlanarUav& model, const State& from, const State& to,
                         double max_accel) {
      const std::optional<DubinsPath> path = AirPath(model, from, to, max_accel);
      return path ? path->total_m() : std::numeric_limits<double>::quiet_NaN();
    }

    // The minimum flight time from `from` to `to` at the turn limit, wind included: the least T
    // whose air target the shortest air path reaches in T, L(T) <= V T (the virtual-target
    // construction; T solves L(T) / V = T where L is continuous). L jumps where the path's type
    // changes, so the first such T is bracketed by a scan and then bisected. NaN where no path
    // exists or the wind is not below the airspeed. The server computes it for every leg of every
    // plan (LegDurationBounds), so still air, the common case, takes the closed form.
    static double FlightTime(const PlanarUav& model, const State& from, const State& to,
                             double max_accel) {
      const double v = model.speed_m_s, wind = std::hypot(model.wind_x_m_s, model.wind_y_m_s);
      const double radius_m = v * v / max_accel;
      const auto reached = [&](double t_s) {
        return Length(model, from, model.AirTarget(to, t_s), max_accel) <= v * t_s;
      };
      // A Dubins path is at most the distance plus 4 pi r, and the air target drifts at |w|.
      const double distance_m = (to.head<2>() - from.head<2>()).norm();
      const double upper_s =
          1.01 * (distance_m + 4.0 * std::numbers::pi * radius_m) / (v - wind) + 1e-9;
      if (!(wind < v) || !std::isfinite(upper_s)) return std::numeric_limits<double>::quiet_NaN();
      // In still air the target does not move: T = L / V, no search.
      if (wind == 0.0) return Length(model, from, to, max_accel) / v;
      if (!reached(upper_s)) return std::numeric_limits<double>::quiet_NaN();
      // No path is shorter than the air target's distance, which shrinks at most at |w|: nothing
      // is reached before d / (V + |w|), so the scan starts there.
      constexpr int kScan = 4000;
      const double start_s = std::min(distance_m / (v + wind), upper_s);
      double lo_s = start_s, hi_s = upper_s;
      for (int i = 1; i <= kScan; ++i) {
        const double t_s = start_s + (upper_s - start_s) * i / kScan;
        if (reached(t_s)) {
          hi_s = t_s;
          break;
        }
        lo_s = t_s;
      }
      for (int i = 0; i < 60 && hi_s - lo_s > 1e-13 * hi_s; ++i) {
        const double mid_s = 0.5 * (lo_s + hi_s);
        (reached(mid_s) ? hi_s : lo_s) = mid_s;
      }
      return hi_s;
    }

    // The shortest path at the radius (at least the tightest) that makes it length_m long, found
    // by bisection: its length grows without bound with the radius. Where the length jumps (the
    // shortest type ceases to exist), the path just past the jump: longer than length_m.
    static std::optional<DubinsPath> FillingPath(const PlanarUav& model, const State& from,
                                                 const State& to, double max_accel,
                                                 double length_m) {
      const auto at = [&](double radius_m) {
        return ShortestDubinsPath(from[0], from[1], from[2], to[0], to[1], to[2], radius_m);
      };
      const auto long_enough = [&](double radius_m) {
        const std::optional<DubinsPath> path = at(radius_m);
        return path && path->total_m() >= length_m;
      };
      double lo_m = model.speed_m_s * model.speed_m_s / max_accel, hi_m = 2.0 * lo_m;
      if (long_enough(lo_m)) return at(lo_m);
      for (int i = 0; i < 40 && !long_enough(hi_m); ++i) hi_m *= 2.0;
      if (!long_enough(hi_m)) return at(lo_m);
      for (int i = 0; i < 50 && hi_m - lo_m > 1e-9 * hi_m; ++i) {
        const double mid_m = 0.5 * (lo_m + hi_m);
        (long_enough(mid_m) ? hi_m : lo_m) = mid_m;
      }
      return at(hi_m);
    }

    Control At(double fraction) const {
      if (!path_ || !(path_->total_m() > 0.0)) return fallback_.At(fraction);
      const double length_m = path_->total_m();
      // a_y = V dpsi/dt, dpsi/dt = curvature * (length / duration).
      return Control(speed_m_s_ * path_->CurvatureAt(fraction * length_m) * length_m / duration_s_);
    }

   private:
    static std::optional<DubinsPath> AirPath(const PlanarUav& model, const State& from,
                                             const State& to, double max_accel) {
      return ShortestDubinsPath(from[0], from[1], from[2], to[0], to[1], to[2],
                                model.speed_m_s * model.speed_m_s / max_accel);
    }

    std::optional<DubinsPath> path_;
    PathGuess fallback_;
    double speed_m_s_;
    double duration_s_;
  };

  // Only d2F/dpsi2 = (-V cos, -V sin, 0) is non-zero.
  void AddHessianContraction(const State& /*x*/, const Control& /*u*/, const State& xdot,
                             const State& lambda, StateMatrix* h_xx, InputMatrix* /*h_xu*/,
                             ControlMatrix* /*h_uu*/) const {
    (*h_xx)(2, 2) -= lambda[0] * (xdot[0] - wind_x_m_s) + lambda[1] * (xdot[1] - wind_y_m_s);
  }

  // The control that turns steadily from `from`'s heading to `to`'s in duration_s: the shorter
  // way, plus `loops` full turns (positive: to the left).
  Control SteadyTurnControl(const State& from, const State& to, double duration_s,
                            int loops) const {
    const double turn_rad = WrapAngle(to[2] - from[2]) + 2.0 * std::numbers::pi * loops;
    return Control(speed_m_s * turn_rad / duration_s);
  }

  State Difference(const State& a, const State& b) const {
    return State(a[0] - b[0], a[1] - b[1], WrapAngle(a[2] - b[2]));
  }
};

}  // namespace mspddp

// The backward-pass specialisation must be seen wherever PlanarUav's solver is instantiated.
#include "core/planar_backward.h"  // IWYU pragma: export
