#pragma once

// The shortest path between two poses for a vehicle at constant speed with a minimum turn radius
// (Dubins 1957): the best of the six words LSL, RSR, LSR, RSL, RLR, LRL (L/R: an arc at the
// minimum radius to the left/right, S: straight). The formulas are Shkel & Lumelsky's (2001) in
// coordinates scaled by the radius; tests/core/dubins_test.cc checks them against OMPL's
// DubinsStateSpace. The minimum-time first iterate (InitialGuess::kShortestPath) flies it.

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace mspddp {

struct DubinsPath {
  // Each piece's signed curvature in units of 1/radius (+1 left, -1 right, 0 straight) and its
  // length in metres.
  std::array<int, 3> turn{};
  std::array<double, 3> length_m{};
  double radius_m = 1.0;

  double total_m() const { return length_m[0] + length_m[1] + length_m[2]; }
  // The signed curvature (1/m) at arc length s_m from the start.
  double CurvatureAt(double s_m) const {
    double end_m = 0.0;
    for (int i = 0; i < 3; ++i) {
      end_m += length_m[i];
      if (s_m < end_m || i == 2) return turn[i] / radius_m;
    }
    return 0.0;
  }
};

namespace internal {

inline double Mod2Pi(double angle) {
  const double two_pi = 2.0 * std::numbers::pi;
  const double r = std::fmod(angle, two_pi);
  return r < 0.0 ? r + two_pi : r;
}

}  // namespace internal

// The shortest Dubins path from (x0, y0, heading0) to (x1, y1, heading1) at `radius_m` > 0;
// nullopt for non-finite input.
inline std::optional<DubinsPath> ShortestDubinsPath(double x0_m, double y0_m, double heading0_rad,
                                                    double x1_m, double y1_m, double heading1_rad,
                                                    double radius_m) {
  using internal::Mod2Pi;
  const double dx = x1_m - x0_m, dy = y1_m - y0_m;
  if (!std::isfinite(dx + dy + heading0_rad + heading1_rad) || !(radius_m > 0.0)) {
    return std::nullopt;
  }
  const double d = std::hypot(dx, dy) / radius_m;
  const double phi = d > 0.0 ? std::atan2(dy, dx) : 0.0;
  const double a = Mod2Pi(heading0_rad - phi), b = Mod2Pi(heading1_rad - phi);
  const double sa = std::sin(a), sb = std::sin(b), ca = std::cos(a), cb = std::cos(b);
  const double cab = std::cos(a - b);
  DubinsPath best;
  best.radius_m = radius_m;
  double best_length = std::numeric_limits<double>::infinity();
  const auto consider = [&](int t0, int t1, int t2, double t, double p, double q) {
    if (!(t >= 0.0 && p >= 0.0 && q >= 0.0)) return;
    if (t + p + q < best_length) {
      best_length = t + p + q;
      best.turn = {t0, t1, t2};
      best.length_m = {t * radius_m, p * radius_m, q * radius_m};
    }
  };
  // LSL
  if (const double p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb); p2 >= 0.0) {
    const double theta = std::atan2(cb - ca, d + sa - sb);
    consider(1, 0, 1, Mod2Pi(theta - a), std::sqrt(p2), Mod2Pi(b - theta));
  }
  // RSR
  if (const double p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa); p2 >= 0.0) {
    const double theta = std::atan2(ca - cb, d - sa + sb);
    consider(-1, 0, -1, Mod2Pi(a - theta), std::sqrt(p2), Mod2Pi(theta - b));
  }
  // LSR
  if (const double p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb); p2 >= 0.0) {
    const double p = std::sqrt(p2);
    const double theta = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
    consider(1, 0, -1, Mod2Pi(theta - a), p, Mod2Pi(theta - b));
  }
  // RSL
  if (const double p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb); p2 >= 0.0) {
    const double p = std::sqrt(p2);
    const double theta = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
    consider(-1, 0, 1, Mod2Pi(a - theta), p, Mod2Pi(b - theta));
  }
  // RLR
  if (const double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0; std::abs(c) <= 1.0) {
    const double p = Mod2Pi(2.0 * std::numbers::pi - std::acos(c));
    const double t = Mod2Pi(a - std::atan2(ca - cb, d - sa + sb) + p / 2.0);
    consider(-1, 1, -1, t, p, Mod2Pi(a - b - t + p));
  }
  // LRL
  if (const double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0; std::abs(c) <= 1.0) {
    const double p = Mod2Pi(2.0 * std::numbers::pi - std::acos(c));
    const double t = Mod2Pi(-a - std::atan2(ca - cb, d + sa - sb) + p / 2.0);
    consider(1, -1, 1, t, p, Mod2Pi(b - a - t + p));
  }
  if (!std::isfinite(best_length)) return std::nullopt;
  return best;
}

}  // namespace mspddp
