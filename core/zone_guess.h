#pragma once

// The first iterate around zones (issue 15): the DDP keeps the side of a zone its first iterate
// passes, so each leg starts from the shortest path around the inflated zones (core/zone_path.h)
// flown by the planar UAV (turn radius R = V^2 / a_max). Per leg and attempt:
//   - a departure point ahead of the start along its heading and an approach point before the
//     target along its heading (none where the heading is free), both chords clear of the zones;
//   - the shortest path between them around the zones inflated by inflate_m (turning room);
//   - flown by a saturated pure pursuit (lookahead L, |a_y| <= a_max) directly on the solver's N
//     forward-Euler steps (PlanarUav::Rollout), dt = T / N, T by secant steps on the progress
//     along the path at the end; where the arrival misses the target's heading, again with the
//     approach replaced by the Dubins path (radius 1.2 R) from the approach point's incoming
//     heading to the target's pose;
//   - accepted when the rollout keeps every zone's margin at every node and along every chord
//     (SegmentClear, inflate 0) and ends within kGuessEndTolerance_m (+1% of R) of the target.
// Attempts, in order: inflate_m in {1, 1.5, 2.5, 0.5, 0.25, 0} R, each with (departure, its
// bearing off the start heading, approach) in {(1, 0, 1), (1, 0, 2), (2, 0, 2), (0.5, 0, 0.5),
// (0, 0, 1), (0, 0, 0), (1, +1 rad, 1), (1, -1 rad, 1)} R (the sideways departures turn away from
// a zone the turn towards the path would clip), L in {R/2, R}; first the shortest paths, then
// their alternatives (PathAlternatives). The first accepted guess arriving within
// kGuessHeadingTolerance_rad of the target's heading ends the search; else the accepted one with
// the least heading error. The durations are the flight times, not clamped to the mission's
// segment-duration bounds.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/mission.h"
#include "core/planar_uav.h"
#include "core/zone.h"

namespace mspddp {

inline constexpr double kGuessEndTolerance_m = 2.0;
// A guess arriving within this of the target's heading ends the search; else the best found.
inline constexpr double kGuessHeadingTolerance_rad = 0.25;

struct LegGuess {
  double duration_s = 0.0;
  std::vector<double> controls;  // a_y per Euler step (the model's units), steps of them
};

// Tracks the polyline (its first point the start's position) from `from` to `to_m`, arriving
// along to_heading_rad where given (the polyline then ends with an approach along it), with
// lookahead_m; speed_m_s, max_accel (|u| bound, the model's units: DegToRad of deg/s^2 as
// BuildProblem), steps. No zone check.
LegGuess TrackPolyline(const PlanarUav::State& from, const Eigen::Vector2d& to_m,
                       std::optional<double> to_heading_rad,
                       const std::vector<Eigen::Vector2d>& polyline, double speed_m_s,
                       double max_accel, int steps, double lookahead_m);

// The Dubins path of radius_m from `from` to `to` sampled every radius_m / 8 (without `from`),
// exactly along its arcs; empty where there is none.
std::vector<Eigen::Vector2d> DubinsPoints(const Eigen::Vector2d& from, double from_rad,
                                          const Eigen::Vector2d& to, double to_rad,
                                          double radius_m);

// The Euler rollout's positions (steps + 1 of them) of the controls over duration_s.
std::vector<Eigen::Vector2d> RolloutPositions(const PlanarUav::State& from, double speed_m_s,
                                              double duration_s,
                                              const std::vector<double>& controls);

// A clear, flyable first iterate for one leg, by the attempts above. NotFound where the zones
// cut the leg off (ShortestPathAround's message, without inflation) or no attempt stays clear.
// alternative > 0: only PathAlternatives' path of that index at each attempt (for a retry in
// another homotopy class where the solve from the first guess fails; the index is per attempt's
// inflation, so "the k-th alternative" rather than a fixed class).
absl::StatusOr<LegGuess> GuessLeg(const std::vector<Zone>& zones, const PlanarUav::State& from,
                                  const Eigen::Vector2d& to_m, std::optional<double> to_heading_rad,
                                  double speed_m_s, double max_accel, int steps,
                                  int alternative = 0);

struct ZoneGuess {
  std::vector<double> durations_s;           // per segment (not clamped to the bounds)
  std::vector<PlanarUav::Control> controls;  // one per step over all segments
};

// For every segment of BuildProblem(mission): its own first iterate (InitialGuess, as without
// zones) where that flies clear of the zones along every chord, else GuessLeg (its start and
// targets, free headings as there: each leg from the previous target's pose). Errors name the
// leg: "leg 2 (waypoints[1] -> waypoints[2]): no path from ...: cut off by zones[0] 'name'";
// BuildProblem's InvalidArgument.
// alternatives: GuessLeg's alternative per leg (missing: 0).
absl::StatusOr<ZoneGuess> GuessAroundZones(const Mission& mission, const std::vector<Zone>& zones,
                                           const std::vector<int>& alternatives = {});
// The mission's own zones (Mission::zones).
inline absl::StatusOr<ZoneGuess> GuessAroundZones(const Mission& mission) {
  return GuessAroundZones(mission, mission.zones);
}

}  // namespace mspddp
