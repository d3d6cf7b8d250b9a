#include "bench/zone_missions.h"

#include <algorithm>

#include "bench/missions.h"

namespace mspddp::bench {
namespace {

Zone Disc(double x_m, double y_m, double radius_m, double margin_m) {
  Zone zone;
  zone.center_m = {x_m, y_m};
  zone.radius_m = radius_m;
  zone.margin_m = margin_m;
  return zone;
}

}  // namespace

Mission Scenario2WithZones() {
  Mission mission = PaperScenario2(true);
  mission.shooting = ShootingMode::kContinuous;
  mission.zones = {Disc(4.5, 5.5, 1.5, 0.25), Disc(15.0, 13.5, 1.2, 0.25),
                   Disc(25.3, 25.5, 1.0, 0.25)};
  Zone triangle;
  triangle.shape = Zone::Shape::kPolygon;
  triangle.vertices_m = {{18.5, 15.0}, {20.5, 15.0}, {19.5, 17.2}};
  triangle.margin_m = 0.25;
  mission.zones.push_back(triangle);
  return mission;
}

Mission FencedZigzag(int waypoint_count, int discs) {
  Mission mission = ZigzagMission(waypoint_count, true, 180);
  mission.shooting = ShootingMode::kContinuous;
  double x_min = mission.start.x_m, x_max = x_min, y_min = mission.start.y_m, y_max = y_min;
  std::vector<Pose2D> points = {mission.start};
  points.insert(points.end(), mission.waypoints.begin(), mission.waypoints.end());
  points.push_back(mission.goal);
  for (const Pose2D& p : points) {
    x_min = std::min(x_min, p.x_m), x_max = std::max(x_max, p.x_m);
    y_min = std::min(y_min, p.y_m), y_max = std::max(y_max, p.y_m);
  }
  Zone fence;
  fence.shape = Zone::Shape::kPolygon;
  fence.inclusion = true;
  fence.vertices_m = {{x_min - 10, y_min - 10},
                      {x_max + 10, y_min - 10},
                      {x_max + 10, y_max + 10},
                      {x_min - 10, y_max + 10}};
  mission.zones.push_back(fence);
  const int legs = static_cast<int>(points.size()) - 1;
  for (int i = 0; i < discs; ++i) {
    const int leg = (2 * i + 1) * legs / (2 * discs);  // evenly spread
    const Pose2D &a = points[leg], &b = points[leg + 1];
    mission.zones.push_back(Disc(0.5 * (a.x_m + b.x_m), 0.5 * (a.y_m + b.y_m), 1.0, 0.2));
  }
  return mission;
}

}  // namespace mspddp::bench
