#pragma once

// A biarc: two circular arcs joined tangentially that take a planar pose (position and heading)
// exactly to another. It starts the solver near the optimum: a segment flown along its biarc
// already meets its waypoint in position and heading, so that the first iterate's defects are
// (nearly) zero and its flight time is close to the optimal one: far fewer iterations to the same
// optimum than from the paper's zero-control, 18 s guess (docs/performance.md).
//
// Construction: the "equal tangent lengths" biarc. With unit tangents t0, t1 at p0, p1, the two
// arcs' tangent lines meet at q0 = p0 + d t0 and q1 = p1 - d t1, the joint is their midpoint,
// and d > 0 solves |p1 - p0 - d (t0 + t1)| = 2 d.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace mspddp {

struct Biarc {
  // Each arc's length and signed turn (positive: to the left); straight when the turn is 0.
  double length1_m = 0.0, turn1_rad = 0.0;
  double length2_m = 0.0, turn2_rad = 0.0;

  double length_m() const { return length1_m + length2_m; }
  // The heading's rate of change per metre (the curvature) at distance s_m along the biarc.
  double CurvatureAt(double s_m) const {
    if (s_m < length1_m) return length1_m > 0.0 ? turn1_rad / length1_m : 0.0;
    return length2_m > 0.0 ? turn2_rad / length2_m : 0.0;
  }
};

namespace biarc_internal {

// The circular arc that leaves (x, y) along heading_rad and passes through (to_x, to_y): it turns
// by twice the angle between the heading and the chord. False for a point (almost) straight
// behind, which only an (almost) infinite circle reaches.
inline bool ArcThrough(double x, double y, double heading_rad, double to_x, double to_y,
                       double* length_m, double* turn_rad) {
  const double chord_m = std::hypot(to_x - x, to_y - y);
  *length_m = 0.0;
  *turn_rad = 0.0;
  if (!(chord_m > 0.0)) return true;
  const double half_turn =
      std::remainder(std::atan2(to_y - y, to_x - x) - heading_rad, 2.0 * std::numbers::pi);
  const double sin_half = std::sin(std::abs(half_turn));
  if (!(sin_half > 1e-3) && std::abs(half_turn) > 1.0) return false;
  *turn_rad = 2.0 * half_turn;
  *length_m = std::abs(half_turn) < 1e-9 ? chord_m : chord_m * std::abs(half_turn) / sin_half;
  return true;
}

}  // namespace biarc_internal

// The biarc from (x0, y0, heading0) to (x1, y1, heading1), lengths in the positions' unit; none
// when no equal-tangent biarc exists (a target straight behind with the same heading), the
// positions coincide, or an arc would be a near-infinite circle.
inline std::optional<Biarc> FitBiarc(double x0_m, double y0_m, double heading0_rad, double x1_m,
                                     double y1_m, double heading1_rad) {
  const double t0x = std::cos(heading0_rad), t0y = std::sin(heading0_rad);
  const double t1x = std::cos(heading1_rad), t1y = std::sin(heading1_rad);
  const double vx = x1_m - x0_m, vy = y1_m - y0_m;
  const double v_dot_t = vx * (t0x + t1x) + vy * (t0y + t1y);
  const double chord2 = vx * vx + vy * vy;
  // 2 (t0.t1 - 1) d^2 - 2 (v.t) d + |v|^2 = 0. Its positive root, in the form without
  // cancellation (and valid when the headings are parallel and the equation linear).
  const double a = 2.0 * (t0x * t1x + t0y * t1y - 1.0);
  double d = chord2 / (v_dot_t + std::sqrt(std::max(0.0, v_dot_t * v_dot_t - a * chord2)));
  if (!(d > 0.0) || !std::isfinite(d)) return std::nullopt;
  const double joint_x = 0.5 * (x0_m + d * t0x + x1_m - d * t1x);
  const double joint_y = 0.5 * (y0_m + d * t0y + y1_m - d * t1y);
  Biarc biarc;
  if (!biarc_internal::ArcThrough(x0_m, y0_m, heading0_rad, joint_x, joint_y, &biarc.length1_m,
                                  &biarc.turn1_rad) ||
      !biarc_internal::ArcThrough(joint_x, joint_y, heading0_rad + biarc.turn1_rad, x1_m, y1_m,
                                  &biarc.length2_m, &biarc.turn2_rad)) {
    return std::nullopt;
  }
  return biarc;
}

}  // namespace mspddp
