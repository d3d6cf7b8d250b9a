#pragma once

namespace mspddp {

// Magnitudes beyond any mission, refused by MissionViolations (core/validation.h): finite is not
// enough, since e.g. a speed of 1e284 m/s or coordinates of 1e221 m overflow the cost to infinity
// (both found by fuzzing).
inline constexpr double kMaxCoordinate_m = 1e8;  // 2.5 times round the Earth
inline constexpr double kMaxHeading_deg = 1e6;
inline constexpr double kMinSpeed_m_s = 1e-3;  // a turn rate is a_y / V: slower ones overflow
inline constexpr double kMaxSpeed_m_s = 1e4;
inline constexpr double kMaxLateralAccel_deg_s2 = 1e6;
inline constexpr double kMaxSegmentDuration_s = 1e6;  // 11.6 days
inline constexpr double kMaxWeight = 1e12;            // waypoint and control weights
inline constexpr double kMinControlWeight = 1e-12;

}  // namespace mspddp
