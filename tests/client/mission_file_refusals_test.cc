// What real files contain is tolerated (a BOM, CRLF, extra fields, integers, nulls, trailing
// whitespace and empty lines); what cannot be read is refused naming the item and field in the
// file's own terms.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "client/mission_file.h"
#include "gtest/gtest.h"
#include "tests/client/mission_test_util.h"

namespace mspddp::mission_test {
namespace {

using planner::v1::PlanRequest;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The message names the file and contains every part.
void ExpectRefusal(const std::string& text, const std::vector<std::string>& parts) {
  const std::string message = Refusal(text, "m.plan");
  EXPECT_TRUE(absl::StartsWith(message, "mission m.plan: ")) << message;
  for (const std::string& part : parts) {
    EXPECT_TRUE(absl::StrContains(message, part)) << "'" << part << "' not in: " << message;
  }
}

TEST(MissionFileRefusalsTest, ToleratesBomCrlfExtraFieldsIntegersAndNulls) {
  std::vector<std::string> warnings;
  absl::StatusOr<PlanRequest> r = client::ReadMissionFile(TestData("odd_bom_crlf.plan"), &warnings);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_DOUBLE_EQ(r->home().latitude_deg(), 47.0);
  ASSERT_EQ(r->waypoints_size(), 1);
  EXPECT_TRUE(r->waypoints(0).heading_free());
  EXPECT_DOUBLE_EQ(r->goal_geo().altitude_m(), 120.5);
  EXPECT_DOUBLE_EQ(r->goal_geo().heading_deg(), 90.0);
  EXPECT_DOUBLE_EQ(r->goal_acceptance_radius_m(), 10.0);
  EXPECT_DOUBLE_EQ(r->vehicle().speed_m_s(), 18.0);
  EXPECT_TRUE(warnings.empty());
}

TEST(MissionFileRefusalsTest, WaypointsWithSpacesTrailingWhitespaceAndEmptyLines) {
  std::vector<std::string> warnings;
  absl::StatusOr<PlanRequest> r = client::ReadMissionFile(TestData("spaces.waypoints"), &warnings);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->request_id(), "spaces");
  EXPECT_DOUBLE_EQ(r->home().altitude_m(), 500.0);  // line 0: AMSL, whatever its frame
  ASSERT_EQ(r->waypoints_size(), 1);
  EXPECT_TRUE(r->waypoints(0).heading_free());
  EXPECT_DOUBLE_EQ(r->waypoints(0).acceptance_radius_m(), 5.0);
  EXPECT_DOUBLE_EQ(r->goal_geo().longitude_deg(), 8.001);
  // The same with a BOM.
  absl::StatusOr<PlanRequest> bom = Read(
      "\xEF\xBB\xBFQGC WPL 110\r\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t500\t1\r\n"
      "1\t0\t3\t16\t0\t0\t0\t0\t47.001\t8\t100\t1\r\n",
      nullptr, "bom.waypoints");
  ASSERT_TRUE(bom.ok()) << bom.status();
  EXPECT_DOUBLE_EQ(bom->goal_geo().latitude_deg(), 47.001);
}

TEST(MissionFileRefusalsTest, CoordinatesOutOfRangeOrNotFiniteNameTheParam) {
  ExpectRefusal(
      Plan({Wp(0.001, 0), Wp(0.002, 0), Wp(0.003, 0), Item(16, 3, "[0,0,0,null,95,8,1]")}),
      {"mission.items[3].params[4]: latitude 95 out of range"});
  ExpectRefusal(Plan({Item(16, 3, "[0,0,0,null,47,181,1]")}),
                {"mission.items[0].params[5]: longitude 181 out of range"});
  ExpectRefusal(Plan({Item(16, 3, "[0,0,0,null,47,null,1]")}),
                {"mission.items[0].params[5]: longitude nan is not a finite number"});
  ExpectRefusal(Plan({Item(16, 3, "[0,0,0,null,47,8,null]")}),
                {"mission.items[0].params[6]: altitude nan is not finite"});
  ExpectRefusal(Plan({Item(16, 3, "[0,0,0,null,0,0,50]")}),
                {"mission.items[0]: latitude 0 and longitude 0: the position is not set"});
  ExpectRefusal(Plan({Wp(0.001, 0, 100, 3, "null", -2)}),
                {"mission.items[0].params[1]: acceptance radius -2 m"});
  const std::string legacy = R"({"fileType": "Plan", "mission": {"plannedHomePosition": [47, 8, 5],
      "items": [{"type": "SimpleItem", "command": 16, "frame": 3, "params": [0, 0, 0, 0],
                 "coordinate": [-91, 8, 50]}]}})";
  ExpectRefusal(legacy, {"mission.items[0].coordinate[0]: latitude -91 out of range"});
  ExpectRefusal(R"({"fileType": "Plan", "mission": {"plannedHomePosition": [47, 200, 5],
                    "items": []}})",
                {"mission.plannedHomePosition[1]: longitude 200 out of range"});
}

TEST(MissionFileRefusalsTest, TerrainAltitudesAndLocalFramesAreRefusedNamingTheItem) {
  for (int frame : {10, 11}) {
    ExpectRefusal(Plan({Wp(0.001, 0), Wp(0.002, 0, 50, frame)}),
                  {absl::StrCat("mission.items[1]: frame ", frame,
                                " (terrain) is not supported: the planner has no terrain model")});
  }
  ExpectRefusal(Plan({Wp(0.001, 0, 50, 0, "null", 0, R"("AltitudeMode": 3)")}),
                {"mission.items[0].AltitudeMode: AltitudeMode 3 (calculated above terrain) is not "
                 "supported: the planner has no terrain model"});
  ExpectRefusal(Plan({Wp(0.001, 0, 50, 3, "null", 0, R"("AltitudeMode": 4)")}),
                {"mission.items[0].AltitudeMode: AltitudeMode 4 (terrain frame)"});
  ExpectRefusal(Plan({Wp(0.001, 0, 50, 3)}, R"("globalPlanAltitudeMode": 4)"),
                {"mission.globalPlanAltitudeMode: AltitudeMode 4 (terrain frame)"});
  ExpectRefusal(Plan({Wp(0.001, 0, 50, 1)}),
                {"mission.items[0]: frame 1 (LOCAL_NED) is not supported"});
  const std::string message = Refusal(ReadText(TestData("terrain.waypoints")), "terrain.waypoints");
  EXPECT_EQ(message,
            "mission terrain.waypoints: line 6 (item 4): frame 10 (terrain) is not supported: the "
            "planner has no terrain model");
}

TEST(MissionFileRefusalsTest, UnsupportedItemsAndTooFewPointsAreRefused) {
  ExpectRefusal(Plan({Wp(0.001, 0), Item(19, 3, "[30, 0, 50, 0, 47.002, 8, 50]")}),
                {"mission.items[1]: command 19 (NAV_LOITER_TIME) is not supported"});
  ExpectRefusal(Plan({Item(178, 2, "[1, 15, -1, 0, 0, 0, 0]")}),
                {"mission.items: no NAV_WAYPOINT, LAND or RTL item: a plan needs at least a goal"});
  ExpectRefusal(Plan({Item(22, 3, "[0,0,0,null,0,0,30]"), Item(20, 2, "[0,0,0,0,0,0,0]")}),
                {"mission.items: the goal is where the plan starts and there is no waypoint"});
  ExpectRefusal(Plan({Wp(0.001, 0), Item(21, 3, "[0,0,0,null,47.002,8,0]"), Wp(0.003, 0)}),
                {"mission.items[2]: command 16 (NAV_WAYPOINT) after the NAV_LAND at "
                 "mission.items[1]"});
  ExpectRefusal(Plan({Wp(0.001, 0), Item(22, 3, "[0,0,0,null,0,0,30]")}),
                {"mission.items[1]: NAV_TAKEOFF after the first item"});
  ExpectRefusal(Plan({R"({"type": "ComplexItem", "complexItemType": "StructureScan"})"}),
                {"mission.items[0]: ComplexItem \"StructureScan\" is not supported"});
  ExpectRefusal(Plan({Item(16, 3, "[0, 0, 0, null, 47.001, 8]")}),
                {"mission.items[0].params: 7 values expected, found 6"});
  ExpectRefusal(Plan({Item(16, 3, R"([0, 0, 0, null, "47.001", 8, 10])")}),
                {"mission.items[0].params[4]: a number expected, found string"});
  ExpectRefusal(Plan({R"({"type": "Waypoint", "command": 16})"}),
                {"mission.items[0].type: \"Waypoint\" is neither SimpleItem nor ComplexItem"});
  ExpectRefusal(R"({"fileType": "Plan", "mission": {"items": []}})",
                {"mission.plannedHomePosition: missing"});
  ExpectRefusal(Plan({Wp(0.001, 0)}, R"("cruiseSpeed": -3)"),
                {"mission.cruiseSpeed: -3 m/s: must be > 0"});
  ExpectRefusal(Plan({Wp(0.001, 0)}, "",
                     R"("geoFence": {"polygons": [{"inclusion": true,
                         "polygon": [[47.0, 8.0], [47.1, 8.0]]}]})"),
                {"geoFence.polygons[0].polygon: 2 vertices: a polygon needs at least 3"});
  ExpectRefusal(Plan({Wp(0.001, 0)}, "",
                     R"("geoFence": {"circles": [{"inclusion": false,
                         "circle": {"center": [47.0, 8.0], "radius": 0}}]})"),
                {"geoFence.circles[0].circle.radius: 0 m: must be > 0"});
}

// A survey ComplexItem is read as the simple items QGroundControl saved with it.
TEST(MissionFileRefusalsTest, SurveyComplexItemIsReadAsItsTransectItems) {
  std::vector<std::string> warnings;
  const std::string survey = absl::StrCat(
      R"({"type": "ComplexItem", "complexItemType": "survey", "version": 5,
      "TransectStyleComplexItem": {"Items": [)",
      Wp(0.001, 0), ", ", Item(206, 2, "[25, 0, 1, 0, 0, 0, 0]"), ", ", Wp(0.001, 0.001), "]}}");
  absl::StatusOr<PlanRequest> r = Read(Plan({survey, Wp(0.002, 0.002)}), &warnings);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->waypoints_size(), 2);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_TRUE(absl::StrContains(warnings[0], "mission.items[0]: survey read as its 3 items"))
      << warnings[0];
  EXPECT_TRUE(absl::StrContains(warnings[1], "skipped 1 mission item (DO_/camera commands"))
      << warnings[1];
  EXPECT_TRUE(absl::StrContains(warnings[1], "mission.items[0].TransectStyleComplexItem.Items[1]"))
      << warnings[1];
}

TEST(MissionFileRefusalsTest, WaypointsFileLinesAreNamedByLineAndItem) {
  const std::string head = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t500\t1\n";
  EXPECT_EQ(Refusal(head + "1\t0\t3\t16\t0\t0\t0\t0\t47.001\t8\t100\n", "w.waypoints"),
            "mission w.waypoints: line 3: 11 fields, 12 expected (index current frame command p1 "
            "p2 p3 p4 lat lon alt autocontinue)");
  EXPECT_EQ(Refusal(head + "1\t0\t3\t16\t0\t0\t0\t0\t95\t8\t100\t1\n", "w.waypoints"),
            "mission w.waypoints: line 3 (item 1) column 9: latitude 95 out of range [-90, 90]");
  EXPECT_EQ(Refusal(head + "1\t0\t3\t16\t0\t0\t0\t0\t47.001\tx\t100\t1\n", "w.waypoints"),
            "mission w.waypoints: line 3 (item 1) column 10: \"x\" is not a number");
  EXPECT_EQ(Refusal("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t0\t0\t0\t1\n", "w.waypoints"),
            "mission w.waypoints: line 2 (item 0): home at latitude 0 and longitude 0: the home "
            "position is not set");
  EXPECT_EQ(Refusal("QGC WPL 110\n", "w.waypoints"),
            "mission w.waypoints: the file: no item lines: line 2 must be the home position");
  EXPECT_EQ(Refusal("QGC WPL 999\n", "w.waypoints"),
            "mission w.waypoints: line 1: \"QGC WPL 999\": QGC WPL 110 expected");
}

TEST(MissionFileRefusalsTest, ProjectJsonStillReadAndOtherFilesNamed) {
  std::vector<std::string> warnings;
  absl::StatusOr<PlanRequest> json =
      client::ReadMissionFile(Example("scenario2_mspddp.json"), &warnings);
  ASSERT_TRUE(json.ok()) << json.status();
  EXPECT_EQ(json->waypoints_size(), 2);
  EXPECT_FALSE(json->has_home());
  EXPECT_TRUE(absl::StrContains(Refusal(R"({"start": {"x_m": 1}, "top_speed_knots": 3})"),
                                "not a PlanRequest in protobuf JSON"));
  EXPECT_TRUE(absl::StrContains(Refusal("{\"fileType\": \"Plan\",\n \"mission\": [1,}"),
                                "not valid JSON: parse error at line 2, column"));
  EXPECT_TRUE(absl::StrContains(Refusal(Plan({Item(16, 3, "[0, 0, 0, null, 47, 8, 1e400]")})),
                                "not valid JSON: number overflow parsing '1e400'"));
  EXPECT_TRUE(absl::StrContains(Refusal(R"({"fileType": "GeoFence"})"),
                                "fileType \"GeoFence\" is not supported"));
  EXPECT_TRUE(absl::StrContains(Refusal("<kml></kml>"), "neither JSON"));
  absl::StatusOr<PlanRequest> missing = client::ReadMissionFile("/nonexistent/m.plan", &warnings);
  EXPECT_TRUE(absl::StrContains(missing.status().message(), "cannot open the file"));
}

}  // namespace
}  // namespace mspddp::mission_test
