#include "core/zone_guess.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/initial_guess.h"
#include "core/zone_clear.h"
#include "core/zone_path.h"

namespace mspddp {
namespace {

using Eigen::Vector2d;

std::string Label(const Mission& mission, size_t i) {
  return i < mission.waypoints.size() ? absl::StrCat("waypoints[", i, "]") : "goal";
}

}  // namespace

absl::StatusOr<LegGuess> GuessLeg(const std::vector<Zone>& zones, const PlanarUav::State& from,
                                  const Vector2d& to_m, std::optional<double> to_heading_rad,
                                  double speed_m_s, double max_accel, int steps, int alternative) {
  const Vector2d start = from.head<2>();
  // Whether the zones cut the leg off at all, and the error that says so: asked once, when an
  // inflated search finds no path (or at the end).
  bool asked = false;
  const auto cut_off = [&]() -> absl::Status {
    asked = true;
    return ShortestPathAround(zones, start, to_m, 0.0).status();
  };
  const double radius_m = speed_m_s * speed_m_s / max_accel;
  const double tolerance_m = kGuessEndTolerance_m + 0.01 * radius_m;
  // The clear guess on target with the least heading error at the end, over both lookaheads;
  // one within kGuessHeadingTolerance_rad (or any, the heading free) ends the search.
  std::optional<LegGuess> best;
  double best_error_rad = 0.0;
  const auto fly = [&](const std::vector<Vector2d>& path, bool dubins) {
    std::vector<Vector2d> polyline = {start};
    polyline.insert(polyline.end(), path.begin(), path.end());
    if (dubins) {  // arrive along the Dubins path from the approach point's incoming heading
      const Vector2d in = path.back() - polyline[polyline.size() - 2];
      const std::vector<Vector2d> arc = DubinsPoints(path.back(), std::atan2(in.y(), in.x()), to_m,
                                                     *to_heading_rad, 1.2 * radius_m);
      if (!(in.norm() > 0.0) || arc.empty()) return false;
      polyline.insert(polyline.end(), arc.begin(), arc.end() - 1);
    }
    for (double lookahead : {0.5, 1.0}) {
      LegGuess guess = TrackPolyline(from, to_m, to_heading_rad, polyline, speed_m_s, max_accel,
                                     steps, lookahead * radius_m);
      const std::vector<Vector2d> positions =
          RolloutPositions(from, speed_m_s, guess.duration_s, guess.controls);
      if ((positions.back() - to_m).norm() > tolerance_m || !PolylineClear(zones, positions, 0.0)) {
        continue;
      }
      double heading_rad = from[2];
      for (double u : guess.controls) heading_rad += u / speed_m_s * guess.duration_s / steps;
      const double error_rad =
          to_heading_rad ? std::abs(WrapAngle(heading_rad - *to_heading_rad)) : 0.0;
      if (!best || error_rad < best_error_rad) best = std::move(guess), best_error_rad = error_rad;
      if (best_error_rad <= kGuessHeadingTolerance_rad) return true;
    }
    return false;
  };
  // Departure length in turn radii, its bearing off the start heading (sideways when the turn
  // towards the path would clip a zone close ahead), and the approach length.
  constexpr std::array<double, 3> kEnds[] = {{1, 0, 1}, {1, 0, 2}, {2, 0, 2}, {0.5, 0, 0.5},
                                             {0, 0, 1}, {0, 0, 0}, {1, 1, 1}, {1, -1, 1}};
  // The shortest paths, then their alternatives; or only the asked alternative.
  for (int pass = alternative > 0 ? 1 : 0; pass < 2; ++pass) {
    for (double inflate : {1.0, 1.5, 2.5, 0.5, 0.25, 0.0}) {
      for (const auto& [depart, bearing_rad, arrive] : kEnds) {
        const double out_rad = from[2] + bearing_rad;
        const Vector2d departure =
            start + depart * radius_m * Vector2d(std::cos(out_rad), std::sin(out_rad));
        Vector2d approach = to_m;
        if (to_heading_rad) {
          approach -=
              arrive * radius_m * Vector2d(std::cos(*to_heading_rad), std::sin(*to_heading_rad));
        }
        if (!SegmentClear(zones, start, departure, 0.0) ||
            !SegmentClear(zones, approach, to_m, 0.0)) {
          continue;
        }
        absl::StatusOr<std::vector<std::vector<Vector2d>>> paths =
            PathAlternatives(zones, departure, approach, inflate * radius_m,
                             pass == 0 ? 1 : std::max(3, alternative + 1));
        if (!paths.ok()) {
          if (absl::Status bare = asked ? absl::OkStatus() : cut_off(); !bare.ok()) return bare;
          continue;
        }
        const size_t first = alternative > 0 ? alternative : pass;
        const size_t end = alternative > 0 ? first + 1 : paths->size();
        for (size_t i = first; i < std::min(end, paths->size()); ++i) {
          if (fly((*paths)[i], false)) return *std::move(best);
          if (to_heading_rad && fly((*paths)[i], true)) return *std::move(best);
        }
      }
    }
    if (best) return *std::move(best);
  }
  if (absl::Status bare = asked ? absl::OkStatus() : cut_off(); !bare.ok()) return bare;
  return absl::NotFoundError(absl::StrCat(
      "no clear first iterate found: every tracked path around the zones (inflated by 0 to 2.5 "
      "turn radii of ",
      radius_m, " m) and its alternatives",
      alternative > 0 ? absl::StrCat(" (asked: alternative ", alternative, ")") : "",
      " left a margin or missed the target or there were none"));
}

absl::StatusOr<ZoneGuess> GuessAroundZones(const Mission& mission, const std::vector<Zone>& zones,
                                           const std::vector<int>& alternatives) {
  absl::StatusOr<Problem<PlanarUav>> problem = BuildProblem(mission);
  if (!problem.ok()) return problem.status();
  const double max_accel = DegToRad(mission.max_lateral_accel_deg_s2);
  // The problem's own first iterate, kept for every leg it flies clear of the zones: most legs
  // of a long survey pass no zone, and a guess around zones costs many rollouts.
  InitialIterate<PlanarUav> plain;
  GuessSpec spec;
  spec.guess = problem->initial_guess;
  MakeInitialIterate(*problem, spec, &plain);
  ZoneGuess out;
  for (size_t j = 0, ku = 0; j < problem->segments.size(); ku += problem->segments[j++].steps) {
    const Segment<PlanarUav>& segment = problem->segments[j];
    const PlanarUav::State from = j == 0 ? problem->start : problem->segments[j - 1].target;
    if (j >= alternatives.size() || alternatives[j] == 0) {
      std::vector<double> controls(segment.steps);
      for (int k = 0; k < segment.steps; ++k) controls[k] = plain.controls[ku + k][0];
      const std::vector<Eigen::Vector2d> points =
          RolloutPositions(from, mission.speed_m_s, plain.durations_s[j], controls);
      const double radius_m = mission.speed_m_s * mission.speed_m_s / max_accel;
      // Ending near the target too: closing a far end could take the path through a zone.
      bool clear = (points.back() - segment.target.head<2>()).norm() <=
                   kGuessEndTolerance_m + 0.01 * radius_m;
      if (!SpecOf(mission, j).heading_free) {  // and along its heading (theta' = a_y / V)
        double heading_rad = from[2];
        const double dt_s = plain.durations_s[j] / segment.steps;
        for (double u : controls) heading_rad += u * dt_s / mission.speed_m_s;
        clear = clear &&
                std::abs(WrapAngle(heading_rad - segment.target[2])) <= kGuessHeadingTolerance_rad;
      }
      clear = clear && PolylineClear(zones, points, 0.0);
      if (clear) {
        out.durations_s.push_back(plain.durations_s[j]);
        for (double u : controls) out.controls.push_back(PlanarUav::Control(u));
        continue;
      }
    }
    std::optional<double> heading;
    if (!SpecOf(mission, j).heading_free) heading = segment.target[2];
    absl::StatusOr<LegGuess> leg =
        GuessLeg(zones, from, segment.target.head<2>(), heading, mission.speed_m_s, max_accel,
                 segment.steps, j < alternatives.size() ? alternatives[j] : 0);
    if (!leg.ok()) {
      return absl::Status(leg.status().code(),
                          absl::StrCat("leg ", j, " (", j == 0 ? "start" : Label(mission, j - 1),
                                       " -> ", Label(mission, j), "): ", leg.status().message()));
    }
    out.durations_s.push_back(leg->duration_s);
    for (double u : leg->controls) out.controls.push_back(PlanarUav::Control(u));
  }
  return out;
}

}  // namespace mspddp
