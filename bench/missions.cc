#include "bench/missions.h"

#include <cmath>
#include <numbers>
#include <vector>

namespace mspddp::bench {
namespace {

// Point i of the zigzag; point 0 is the start at the origin.
void ZigzagPoint(int i, double* x_m, double* y_m) {
  *x_m = 12.0 * i;
  *y_m = i == 0 ? 0.0 : 10.0 * (i % 2) + 2.0 * std::sin(1.7 * i);
}

}  // namespace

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
