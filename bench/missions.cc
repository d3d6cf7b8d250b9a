#include "bench/missions.h"

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

namespace mspddp::bench {
namespace {

// Point i of the zigzag; point 0 is the start at the origin.
void ZigzagPoint(int i, double* x_m, double* y_m) {
  *x_m = 12.0 * i;
  *y_m = i == 0 ? 0.0 : 10.0 * (i % 2) + 2.0 * std::sin(1.7 * i);
}

// Uniform in [low, high) from the generator's raw 32-bit output.
double Uniform(std::mt19937* rng, double low, double high) {
  return low + (high - low) * ((*rng)() / 4294967296.0);
}

double Deg(double rad) { return rad * 180.0 / std::numbers::pi; }
double Rad(double deg) { return deg * std::numbers::pi / 180.0; }

}  // namespace

MissionEndConstraints EndConstraintsOf(const Mission& mission, const Problem<PlanarUav>& problem) {
  MissionEndConstraints out;
  const size_t ends = problem.segments.size();
  out.constraints.equal.assign(ends, PlanarUav::State::Zero());
  out.constraints.within.resize(ends);
  for (size_t i = 0; i < ends; ++i) {
    const TargetSpec& spec = SpecOf(mission, i);
    const PlanarUav::State& target = problem.segments[i].target;
    if (spec.acceptance_radius_m > 0.0) {
      out.radii.push_back(
          std::make_unique<WithinRadius<PlanarUav>>(target.head<2>(), spec.acceptance_radius_m));
      out.constraints.within[i].push_back(out.radii.back().get());
    }
    if (TargetIsHard(mission, i)) {
      if (spec.acceptance_radius_m <= 0.0) out.constraints.equal[i].head<2>().setOnes();
      if (!spec.heading_free) out.constraints.equal[i][2] = 1.0;
    }
  }
  if (!mission.zones.empty()) {
    out.zones = std::make_unique<std::vector<Zone>>(mission.zones);
    out.zone_constraints = ZoneConstraints<PlanarUav>(*out.zones);
    out.constraints.along.resize(ends);
    for (size_t j = 0; j < ends; ++j) {
      for (const KeepZone<PlanarUav>& keep : out.zone_constraints) {
        if (ZoneReaches(problem, static_cast<int>(j), keep)) {
          out.constraints.along[j].push_back(&keep);
        }
      }
    }
  }
  return out;
}

Mission HardMission(HardMissionKind kind, std::uint32_t seed, int steps_per_segment) {
  std::mt19937 rng(seed);
  Mission mission;
  mission.steps_per_segment = steps_per_segment;
  mission.shooting = ShootingMode::kContinuous;
  std::vector<Pose2D> targets;
  double x_m = 0.0, y_m = 0.0, heading = 0.0;  // rad
  switch (kind) {
    case HardMissionKind::kSharpTurns: {
      const int count = 4 + static_cast<int>(rng() % 5);
      for (int i = 0; i < count; ++i) {
        const double turn = Rad(Uniform(&rng, -100.0, 100.0));
        const double leg_m = Uniform(&rng, 5.0, 9.0);
        x_m += leg_m * std::cos(heading + 0.5 * turn);
        y_m += leg_m * std::sin(heading + 0.5 * turn);
        heading += turn;
        targets.push_back({x_m, y_m, Deg(heading)});
      }
      break;
    }
    case HardMissionKind::kBehind: {
      const int count = 3 + static_cast<int>(rng() % 4);
      for (int i = 0; i < count; ++i) {
        const double side = rng() % 2 == 0 ? 1.0 : -1.0;
        const double bearing = side * Rad(Uniform(&rng, 100.0, 170.0));
        const double leg_m = Uniform(&rng, 5.0, 9.0);
        heading += bearing;
        x_m += leg_m * std::cos(heading);
        y_m += leg_m * std::sin(heading);
        targets.push_back({x_m, y_m, Deg(heading)});
      }
      break;
    }
    case HardMissionKind::kRandomWalk: {
      const int count = 16 + static_cast<int>(rng() % 16);  // 15-30 waypoints and the goal
      std::vector<double> directions;
      double direction = 0.0;
      for (int i = 0; i < count; ++i) {
        direction += Rad(Uniform(&rng, -100.0, 100.0));
        const double leg_m = Uniform(&rng, 5.0, 9.0);
        x_m += leg_m * std::cos(direction);
        y_m += leg_m * std::sin(direction);
        directions.push_back(direction);
        targets.push_back({x_m, y_m, 0.0});
      }
      for (int i = 0; i < count; ++i) {
        const double in = directions[i];
        // The bisector: halfway from the leg in to the leg out, the shorter way.
        const double out = i + 1 < count ? directions[i + 1] : in;
        targets[i].heading_deg = Deg(in + 0.5 * std::remainder(out - in, 2.0 * std::numbers::pi));
      }
      break;
    }
  }
  for (Pose2D& target : targets) {
    target.heading_deg = Deg(std::remainder(Rad(target.heading_deg), 2.0 * std::numbers::pi));
  }
  mission.goal = targets.back();
  targets.pop_back();
  mission.waypoints = targets;
  return mission;
}

Mission ZigzagMission(int waypoint_count, bool free_durations, int steps_per_segment) {
  Mission mission;
  mission.free_durations = free_durations;
  mission.steps_per_segment = steps_per_segment;
  const int last = waypoint_count + 1;  // the goal
  std::vector<Pose2D> points(last + 1);
  for (int i = 0; i <= last; ++i) ZigzagPoint(i, &points[i].x_m, &points[i].y_m);
  for (int i = 1; i <= last; ++i) {
    double next_x_m = 0.0;
    double next_y_m = 0.0;
    ZigzagPoint(i + 1, &next_x_m, &next_y_m);
    const Pose2D& previous = points[i - 1];
    points[i].heading_deg =
        std::atan2(next_y_m - previous.y_m, next_x_m - previous.x_m) * 180.0 / std::numbers::pi;
  }
  mission.start = points[0];
  mission.waypoints.assign(points.begin() + 1, points.begin() + last);
  mission.goal = points[last];
  return mission;
}

}  // namespace mspddp::bench
