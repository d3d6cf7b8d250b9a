#pragma once

#include <cmath>
#include <numbers>

namespace mspddp {

inline constexpr double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }
inline constexpr double RadToDeg(double rad) { return rad * 180.0 / std::numbers::pi; }

// Wraps an angle to (-pi, pi], so that a heading of 350 deg and one of -10 deg compare equal.
inline double WrapAngle(double rad) {
  double wrapped = std::remainder(rad, 2.0 * std::numbers::pi);  // in [-pi, pi]
  if (wrapped <= -std::numbers::pi) wrapped += 2.0 * std::numbers::pi;
  return wrapped;
}

}  // namespace mspddp
