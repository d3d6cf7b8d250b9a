// Mission files read by content: the sample .plan (current and legacy layout) and .waypoints give
// the same geographic request; frames and AltitudeModes convert to one altitude reference; yaw,
// acceptance radius, takeoff, land and RTL; DO_/camera items counted in one warning; geofences.
#include "client/mission_file.h"

#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "gtest/gtest.h"
#include "tests/client/mission_test_util.h"

namespace mspddp::mission_test {
namespace {

using planner::v1::PlanRequest;

constexpr double kSurveyHomeLat = 47.3977419, kSurveyHomeLon = 8.5455938;

PlanRequest ReadOk(const std::string& path, std::vector<std::string>* warnings) {
  absl::StatusOr<PlanRequest> r = client::ReadMissionFile(path, warnings);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : PlanRequest();
}

PlanRequest ReadTextOk(const std::string& text, std::vector<std::string>* warnings = nullptr) {
  absl::StatusOr<PlanRequest> r = Read(text, warnings);
  EXPECT_TRUE(r.ok()) << r.status() << "\n" << text;
  return r.ok() ? *r : PlanRequest();
}

int CountContaining(const std::vector<std::string>& lines, const std::string& part) {
  int n = 0;
  for (const std::string& line : lines) n += absl::StrContains(line, part) ? 1 : 0;
  return n;
}

TEST(MissionFileTest, SurveyPlanGivesHomeTakeoffStartWaypointsGoalAndCruiseSpeed) {
  std::vector<std::string> warnings;
  const PlanRequest r = ReadOk(Example("survey.plan"), &warnings);
  EXPECT_EQ(r.request_id(), "survey");
  EXPECT_DOUBLE_EQ(r.home().latitude_deg(), kSurveyHomeLat);
  EXPECT_DOUBLE_EQ(r.home().longitude_deg(), kSurveyHomeLon);
  EXPECT_DOUBLE_EQ(r.home().altitude_m(), 488.0);
  EXPECT_EQ(r.altitude_reference(), planner::v1::ALTITUDE_REFERENCE_HOME);
  // TAKEOFF at home, 50 m; its yaw is null: the first leg's bearing (due north).
  EXPECT_DOUBLE_EQ(r.start_geo().latitude_deg(), kSurveyHomeLat);
  EXPECT_DOUBLE_EQ(r.start_geo().altitude_m(), 50.0);
  EXPECT_NEAR(r.start_geo().heading_deg(), 0.0, 1e-9);
  // 8 NAV_WAYPOINTs, no LAND: the last is the goal.
  ASSERT_EQ(r.waypoints_size(), 7);
  EXPECT_TRUE(r.waypoints(0).heading_free());
  EXPECT_FALSE(r.waypoints(1).heading_free());
  EXPECT_DOUBLE_EQ(r.waypoints(1).geo_pose().heading_deg(), 90.0);
  EXPECT_DOUBLE_EQ(r.waypoints(2).acceptance_radius_m(), 25.0);
  EXPECT_DOUBLE_EQ(r.waypoints(0).acceptance_radius_m(), 0.0);
  EXPECT_DOUBLE_EQ(r.waypoints(3).geo_pose().heading_deg(), 270.0);
  EXPECT_DOUBLE_EQ(r.waypoints(0).geo_pose().altitude_m(), 80.0);
  EXPECT_NEAR(r.goal_geo().latitude_deg(), 47.4026909, 1e-12);
  EXPECT_DOUBLE_EQ(r.goal_geo().altitude_m(), 80.0);
  // The last leg flies west: the goal's heading (its yaw is null).
  EXPECT_NEAR(r.goal_geo().heading_deg(), 270.0, 0.01);
  EXPECT_FALSE(r.goal_heading_free());
  EXPECT_DOUBLE_EQ(r.vehicle().speed_m_s(), 15.0);
  EXPECT_EQ(r.zones_size(), 0);
  // DO_CHANGE_SPEED, DO_MOUNT_CONTROL and two DO_SET_CAM_TRIGG_DIST: one line counts them.
  ASSERT_EQ(CountContaining(warnings, "skipped"), 1) << absl::StrJoin(warnings, "\n");
  EXPECT_EQ(CountContaining(warnings, "skipped 4 mission items (DO_/camera commands"), 1)
      << absl::StrJoin(warnings, "\n");
  EXPECT_EQ(CountContaining(warnings, "mission.items[1] 178 (DO_CHANGE_SPEED)"), 1);
}

TEST(MissionFileTest, LegacyLayoutAndWaypointsFileGiveTheSameMission) {
  std::vector<std::string> warnings;
  const PlanRequest plan = ReadOk(Example("survey.plan"), &warnings);
  for (const char* other : {"survey_legacy.plan", "survey.waypoints"}) {
    std::vector<std::string> other_warnings;
    const PlanRequest r = ReadOk(Example(other), &other_warnings);
    SCOPED_TRACE(other);
    EXPECT_EQ(CountContaining(other_warnings, "skipped 4 mission items"), 1);
    EXPECT_EQ(r.altitude_reference(), plan.altitude_reference());
    EXPECT_DOUBLE_EQ(r.home().altitude_m(), plan.home().altitude_m());
    ASSERT_EQ(r.waypoints_size(), plan.waypoints_size());
    for (int i = 0; i < r.waypoints_size(); ++i) {
      const auto &a = r.waypoints(i), &b = plan.waypoints(i);
      EXPECT_NEAR(a.geo_pose().latitude_deg(), b.geo_pose().latitude_deg(), 1e-9) << i;
      EXPECT_NEAR(a.geo_pose().longitude_deg(), b.geo_pose().longitude_deg(), 1e-9) << i;
      EXPECT_DOUBLE_EQ(a.geo_pose().altitude_m(), b.geo_pose().altitude_m()) << i;
      EXPECT_EQ(a.heading_free(), b.heading_free()) << i;
      EXPECT_DOUBLE_EQ(a.geo_pose().heading_deg(), b.geo_pose().heading_deg()) << i;
      EXPECT_DOUBLE_EQ(a.acceptance_radius_m(), b.acceptance_radius_m()) << i;
    }
    EXPECT_NEAR(r.start_geo().heading_deg(), plan.start_geo().heading_deg(), 1e-9);
    EXPECT_NEAR(r.goal_geo().latitude_deg(), plan.goal_geo().latitude_deg(), 1e-9);
  }
  // A .waypoints file has no cruise speed.
  EXPECT_EQ(ReadOk(Example("survey.waypoints"), &warnings).vehicle().speed_m_s(), 0.0);
}

// Each frame's altitude: 0 and 5 AMSL, 3 and 6 above home. With any item above home the request
// is relative to home (AMSL - home's 500 m); with all AMSL (start at home: 500 m) it is AMSL.
TEST(MissionFileTest, EachFrameConvertsToTheRequestsAltitudeReference) {
  for (int amsl_frame : {0, 5}) {
    for (int relative_frame : {3, 6}) {
      SCOPED_TRACE(absl::StrCat("frames ", amsl_frame, " and ", relative_frame));
      const PlanRequest mixed =
          ReadTextOk(Plan({Wp(0.001, 0, 620, amsl_frame), Wp(0.002, 0, 90, relative_frame)}));
      EXPECT_EQ(mixed.altitude_reference(), planner::v1::ALTITUDE_REFERENCE_HOME);
      EXPECT_DOUBLE_EQ(mixed.start_geo().altitude_m(), 0.0);
      ASSERT_EQ(mixed.waypoints_size(), 1);
      EXPECT_DOUBLE_EQ(mixed.waypoints(0).geo_pose().altitude_m(), 120.0);
      EXPECT_DOUBLE_EQ(mixed.goal_geo().altitude_m(), 90.0);
    }
    const PlanRequest amsl =
        ReadTextOk(Plan({Wp(0.001, 0, 620, amsl_frame), Wp(0.002, 0, 630, amsl_frame)}));
    EXPECT_EQ(amsl.altitude_reference(), planner::v1::ALTITUDE_REFERENCE_AMSL);
    EXPECT_DOUBLE_EQ(amsl.start_geo().altitude_m(), kHomeAmsl);
    EXPECT_DOUBLE_EQ(amsl.waypoints(0).geo_pose().altitude_m(), 620.0);
    EXPECT_DOUBLE_EQ(amsl.goal_geo().altitude_m(), 630.0);
  }
}

// QGroundControl reads an item's AltitudeMode (1 relative, 2 AMSL) over its frame; an item without
// one takes globalPlanAltitudeMode unless that is 0 (mixed); 5 (none) leaves the frame.
TEST(MissionFileTest, AltitudeModeOverridesTheFrameAndGlobalModeFillsIn) {
  const PlanRequest item_mode =
      ReadTextOk(Plan({Wp(0.001, 0, 620, 3, "null", 0, R"("AltitudeMode": 2)"),
                       Wp(0.002, 0, 80, 0, "null", 0, R"("AltitudeMode": 1)")}));
  EXPECT_EQ(item_mode.altitude_reference(), planner::v1::ALTITUDE_REFERENCE_HOME);
  EXPECT_DOUBLE_EQ(item_mode.waypoints(0).geo_pose().altitude_m(), 120.0);
  EXPECT_DOUBLE_EQ(item_mode.goal_geo().altitude_m(), 80.0);
  const PlanRequest global = ReadTextOk(
      Plan({Wp(0.001, 0, 620, 3), Wp(0.002, 0, 80, 3, "null", 0, R"("AltitudeMode": 1)")},
           R"("globalPlanAltitudeMode": 2)"));
  EXPECT_DOUBLE_EQ(global.waypoints(0).geo_pose().altitude_m(), 120.0);
  EXPECT_DOUBLE_EQ(global.goal_geo().altitude_m(), 80.0);
  const PlanRequest mixed = ReadTextOk(
      Plan({Wp(0.001, 0, 620, 0, "null", 0, R"("AltitudeMode": 5)"), Wp(0.002, 0, 80, 3)},
           R"("globalPlanAltitudeMode": 0)"));
  EXPECT_DOUBLE_EQ(mixed.waypoints(0).geo_pose().altitude_m(), 120.0);
  EXPECT_DOUBLE_EQ(mixed.goal_geo().altitude_m(), 80.0);
}

TEST(MissionFileTest, YawNullOrNanIsHeadingFreeAndANumberIsACompassHeading) {
  const PlanRequest qgc =
      ReadTextOk(Plan({Wp(0.001, 0, 100, 3, "null"), Wp(0.002, 0, 100, 3, "45"), Wp(0.003, 0)}));
  ASSERT_EQ(qgc.waypoints_size(), 2);
  EXPECT_TRUE(qgc.waypoints(0).heading_free());
  EXPECT_FALSE(qgc.waypoints(1).heading_free());
  EXPECT_DOUBLE_EQ(qgc.waypoints(1).geo_pose().heading_deg(), 45.0);
  const PlanRequest mp = ReadTextOk(
      "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t500\t1\n"
      "1\t0\t3\t16\t0\t0\t0\tnan\t47.001\t8\t100\t1\n"
      "2\t0\t3\t16\t0\t0\t0\t-30\t47.002\t8\t100\t1\n3\t0\t3\t16\t0\t0\t0\t0\t47.003\t8\t100\t1\n");
  ASSERT_EQ(mp.waypoints_size(), 2);
  EXPECT_TRUE(mp.waypoints(0).heading_free());
  EXPECT_FALSE(mp.waypoints(1).heading_free());
  EXPECT_DOUBLE_EQ(mp.waypoints(1).geo_pose().heading_deg(), -30.0);
  EXPECT_DOUBLE_EQ(mp.goal_geo().heading_deg(), 0.0);  // yaw 0 given: north, not free
}

TEST(MissionFileTest, AcceptanceRadiusIsParam2AndTheGoalKeepsIts) {
  const PlanRequest r =
      ReadTextOk(Plan({Wp(0.001, 0, 100, 3, "null", 30), Wp(0.002, 0, 100, 3, "null", 0),
                       Wp(0.003, 0, 100, 3, "null", 12.5)}));
  ASSERT_EQ(r.waypoints_size(), 2);
  EXPECT_DOUBLE_EQ(r.waypoints(0).acceptance_radius_m(), 30.0);
  EXPECT_DOUBLE_EQ(r.waypoints(1).acceptance_radius_m(), 0.0);
  EXPECT_DOUBLE_EQ(r.goal_acceptance_radius_m(), 12.5);
}

TEST(MissionFileTest, TakeoffAndLandAreStartAndGoalWithLegBearingsWhereNoYaw) {
  // TAKEOFF with a position and a yaw; LAND east of the last waypoint, no yaw.
  const std::string takeoff = Item(22, 3, "[15, 0, 0, 10, 47.0005, 8.0, 40]");
  const std::string land = Item(21, 3, "[0, 0, 0, null, 47.002, 8.002, 0]");
  const PlanRequest r = ReadTextOk(Plan({takeoff, Wp(0.001, 0), Wp(0.002, 0), land}));
  EXPECT_DOUBLE_EQ(r.start_geo().latitude_deg(), 47.0005);
  EXPECT_DOUBLE_EQ(r.start_geo().altitude_m(), 40.0);
  EXPECT_DOUBLE_EQ(r.start_geo().heading_deg(), 10.0);
  ASSERT_EQ(r.waypoints_size(), 2);  // every NAV_WAYPOINT is a waypoint
  EXPECT_DOUBLE_EQ(r.goal_geo().longitude_deg(), 8.002);
  EXPECT_DOUBLE_EQ(r.goal_geo().altitude_m(), 0.0);
  EXPECT_NEAR(r.goal_geo().heading_deg(), 90.0, 0.01);  // the last leg flies east
  // ArduPilot's TAKEOFF and LAND without a position: at home, and at the last waypoint.
  const PlanRequest ap =
      ReadTextOk(Plan({Item(22, 3, "[0, 0, 0, 0, 0, 0, 30]"), Wp(0, 0.001), Wp(0.001, 0.001),
                       Item(21, 3, "[0, 0, 0, null, 0, 0, 0]")}));
  EXPECT_DOUBLE_EQ(ap.start_geo().latitude_deg(), kHomeLat);
  EXPECT_DOUBLE_EQ(ap.start_geo().longitude_deg(), kHomeLon);
  EXPECT_DOUBLE_EQ(ap.start_geo().altitude_m(), 30.0);
  EXPECT_DOUBLE_EQ(ap.start_geo().heading_deg(), 0.0);  // yaw 0 given
  ASSERT_EQ(ap.waypoints_size(), 1);
  EXPECT_DOUBLE_EQ(ap.goal_geo().latitude_deg(), kHomeLat + 0.001);
  EXPECT_NEAR(ap.goal_geo().heading_deg(), 0.0, 1e-9);  // the last leg flies north
  // No TAKEOFF: from home at home's altitude, heading along the first leg (east here).
  const PlanRequest none = ReadTextOk(Plan({Wp(0, 0.001), Wp(0.001, 0.001)}));
  EXPECT_DOUBLE_EQ(none.start_geo().latitude_deg(), kHomeLat);
  EXPECT_DOUBLE_EQ(none.start_geo().altitude_m(), 0.0);
  EXPECT_NEAR(none.start_geo().heading_deg(), 90.0, 0.01);
}

TEST(MissionFileTest, ReturnToLaunchEndsOverHome) {
  const PlanRequest r = ReadTextOk(
      Plan({Wp(0.002, 0, 100), Wp(0.002, 0.002, 120), Item(20, 2, "[0, 0, 0, 0, 0, 0, 0]")}));
  ASSERT_EQ(r.waypoints_size(), 2);
  EXPECT_DOUBLE_EQ(r.goal_geo().latitude_deg(), kHomeLat);
  EXPECT_DOUBLE_EQ(r.goal_geo().longitude_deg(), kHomeLon);
  EXPECT_DOUBLE_EQ(r.goal_geo().altitude_m(), 120.0);
}

TEST(MissionFileTest, DoAndCameraCommandsAreSkippedWithOneWarningThatCountsThem) {
  std::vector<std::string> warnings;
  const PlanRequest r = ReadTextOk(
      Plan({Item(178, 2, "[1, 15, -1, 0, 0, 0, 0]"), Wp(0.001, 0),
            Item(206, 2, "[25, 0, 1, 0, 0, 0, 0]"), Item(2000, 2, "[0, 0, 1, 0, 0, 0, 0]"),
            Item(112, 2, "[5, 0, 0, 0, 0, 0, 0]"), Wp(0.002, 0), Item(203, 2, "[0,0,0,0,1,0,0]"),
            Item(530, 2, "[0, 1, 0, 0, 0, 0, 0]"), Item(93, 2, "[5, 0, 0, 0, 0, 0, 0]")}),
      &warnings);
  EXPECT_EQ(r.waypoints_size(), 1);
  ASSERT_EQ(warnings.size(), 1u) << absl::StrJoin(warnings, "\n");
  EXPECT_TRUE(absl::StartsWith(warnings[0], "skipped 7 mission items (DO_/camera commands"))
      << warnings[0];
  for (const char* named : {"mission.items[0] 178 (DO_CHANGE_SPEED)", "206", "2000", "112", "203",
                            "530", "mission.items[8] 93 (NAV_DELAY)"}) {
    EXPECT_TRUE(absl::StrContains(warnings[0], named)) << named << ": " << warnings[0];
  }
}

TEST(MissionFileTest, GeofencePolygonAndCircleBecomeZonesWithTheirInclusion) {
  std::vector<std::string> warnings;
  const PlanRequest r = ReadOk(Example("fenced.plan"), &warnings);
  ASSERT_EQ(r.zones_size(), 2);
  EXPECT_EQ(r.zones(0).name(), "geoFence.polygons[0]");
  EXPECT_TRUE(r.zones(0).inclusion());
  ASSERT_TRUE(r.zones(0).has_polygon());
  EXPECT_EQ(r.zones(0).polygon().vertices_geo_size(), 4);
  EXPECT_EQ(r.zones(1).name(), "geoFence.circles[0]");
  EXPECT_FALSE(r.zones(1).inclusion());
  ASSERT_TRUE(r.zones(1).has_circle());
  EXPECT_DOUBLE_EQ(r.zones(1).circle().radius_m(), 60.0);
  EXPECT_GT(r.zones(1).circle().center_geo().latitude_deg(), kSurveyHomeLat);
  // A closed ring loses its repeated vertex; an exclusion polygon; rally points warned about.
  const PlanRequest closed =
      ReadTextOk(Plan({Wp(0.001, 0), Wp(0.002, 0)}, "",
                      R"("geoFence": {"version": 2, "polygons": [{"inclusion": false, "version": 1,
               "polygon": [[47.01, 8.01], [47.01, 8.02], [47.02, 8.02], [47.01, 8.01]]}]},
              "rallyPoints": {"version": 2, "points": [[47.0, 8.0, 50], [47.1, 8.0, 50]]})"),
                 &warnings);
  ASSERT_EQ(closed.zones_size(), 1);
  EXPECT_FALSE(closed.zones(0).inclusion());
  EXPECT_EQ(closed.zones(0).polygon().vertices_geo_size(), 3);
  EXPECT_DOUBLE_EQ(closed.zones(0).polygon().vertices_geo(2).latitude_deg(), 47.02);
  EXPECT_EQ(CountContaining(warnings, "ignored 2 rally points (rallyPoints.points)"), 1);
}

}  // namespace
}  // namespace mspddp::mission_test
