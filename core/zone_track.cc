// The zone guess's flying (core/zone_guess.h): pure pursuit on the solver's Euler steps, the
// Euler rollout, and the Dubins arrival's points.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/angles.h"
#include "core/dubins.h"
#include "core/zone_guess.h"

namespace mspddp {
namespace {

using Eigen::Vector2d;

// A polyline with its cumulative arc lengths, extended beyond its end so the lookahead runs on.
// Its queries take a cursor: Fly asks at every step at arc lengths that only grow, so each
// search walks on from where the last one ended (a step or two) instead of starting over.
class Track {
 public:
  explicit Track(std::vector<Vector2d> points) : points_(std::move(points)) {
    cumulative_.push_back(0.0);
    for (size_t k = 1; k < points_.size(); ++k) {
      cumulative_.push_back(cumulative_.back() + (points_[k] - points_[k - 1]).norm());
    }
  }
  double length_m() const { return cumulative_.back(); }
  // Where a search starts: the piece a query at a smaller arc length ended on (1 at first).
  using Cursor = size_t;
  // The point at arc length s_m; *cursor must come from queries at arc lengths <= s_m.
  Vector2d At(double s_m, Cursor* cursor) const {
    // The first piece ending at or past s_m (the last one past the end).
    const size_t k = *cursor = FirstEndingAtOrPast(s_m, *cursor);
    const double piece_m = cumulative_[k] - cumulative_[k - 1];
    const double t = piece_m > 0.0 ? (s_m - cumulative_[k - 1]) / piece_m : 0.0;
    return points_[k - 1] + t * (points_[k] - points_[k - 1]);
  }
  // The arc length of the point closest to p within [lo_m, hi_m]; *cursor as At's, for lo_m.
  double Project(const Vector2d& p, double lo_m, double hi_m, Cursor* cursor) const {
    // The pieces that meet [lo_m, hi_m], in order: from the first ending at or past lo_m to the
    // last starting at or before hi_m.
    const size_t first = *cursor = FirstEndingAtOrPast(lo_m, *cursor);
    Cursor at_lo = first;
    double best_s = lo_m, best_d2 = (At(lo_m, &at_lo) - p).squaredNorm();
    for (size_t k = first; k < points_.size(); ++k) {
      const double a = cumulative_[k - 1], b = cumulative_[k];
      if (a > hi_m) break;
      if (b < lo_m || b <= a) continue;
      const Vector2d d = points_[k] - points_[k - 1];
      double s = a + std::clamp((p - points_[k - 1]).dot(d) / d.squaredNorm(), 0.0, 1.0) * (b - a);
      s = std::clamp(s, lo_m, hi_m);
      // The point at s, on this piece (s is within it: the piece meets [lo_m, hi_m]).
      const Vector2d at = points_[k - 1] + ((s - a) / (b - a)) * d;
      const double d2 = (at - p).squaredNorm();
      if (d2 < best_d2) best_d2 = d2, best_s = s;
    }
    return best_s;
  }

 private:
  // The first k in [from, size - 1) with cumulative_[k] >= s_m, else size - 1 (from >= 1, and
  // no later than that answer: the cumulative lengths only grow).
  size_t FirstEndingAtOrPast(double s_m, size_t from) const {
    if (points_.size() < 2) return from;
    size_t k = from;
    while (k + 1 < points_.size() && cumulative_[k] < s_m) ++k;
    return k;
  }

  std::vector<Vector2d> points_;
  std::vector<double> cumulative_;
};

struct Flight {
  std::vector<double> controls;
  double end_progress_m;
};

Flight Fly(const PlanarUav::State& from, const Track& track, double speed_m_s, double max_accel,
           int steps, double dt_s, double lookahead_m) {
  PlanarUav model;
  model.speed_m_s = speed_m_s;
  PlanarUav::Rollout rollout(model, from);
  Flight flight{{}, 0.0};
  double s_m = 0.0;
  Track::Cursor at_s = 1, ahead_s = 1;  // both arc lengths only grow
  const double window_m = 2.0 * speed_m_s * dt_s + 0.1 * lookahead_m;
  flight.controls.reserve(steps);
  for (int k = 0; k < steps; ++k) {
    const PlanarUav::State x = rollout.state();
    s_m = track.Project(x.head<2>(), s_m, s_m + window_m, &at_s);
    const Vector2d ahead = track.At(s_m + lookahead_m, &ahead_s) - x.head<2>();
    // Pure pursuit, u = 2 V^2 sin(alpha) / |ahead| with alpha the bearing of the point ahead off
    // the heading, from the cross and dot products (no atan2, no angle wrapping: a step's cost).
    const Vector2d heading = rollout.heading();
    const double cross = heading.x() * ahead.y() - heading.y() * ahead.x();  // |ahead| sin(alpha)
    const double along = heading.dot(ahead);                                 // |ahead| cos(alpha)
    double u = 2.0 * speed_m_s * speed_m_s * cross / std::max(ahead.squaredNorm(), 1e-18);
    if (along < 0.0) u = std::copysign(max_accel, cross);  // behind: turn at the limit
    u = std::clamp(u, -max_accel, max_accel);
    flight.controls.push_back(u);
    rollout.Step(PlanarUav::Control(u), dt_s);
  }
  flight.end_progress_m = track.Project(rollout.state().head<2>(), s_m, s_m + window_m, &at_s);
  return flight;
}

}  // namespace

std::vector<Vector2d> DubinsPoints(const Vector2d& from, double from_rad, const Vector2d& to,
                                   double to_rad, double radius_m) {
  const std::optional<DubinsPath> path =
      ShortestDubinsPath(from.x(), from.y(), from_rad, to.x(), to.y(), to_rad, radius_m);
  std::vector<Vector2d> out;
  if (!path) return out;
  Vector2d p = from;
  double heading_rad = from_rad;
  for (int piece = 0; piece < 3; ++piece) {
    const int steps = static_cast<int>(std::ceil(8.0 * path->length_m[piece] / radius_m));
    const double ds_m = steps > 0 ? path->length_m[piece] / steps : 0.0;
    const double curvature = path->turn[piece] / radius_m;
    for (int k = 0; k < steps; ++k) {
      const double next_rad = heading_rad + curvature * ds_m;
      if (curvature == 0.0) {
        p += ds_m * Vector2d(std::cos(heading_rad), std::sin(heading_rad));
      } else {
        p += Vector2d(std::sin(next_rad) - std::sin(heading_rad),
                      std::cos(heading_rad) - std::cos(next_rad)) /
             curvature;
      }
      heading_rad = next_rad;
      out.push_back(p);
    }
  }
  return out;
}

LegGuess TrackPolyline(const PlanarUav::State& from, const Vector2d& to_m,
                       std::optional<double> to_heading_rad, const std::vector<Vector2d>& polyline,
                       double speed_m_s, double max_accel, int steps, double lookahead_m) {
  std::vector<Vector2d> points = polyline;
  if (points.size() < 2 || (points.back() - to_m).norm() > 0.0) points.push_back(to_m);
  Vector2d out = to_heading_rad ? Vector2d(std::cos(*to_heading_rad), std::sin(*to_heading_rad))
                                : Vector2d(to_m - points[points.size() - 2]);
  if (!(out.norm() > 0.0)) out = Vector2d(std::cos(from[2]), std::sin(from[2]));
  const double target_m = Track(points).length_m();
  points.push_back(to_m + 2.0 * (lookahead_m + speed_m_s) * out.normalized());
  const Track track(points);
  // Secant steps on the progress at the end, the first from a constant speed covering V T of
  // path length. The progress is not smooth in T (the pursuit's projection jumps between the
  // track's pieces near sharp joins): where the steps stop getting closer, the closest flight so
  // far is the answer (the caller checks its end against the guess's tolerance).
  double duration_s = target_m / speed_m_s;
  Flight flight = Fly(from, track, speed_m_s, max_accel, steps, duration_s / steps, lookahead_m);
  double best_s = duration_s, best_short_m = std::numeric_limits<double>::infinity();
  Flight best;
  int worse = 0;  // flights in a row no closer than the best
  double last_s = 0.0, last_short_m = 0.0;
  for (int iteration = 0; iteration < 12; ++iteration) {
    const double short_m = target_m - flight.end_progress_m;
    if (std::abs(short_m) < std::abs(best_short_m)) {
      best_s = duration_s, best_short_m = short_m, best = std::move(flight), worse = 0;
    } else if (++worse >= 3) {
      break;
    }
    // A first iterate needs its end within the guess tolerance, not exactly.
    if (std::abs(best_short_m) < 2e-3 * (lookahead_m + target_m)) break;
    double step_s = short_m / speed_m_s;
    if (iteration > 0) {
      // Progress per second between the last two flights; V where it is no use (a flight that
      // did not move along the track, or went backwards).
      const double rate_m_s = (last_short_m - short_m) / (duration_s - last_s);
      if (rate_m_s > 0.05 * speed_m_s && rate_m_s < 20.0 * speed_m_s) step_s = short_m / rate_m_s;
    }
    last_s = duration_s, last_short_m = short_m;
    duration_s = std::max(duration_s + step_s, 1e-3 * target_m / speed_m_s);
    flight = Fly(from, track, speed_m_s, max_accel, steps, duration_s / steps, lookahead_m);
  }
  if (std::abs(target_m - flight.end_progress_m) < std::abs(best_short_m)) {
    return {duration_s, std::move(flight.controls)};  // the last flight, not yet compared
  }
  return {best_s, std::move(best.controls)};
}

std::vector<Vector2d> RolloutPositions(const PlanarUav::State& from, double speed_m_s,
                                       double duration_s, const std::vector<double>& controls) {
  PlanarUav model;
  model.speed_m_s = speed_m_s;
  PlanarUav::Rollout rollout(model, from);
  std::vector<Vector2d> out = {from.head<2>()};
  const double dt_s = duration_s / static_cast<double>(controls.size());
  for (double u : controls) {
    rollout.Step(PlanarUav::Control(u), dt_s);
    out.push_back(rollout.state().head<2>());
  }
  return out;
}

}  // namespace mspddp
