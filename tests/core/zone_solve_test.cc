// Plans around zones: the closed form of the shortest path past a disc, margins kept along every
// chord, the zones' rules.

#include "core/zone_solve.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/mission.h"
#include "core/validation.h"
#include "core/verdict.h"
#include "core/zone_verdict.h"

namespace mspddp {
namespace {

Zone Disc(double x_m, double y_m, double radius_m, double margin_m = 0.0) {
  Zone zone;
  zone.center_m = {x_m, y_m};
  zone.radius_m = radius_m;
  zone.margin_m = margin_m;
  return zone;
}

// Start (-8, 0) heading asin(3/8) = 22.024 deg, goal (8, 0) heading -22.024 deg, a disc of radius
// 3 m at the origin, V = 1 m/s: the shortest path is the two tangents from the ends (sqrt(55) m
// each) and the arc between them, 3 (pi - 2 acos(3/8)) m: 17.1388 s in all.
Mission DiscMission(int steps) {
  Mission m;
  const double heading_deg = std::asin(3.0 / 8.0) * 180.0 / M_PI;
  m.start = {-8.0, 0.0, heading_deg};
  m.goal = {8.0, 0.0, -heading_deg};
  m.zones = {Disc(0.0, 0.0, 3.0)};
  m.shooting = ShootingMode::kContinuous;
  m.time_weight = 10.0;
  m.control_weight = 0.1;
  m.steps_per_segment = steps;
  return m;
}

TEST(ZoneSolveTest, ShortestPathPastADiscIsTheTangentsAndTheArc) {
  const double exact_s = 2.0 * std::sqrt(55.0) + 3.0 * (M_PI - 2.0 * std::acos(3.0 / 8.0));
  EXPECT_NEAR(exact_s, 17.1388, 5e-5);
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  const Mission mission = DiscMission(400);
  ASSERT_TRUE(SolveMission(mission, {}, &solver, &result).ok());
  EXPECT_EQ(result.status, SolveStatus::kConverged) << result.message;
  ASSERT_EQ(result.segments.size(), 1u);
  // 17.138777 s here: the remaining 5e-5 s are the control weight's and forward Euler's.
  EXPECT_NEAR(result.segments[0].duration_s, exact_s, 2e-4);
  EXPECT_GE(result.segments[0].duration_s, exact_s - 1e-4);  // no shortcut through the disc
  const std::vector<ZoneVerdict> zones = JudgeZones(mission.zones, result);
  ASSERT_EQ(zones.size(), 1u);
  EXPECT_TRUE(zones[0].kept) << zones[0].min_clearance_m;
  EXPECT_GT(zones[0].min_clearance_m, -kZoneSlack_m);
  EXPECT_LT(zones[0].min_clearance_m, 0.01);  // the path rides on the rim
  EXPECT_TRUE(AllMet(JudgeMission(mission, result)));

  // It tends to the closed form as the control weight shrinks against the time weight.
  Mission heavier = mission;
  heavier.control_weight = 1.0;
  Result<PlanarUav> smoother;
  ASSERT_TRUE(SolveMission(heavier, {}, &solver, &smoother).ok());
  EXPECT_GT(smoother.segments[0].duration_s - exact_s,
            3.0 * (result.segments[0].duration_s - exact_s));
}

TEST(ZoneSolveTest, MarginKeptAlongEveryChord) {
  Mission mission = DiscMission(60);  // coarse: chords 0.3 m long, a sagitta of ~4 mm
  mission.zones[0].margin_m = 1.0;
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  ASSERT_TRUE(SolveMission(mission, {}, &solver, &result).ok());
  const std::vector<ZoneVerdict> zones = JudgeZones(mission.zones, result);
  ASSERT_EQ(zones.size(), 1u);
  EXPECT_TRUE(zones[0].kept);
  EXPECT_GE(zones[0].min_clearance_m, 1.0 - kZoneSlack_m);
  // Every node and every chord against an independent dense sampling of the flown polyline.
  double least = 1e9;
  for (size_t i = 0; i + 1 < result.states.size(); ++i) {
    const Eigen::Vector2d a = result.states[i].head<2>(), b = result.states[i + 1].head<2>();
    for (int s = 0; s <= 50; ++s) least = std::min(least, (a + (b - a) * (s / 50.0)).norm() - 3.0);
  }
  EXPECT_GE(least, 1.0 - kZoneSlack_m);
}

TEST(ZoneSolveTest, PointsInsideZonesAreRefusedByField) {
  Mission mission = DiscMission(60);
  mission.waypoints = {{0.5, 0.5, 0.0}};
  mission.zones.push_back(Disc(8.0, 0.5, 1.0, 0.0));
  mission.zones.back().name = "pad";
  Zone fence;
  fence.shape = Zone::Shape::kPolygon;
  fence.inclusion = true;
  fence.vertices_m = {{-10, -5}, {7, -5}, {7, 5}, {-10, 5}};
  mission.zones.push_back(fence);
  const std::vector<FieldViolation> violations = MissionViolations(mission);
  std::vector<std::string> fields;
  for (const auto& v : violations) fields.push_back(v.field + ": " + v.description);
  ASSERT_EQ(violations.size(), 3u) << testing::PrintToString(fields);
  EXPECT_EQ(violations[0].field, "waypoints[0].pose");
  EXPECT_NE(violations[0].description.find("zones[0]"), std::string::npos);
  EXPECT_EQ(violations[1].field, "goal");  // inside the pad and outside the fence
  EXPECT_NE(violations[1].description.find("zones[1] ('pad')"), std::string::npos);
  EXPECT_EQ(violations[2].field, "goal");
  EXPECT_NE(violations[2].description.find("inclusion zone (zones[2])"), std::string::npos);
}

// Each leg's own duration bounds stay finite and within kMaxSegmentDuration_s whatever the turn
// limit (a 1e-307 limit overflowed the turn circle's time: found by fuzzing).
TEST(LegDurationBoundsTest, FiniteAndOrderedAtExtremeLimits) {
  for (const double accel_deg_s2 : {1.78e-307, 1e-6, 30.0, 1e6}) {
    for (const double leg_m : {0.0, 16.0, 1e8}) {
      Mission mission;
      mission.max_lateral_accel_deg_s2 = accel_deg_s2;
      const DurationBounds b =
          LegDurationBounds(mission, PlanarUav::State(0, 0, 0), PlanarUav::State(leg_m, 0, 1.0));
      EXPECT_GT(b.min_s, 0.0) << accel_deg_s2 << " " << leg_m;
      EXPECT_LE(b.min_s, b.max_s) << accel_deg_s2 << " " << leg_m;
      EXPECT_LE(b.max_s, kMaxSegmentDuration_s) << accel_deg_s2 << " " << leg_m;
    }
  }
  Mission paper;  // 16 m at 1 m/s and 30 "deg/s^2": half the straight time to a few times it
  const DurationBounds b =
      LegDurationBounds(paper, PlanarUav::State(0, 0, 0), PlanarUav::State(16, 0, 0));
  EXPECT_DOUBLE_EQ(b.min_s, 8.0);
  EXPECT_GT(b.max_s, 32.0);
  EXPECT_LT(b.max_s, 32.0 + 2 * M_PI / (30 * M_PI / 180) + 1e-9);
}

TEST(ZoneSolveTest, MalformedZonesAreRefusedByField) {
  Mission mission = DiscMission(60);
  mission.zones[0].radius_m = -1.0;
  mission.zones[0].margin_m = std::nan("");
  Zone bow;
  bow.shape = Zone::Shape::kPolygon;
  bow.vertices_m = {{20, 20}, {21, 21}, {21, 20}, {20, 21}};
  Zone line;
  line.shape = Zone::Shape::kPolygon;
  line.vertices_m = {{30, 30}, {31, 31}};
  mission.zones.push_back(bow);
  mission.zones.push_back(line);
  const std::vector<FieldViolation> violations = MissionViolations(mission);
  std::vector<std::string> fields;
  for (const auto& v : violations) fields.push_back(v.field);
  EXPECT_EQ(fields,
            (std::vector<std::string>{"zones[0].margin_m", "zones[0].circle.radius_m",
                                      "zones[1].polygon.vertices", "zones[2].polygon.vertices"}));
}

}  // namespace
}  // namespace mspddp
