// --export-plan and --geojson (client/export_plan.h, client/geojson.h, client/densify.h): the
// densification's rule on a known path (a straight, a half circle, a straight), the plan file's
// QGroundControl layout parsed back, the GeoJSON's [lon, lat] order, verdicts and closed rings,
// and the real mspddp-client writing both for examples/missions/survey_geographic.json (and
// refusing --export-plan for a local mission, exit 2).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "GeographicLib/Geodesic.hpp"
#include "client/densify.h"
#include "client/export_plan.h"
#include "client/geo_frame.h"
#include "client/geojson.h"
#include "client/mission_file.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/client/cli_runner.h"
#include "tests/support/process_util.h"

namespace mspddp::client {
namespace {

using nlohmann::json;
using planner::v1::PlanRequest;
using planner::v1::PlanResult;
using planner::v1::TrajectoryPoint;

constexpr double kPi = std::numbers::pi;
constexpr double kSpeed_m_s = 15.0;
constexpr double kTurnRadius_m = 50.0;

TrajectoryPoint Point(double t_s, double x_m, double y_m, double heading_deg) {
  TrajectoryPoint p;
  p.set_t_s(t_s);
  p.set_x_m(x_m);
  p.set_y_m(y_m);
  p.set_heading_deg(heading_deg);
  return p;
}

// 600 m east along y = 0, a left half circle of radius 50 m, 600 m back west along y = 100; a
// point every 1.5 m (0.1 s at 15 m/s). Headings wrap to (-180, 180].
std::vector<TrajectoryPoint> StraightArcStraight(std::vector<int>* arc_indices) {
  std::vector<TrajectoryPoint> t;
  const double step_m = kSpeed_m_s * 0.1;
  double s_m = 0;
  auto add = [&](double x, double y, double h) {
    t.push_back(Point(s_m / kSpeed_m_s, x, y, std::remainder(h, 360.0)));
    s_m += step_m;
  };
  for (double x = 0; x < 600; x += step_m) add(x, 0, 0);
  const int arc_steps = static_cast<int>(std::round(kPi * kTurnRadius_m / step_m));
  for (int k = 0; k < arc_steps; ++k) {
    const double a = kPi * k / arc_steps;
    if (arc_indices) arc_indices->push_back(static_cast<int>(t.size()));
    add(600 + kTurnRadius_m * std::sin(a), kTurnRadius_m - kTurnRadius_m * std::cos(a),
        a * 180 / kPi);
  }
  for (double x = 600; x > 0; x -= step_m) add(x, 2 * kTurnRadius_m, 180);
  return t;
}

double DistanceToSegment(const TrajectoryPoint& p, const TrajectoryPoint& a,
                         const TrajectoryPoint& b) {
  const double dx = b.x_m() - a.x_m(), dy = b.y_m() - a.y_m();
  const double l2 = dx * dx + dy * dy;
  const double s =
      l2 > 0 ? std::clamp(((p.x_m() - a.x_m()) * dx + (p.y_m() - a.y_m()) * dy) / l2, 0.0, 1.0)
             : 0.0;
  return std::hypot(p.x_m() - a.x_m() - s * dx, p.y_m() - a.y_m() - s * dy);
}

double Chord(const TrajectoryPoint& a, const TrajectoryPoint& b) {
  return std::hypot(b.x_m() - a.x_m(), b.y_m() - a.y_m());
}

TEST(DensifyTest, DenseInTheTurnSparseOnTheStraights) {
  std::vector<int> arc;
  const std::vector<TrajectoryPoint> t = StraightArcStraight(&arc);
  const DensifyOptions options;
  const std::vector<DensePoint> kept = DensifyPath(t, {}, options);
  ASSERT_GE(kept.size(), 4u);
  EXPECT_EQ(kept.front().index, 0);
  EXPECT_EQ(kept.back().index, static_cast<int>(t.size()) - 1);
  double arc_spacing_m = 0, straight_spacing_m = 0;
  int arc_chords = 0, straight_chords = 0;
  for (size_t k = 1; k < kept.size(); ++k) {
    const int a = kept[k - 1].index, b = kept[k].index;
    const double chord_m = Chord(t[a], t[b]);
    // In the turn (both ends on the arc) or on a straight (neither).
    const bool a_arc = a >= arc.front() && a <= arc.back();
    const bool b_arc = b >= arc.front() && b <= arc.back();
    if (a_arc && b_arc) arc_spacing_m += chord_m, ++arc_chords;
    if (!a_arc && !b_arc) straight_spacing_m += chord_m, ++straight_chords;
    // Max spacing honoured (along the path, within one sample).
    EXPECT_LE(t[b].t_s() * kSpeed_m_s - t[a].t_s() * kSpeed_m_s,
              options.max_spacing_m + 1.5 + 1e-9);
  }
  ASSERT_GT(arc_chords, 0);
  ASSERT_GT(straight_chords, 0);
  arc_spacing_m /= arc_chords;
  straight_spacing_m /= straight_chords;
  // 15 deg on a 50 m radius: ~13 m; straights: ~200 m.
  EXPECT_LT(arc_spacing_m, 16.0);
  EXPECT_GT(arc_spacing_m, 8.0);
  EXPECT_GT(straight_spacing_m, 150.0);
  EXPECT_GT(straight_spacing_m, 8 * arc_spacing_m);
  // 180 deg at <= 15 deg a chord: at least 12 chords in the turn.
  EXPECT_GE(arc_chords, 11);
}

TEST(DensifyTest, EveryTrajectoryPointNearTheWaypointPolylineAndRadiiBounded) {
  const std::vector<TrajectoryPoint> t = StraightArcStraight(nullptr);
  const DensifyOptions options;
  const std::vector<DensePoint> kept = DensifyPath(t, {}, options);
  for (size_t k = 1; k < kept.size(); ++k) {
    const int a = kept[k - 1].index, b = kept[k].index;
    for (int i = a; i <= b; ++i) {
      EXPECT_LE(DistanceToSegment(t[i], t[a], t[b]), options.max_cross_track_m + 1e-9)
          << "point " << i << " between items at " << a << " and " << b;
    }
  }
  for (size_t k = 0; k < kept.size(); ++k) {
    const double r = kept[k].acceptance_radius_m;
    EXPECT_LE(r, 255.0);
    EXPECT_GE(r, options.min_acceptance_radius_m);
    // Neighbouring acceptance circles do not overlap: the vehicle cannot skip a point.
    if (k > 0) {
      EXPECT_LE(r, std::max(Chord(t[kept[k - 1].index], t[kept[k].index]) / 2,
                            options.min_acceptance_radius_m) +
                       1e-9);
    }
    // Every kept point lies on the trajectory (it is a trajectory point), so its acceptance circle
    // holds the path's corner there.
    EXPECT_GE(kept[k].index, 0);
  }
}

TEST(DensifyTest, MustKeepPointsAndMaxSpacingAreHonoured) {
  const std::vector<TrajectoryPoint> t = StraightArcStraight(nullptr);
  DensifyOptions options;
  options.max_spacing_m = 50;
  const std::vector<int> must = {7, 123, 500};
  const std::vector<DensePoint> kept = DensifyPath(t, must, options);
  for (int m : must) {
    EXPECT_TRUE(std::any_of(kept.begin(), kept.end(), [&](const DensePoint& d) {
      return d.index == m;
    })) << m;
  }
  for (size_t k = 1; k < kept.size(); ++k) {
    EXPECT_LE(Chord(t[kept[k - 1].index], t[kept[k].index]), 50.0 + 1e-9);
  }
  // A long straight alone: acceptance radii capped at 255 m.
  std::vector<TrajectoryPoint> line;
  for (int i = 0; i <= 2000; ++i) line.push_back(Point(i, 10.0 * i, 0, 0));
  options.max_spacing_m = 5000;
  for (const DensePoint& d : DensifyPath(line, {}, options)) {
    EXPECT_LE(d.acceptance_radius_m, 255.0);
  }
}

// A geographic request around home (47.397 N, 8.545 E, 488 m AMSL) and a made-up result: the
// straight-arc-straight path in two segments, its points converted with GeographicLib.
struct GeoCase {
  PlanRequest request;
  PlanResult result;
};

GeoCase MakeGeoCase(planner::v1::AltitudeReference reference) {
  GeoCase c;
  PlanRequest& r = c.request;
  r.set_request_id("geo-case");
  r.mutable_home()->set_latitude_deg(47.397);
  r.mutable_home()->set_longitude_deg(8.545);
  r.mutable_home()->set_altitude_m(488);
  r.set_altitude_reference(reference);
  const double base_m = reference == planner::v1::ALTITUDE_REFERENCE_AMSL ? 488.0 : 0.0;
  std::vector<TrajectoryPoint> t = StraightArcStraight(nullptr);
  const GeoFrame frame(r.home());
  const int half = static_cast<int>(t.size()) / 2;
  for (size_t i = 0; i < t.size(); ++i) {
    const GeoPoint g = frame.ToGeo(t[i].x_m(), t[i].y_m());
    t[i].set_latitude_deg(g.latitude_deg);
    t[i].set_longitude_deg(g.longitude_deg);
    t[i].set_altitude_m(base_m + 50.0 + 0.01 * static_cast<double>(i) / 3.0);
    *c.result.add_trajectory() = t[i];
  }
  auto geo_pose = [&](const TrajectoryPoint& p, planner::v1::GeoPose* g) {
    g->set_latitude_deg(p.latitude_deg());
    g->set_longitude_deg(p.longitude_deg());
    g->set_altitude_m(p.altitude_m());
    g->set_heading_deg(90 - p.heading_deg());
  };
  geo_pose(t.front(), r.mutable_start_geo());
  geo_pose(t[half], r.add_waypoints()->mutable_geo_pose());
  r.mutable_waypoints(0)->set_acceptance_radius_m(5);
  geo_pose(t.back(), r.mutable_goal_geo());
  c.result.add_segments()->set_duration_s(t[half].t_s());
  c.result.add_segments()->set_duration_s(t.back().t_s() - t[half].t_s());
  c.result.set_status(planner::v1::PLAN_STATUS_WAYPOINTS_MISSED);
  auto* met = c.result.add_waypoint_results();
  met->set_met(true);
  met->set_miss_distance_m(0.2);
  met->set_arrival_time_s(t[half].t_s());
  auto* missed = c.result.add_waypoint_results();
  missed->set_met(false);
  missed->set_miss_distance_m(12.5);
  missed->set_arrival_time_s(t.back().t_s());
  // A no-fly circle 120 m north of home and a polygon fence.
  auto* circle = r.add_zones();
  circle->set_name("mast");
  circle->set_margin_m(10);
  const GeoPoint mast = frame.ToGeo(300, 50);
  circle->mutable_circle()->mutable_center_geo()->set_latitude_deg(mast.latitude_deg);
  circle->mutable_circle()->mutable_center_geo()->set_longitude_deg(mast.longitude_deg);
  circle->mutable_circle()->set_radius_m(30);
  auto* fence = r.add_zones();
  fence->set_name("fence");
  fence->set_inclusion(true);
  // Clockwise seen from above: the GeoJSON writer turns it counter-clockwise.
  for (const auto& [x, y] :
       std::vector<std::pair<double, double>>{{-100, -100}, {-100, 250}, {800, 250}, {800, -100}}) {
    const GeoPoint g = frame.ToGeo(x, y);
    auto* v = fence->mutable_polygon()->add_vertices_geo();
    v->set_latitude_deg(g.latitude_deg);
    v->set_longitude_deg(g.longitude_deg);
  }
  return c;
}

json ParsePlan(const GeoCase& c) {
  absl::StatusOr<std::string> text = QgcPlanJson(c.request, c.result);
  EXPECT_TRUE(text.ok()) << text.status();
  return json::parse(text.ok() ? *text : "{}");
}

TEST(ExportPlanTest, QGroundControlLayoutWithTheDensifiedPoints) {
  const GeoCase c = MakeGeoCase(planner::v1::ALTITUDE_REFERENCE_HOME);
  const json plan = ParsePlan(c);
  EXPECT_EQ(plan["fileType"], "Plan");
  EXPECT_EQ(plan["version"], 1);
  EXPECT_EQ(plan["groundStation"], "mspddp-planner");
  const json& mission = plan["mission"];
  EXPECT_EQ(mission["version"], 2);
  EXPECT_EQ(mission["vehicleType"], 1);
  EXPECT_EQ(mission["firmwareType"], kPlanFirmwareType);
  EXPECT_TRUE(mission["cruiseSpeed"].is_number());
  // No speed in the request: the mean speed along the points (the arc's chords a little short).
  EXPECT_NEAR(mission["cruiseSpeed"].get<double>(), kSpeed_m_s, 0.02);
  EXPECT_TRUE(mission["hoverSpeed"].is_number());
  ASSERT_EQ(mission["plannedHomePosition"].size(), 3u);
  EXPECT_EQ(mission["plannedHomePosition"][0].get<double>(), 47.397);
  EXPECT_EQ(mission["plannedHomePosition"][1].get<double>(), 8.545);
  EXPECT_EQ(mission["plannedHomePosition"][2].get<double>(), 488.0);
  const std::vector<TrajectoryPoint> t(c.result.trajectory().begin(), c.result.trajectory().end());
  std::vector<DensePoint> dense = DensifyPath(t, SegmentEndIndices(c.result));
  // Every densified point but the start (where the vehicle is when the mission begins).
  ASSERT_EQ(dense.front().index, 0);
  dense.erase(dense.begin());
  const json& items = mission["items"];
  ASSERT_EQ(items.size(), dense.size());
  for (size_t k = 0; k < items.size(); ++k) {
    const json& item = items[k];
    const TrajectoryPoint& p = t[dense[k].index];
    EXPECT_EQ(item["params"][1].get<double>(), dense[k].acceptance_radius_m);
    EXPECT_EQ(item["type"], "SimpleItem");
    EXPECT_EQ(item["command"], 16);
    EXPECT_EQ(item["frame"], 3);
    EXPECT_EQ(item["AltitudeMode"], 1);
    EXPECT_EQ(item["doJumpId"], static_cast<int>(k) + 1);
    EXPECT_EQ(item["autoContinue"], true);
    ASSERT_EQ(item["params"].size(), 7u);
    EXPECT_TRUE(item["params"][3].is_null());  // yaw free
    const double acceptance_m = item["params"][1].get<double>();
    EXPECT_GT(acceptance_m, 0);
    EXPECT_LE(acceptance_m, 255);
    EXPECT_NEAR(item["params"][4].get<double>(), p.latitude_deg(), 1e-9);
    EXPECT_NEAR(item["params"][5].get<double>(), p.longitude_deg(), 1e-9);
    // Exact doubles: read back bit for bit (the 1e-7 deg / 1 cm round trip has room to spare).
    EXPECT_EQ(item["params"][4].get<double>(), p.latitude_deg());
    EXPECT_EQ(item["params"][5].get<double>(), p.longitude_deg());
    EXPECT_EQ(item["params"][6].get<double>(), p.altitude_m());
    EXPECT_EQ(item["Altitude"].get<double>(), p.altitude_m());
  }
  // The waypoint (the first segment's end) is an item.
  const int half = static_cast<int>(t.size()) / 2;
  EXPECT_TRUE(std::any_of(dense.begin(), dense.end(),
                          [&](const DensePoint& d) { return d.index == half; }));
  // Zones as the geofence.
  const json& fence = plan["geoFence"];
  EXPECT_EQ(fence["version"], 2);
  ASSERT_EQ(fence["circles"].size(), 1u);
  EXPECT_EQ(fence["circles"][0]["inclusion"], false);
  EXPECT_EQ(fence["circles"][0]["circle"]["radius"].get<double>(), 30.0);
  EXPECT_EQ(fence["circles"][0]["circle"]["center"][0].get<double>(),
            c.request.zones(0).circle().center_geo().latitude_deg());
  ASSERT_EQ(fence["polygons"].size(), 1u);
  EXPECT_EQ(fence["polygons"][0]["inclusion"], true);
  EXPECT_EQ(fence["polygons"][0]["polygon"].size(), 4u);
  EXPECT_EQ(fence["polygons"][0]["polygon"][0][0].get<double>(),
            c.request.zones(1).polygon().vertices_geo(0).latitude_deg());
  EXPECT_EQ(plan["rallyPoints"]["version"], 2);
  EXPECT_TRUE(plan["rallyPoints"]["points"].is_array());
}

TEST(ExportPlanTest, AmslMissionIsWrittenInTheGlobalFrame) {
  const GeoCase c = MakeGeoCase(planner::v1::ALTITUDE_REFERENCE_AMSL);
  const json plan = ParsePlan(c);
  EXPECT_EQ(plan["mission"]["globalPlanAltitudeMode"], 2);
  for (const json& item : plan["mission"]["items"]) {
    EXPECT_EQ(item["frame"], 0);
    EXPECT_EQ(item["AltitudeMode"], 2);
    EXPECT_GT(item["params"][6].get<double>(), 488.0);
  }
}

// The exported plan read back by the importer (client/mission_file.h): its items' coordinates to
// 1e-7 deg and altitudes to 1 cm, in either altitude reference. The importer makes the last item
// the goal (there is no LAND) and starts at home.
TEST(ExportPlanTest, ImportedAgainGivesBackEveryItem) {
  for (const auto reference :
       {planner::v1::ALTITUDE_REFERENCE_HOME, planner::v1::ALTITUDE_REFERENCE_AMSL}) {
    const GeoCase c = MakeGeoCase(reference);
    const absl::StatusOr<std::string> text = QgcPlanJson(c.request, c.result);
    ASSERT_TRUE(text.ok()) << text.status();
    const json items = json::parse(*text)["mission"]["items"];
    std::vector<std::string> warnings;
    const absl::StatusOr<PlanRequest> back = ReadMissionText(*text, "exported.plan", &warnings);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    ASSERT_EQ(static_cast<size_t>(back->waypoints_size()) + 1, items.size());
    EXPECT_EQ(back->altitude_reference() == planner::v1::ALTITUDE_REFERENCE_AMSL,
              reference == planner::v1::ALTITUDE_REFERENCE_AMSL);
    EXPECT_EQ(back->home().latitude_deg(), c.request.home().latitude_deg());
    for (size_t k = 0; k < items.size(); ++k) {
      const planner::v1::GeoPose& pose =
          k + 1 < items.size() ? back->waypoints(static_cast<int>(k)).geo_pose() : back->goal_geo();
      EXPECT_NEAR(pose.latitude_deg(), items[k]["params"][4].get<double>(), 1e-7) << k;
      EXPECT_NEAR(pose.longitude_deg(), items[k]["params"][5].get<double>(), 1e-7) << k;
      EXPECT_NEAR(pose.altitude_m(), items[k]["params"][6].get<double>(), 0.01) << k;
      if (k + 1 < items.size()) {
        EXPECT_TRUE(back->waypoints(static_cast<int>(k)).heading_free()) << k;
        EXPECT_EQ(back->waypoints(static_cast<int>(k)).acceptance_radius_m(),
                  items[k]["params"][1].get<double>());
      }
    }
    // The trajectory points they came from, too (what the export promised to carry).
    const std::vector<TrajectoryPoint> t(c.result.trajectory().begin(),
                                         c.result.trajectory().end());
    std::vector<DensePoint> dense = DensifyPath(t, SegmentEndIndices(c.result));
    const TrajectoryPoint& last = t[dense.back().index];
    EXPECT_NEAR(back->goal_geo().latitude_deg(), last.latitude_deg(), 1e-7);
    EXPECT_NEAR(back->goal_geo().longitude_deg(), last.longitude_deg(), 1e-7);
    EXPECT_NEAR(back->goal_geo().altitude_m(), last.altitude_m(), 0.01);
    ASSERT_EQ(back->zones_size(), c.request.zones_size());
    // The file lists the fence's polygons before its circles.
    for (const auto& zone : back->zones()) {
      if (!zone.has_circle()) continue;
      EXPECT_EQ(zone.circle().center_geo().latitude_deg(),
                c.request.zones(0).circle().center_geo().latitude_deg());
      EXPECT_EQ(zone.circle().radius_m(), c.request.zones(0).circle().radius_m());
    }
  }
}

// A plan that does not keep its zones is not written as a mission a vehicle would fly.
TEST(ExportPlanTest, InfeasiblePlanIsRefused) {
  GeoCase c = MakeGeoCase(planner::v1::ALTITUDE_REFERENCE_HOME);
  ASSERT_TRUE(QgcPlanJson(c.request, c.result).ok());
  c.result.set_status(planner::v1::PLAN_STATUS_INFEASIBLE);
  const absl::StatusOr<std::string> text = QgcPlanJson(c.request, c.result);
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.status().message().find("does not keep its zones"), std::string::npos);
}

TEST(ExportPlanTest, LocalRequestIsRefused) {
  PlanRequest local;
  local.mutable_start()->set_x_m(0);
  local.mutable_goal()->set_x_m(100);
  PlanResult result;
  *result.add_trajectory() = Point(0, 0, 0, 0);
  EXPECT_EQ(CheckPlanExportable(local).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_FALSE(QgcPlanJson(local, result).ok());
  EXPECT_FALSE(PlanGeoJson(local, result).ok());
}

TEST(GeoJsonTest, FeatureCollectionInLonLatOrderWithVerdictsAndClosedRings) {
  const GeoCase c = MakeGeoCase(planner::v1::ALTITUDE_REFERENCE_HOME);
  absl::StatusOr<std::string> text = PlanGeoJson(c.request, c.result);
  ASSERT_TRUE(text.ok()) << text.status();
  const json g = json::parse(*text);
  EXPECT_EQ(g["type"], "FeatureCollection");
  const json& features = g["features"];
  // Trajectory, start, one waypoint, goal, two zones.
  ASSERT_EQ(features.size(), 6u);
  for (const json& f : features) EXPECT_EQ(f["type"], "Feature");
  const json& line = features[0];
  EXPECT_EQ(line["geometry"]["type"], "LineString");
  EXPECT_EQ(line["properties"]["kind"], "trajectory");
  ASSERT_EQ(line["geometry"]["coordinates"].size(),
            static_cast<size_t>(c.result.trajectory_size()));
  // [lon, lat]: the first point is home, 8.545 E 47.397 N.
  EXPECT_NEAR(line["geometry"]["coordinates"][0][0].get<double>(), 8.545, 1e-9);
  EXPECT_NEAR(line["geometry"]["coordinates"][0][1].get<double>(), 47.397, 1e-9);
  const int last = c.result.trajectory_size() - 1;
  EXPECT_EQ(line["geometry"]["coordinates"][last][0].get<double>(),
            c.result.trajectory(last).longitude_deg());
  EXPECT_EQ(line["properties"]["t_s"].size(), static_cast<size_t>(c.result.trajectory_size()));
  EXPECT_EQ(line["properties"]["t_s"][last].get<double>(), c.result.trajectory(last).t_s());
  EXPECT_EQ(line["properties"]["status"], "PLAN_STATUS_WAYPOINTS_MISSED");
  EXPECT_NEAR(line["properties"]["duration_s"].get<double>(), c.result.trajectory(last).t_s(),
              1e-9);
  EXPECT_EQ(features[1]["properties"]["kind"], "start");
  EXPECT_EQ(features[1]["geometry"]["type"], "Point");
  EXPECT_NEAR(features[1]["geometry"]["coordinates"][0].get<double>(), 8.545, 1e-9);
  const json& waypoint = features[2]["properties"];
  EXPECT_EQ(waypoint["kind"], "waypoint");
  EXPECT_EQ(waypoint["met"], true);
  EXPECT_EQ(waypoint["miss_distance_m"].get<double>(), 0.2);
  EXPECT_EQ(waypoint["acceptance_radius_m"].get<double>(), 5.0);
  const json& goal = features[3]["properties"];
  EXPECT_EQ(goal["kind"], "goal");
  EXPECT_EQ(goal["met"], false);
  EXPECT_EQ(goal["miss_distance_m"].get<double>(), 12.5);
  EXPECT_EQ(goal["arrival_time_s"].get<double>(), c.result.trajectory(last).t_s());
  // Zones: closed, counter-clockwise rings ([lon, lat] as x, y); the circle at its radius.
  const GeographicLib::Geodesic& wgs84 = GeographicLib::Geodesic::WGS84();
  for (int z = 0; z < 2; ++z) {
    const json& zone = features[4 + z];
    EXPECT_EQ(zone["geometry"]["type"], "Polygon");
    EXPECT_EQ(zone["properties"]["kind"], "zone");
    EXPECT_EQ(zone["properties"]["name"], c.request.zones(z).name());
    EXPECT_EQ(zone["properties"]["inclusion"], c.request.zones(z).inclusion());
    EXPECT_EQ(zone["properties"]["margin_m"].get<double>(), c.request.zones(z).margin_m());
    const json& ring = zone["geometry"]["coordinates"][0];
    ASSERT_GE(ring.size(), 4u);
    EXPECT_EQ(ring.front(), ring.back());
    double area = 0;
    for (size_t i = 0; i + 1 < ring.size(); ++i) {
      area += ring[i][0].get<double>() * ring[i + 1][1].get<double>() -
              ring[i + 1][0].get<double>() * ring[i][1].get<double>();
    }
    EXPECT_GT(area, 0) << "zone " << z << " is not counter-clockwise";
  }
  const json& circle_ring = features[4]["geometry"]["coordinates"][0];
  EXPECT_EQ(circle_ring.size(), static_cast<size_t>(kGeoJsonCircleVertices) + 1);
  const auto& center = c.request.zones(0).circle().center_geo();
  for (const json& p : circle_ring) {
    double distance_m = 0;
    wgs84.Inverse(center.latitude_deg(), center.longitude_deg(), p[1].get<double>(),
                  p[0].get<double>(), distance_m);
    EXPECT_NEAR(distance_m, 30.0, 1e-6);
  }
}

TEST(GeoFrameTest, PlaneAndGeoRoundTrip) {
  planner::v1::GeoPose home;
  home.set_latitude_deg(55);
  home.set_longitude_deg(5);
  home.set_altitude_m(200);
  const GeoFrame frame(home);
  for (const auto& [x, y] :
       std::vector<std::pair<double, double>>{{0, 0}, {1000, -2000}, {-15000, 7000}}) {
    const GeoPoint g = frame.ToGeo(x, y);
    const PlanePoint p = frame.ToPlane(g.latitude_deg, g.longitude_deg);
    EXPECT_NEAR(p.x_m, x, 1e-6);
    EXPECT_NEAR(p.y_m, y, 1e-6);
  }
}

// The plot's margin outline: a square grown and shrunk by 1 m, either winding.
TEST(GeoFrameTest, OffsetRingGrowsOutwardsWhateverTheWinding) {
  std::vector<PlanePoint> ccw = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  std::vector<PlanePoint> cw(ccw.rbegin(), ccw.rend());
  for (const auto& ring : {ccw, cw}) {
    for (double offset_m : {1.0, -1.0}) {
      const std::vector<PlanePoint> out = OffsetRing(ring, offset_m);
      ASSERT_EQ(out.size(), ring.size());
      for (size_t i = 0; i < ring.size(); ++i) {
        // Each corner moves diagonally away from (or towards) the centre (5, 5) by offset_m.
        EXPECT_NEAR(std::abs(out[i].x_m - 5), 5 + offset_m, 1e-9);
        EXPECT_NEAR(std::abs(out[i].y_m - 5), 5 + offset_m, 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace mspddp::client

namespace mspddp::client_test {
namespace {

using testing_util::ProcessResult;
using testing_util::ReadFile;
using testing_util::UniqueTempPath;

TEST(ClientExportCliTest, GeographicSurveyWritesPlanAndGeoJson) {
  const std::string plan_path = UniqueTempPath(".plan"), geojson_path = UniqueTempPath(".geojson");
  const ProcessResult r =
      Client({"plan", "--embedded", "--mission", Mission("survey_geographic.json"), "--progress",
              "none", "--export-plan", plan_path, "--geojson", geojson_path});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json plan = nlohmann::json::parse(ReadFile(plan_path));
  EXPECT_EQ(plan["fileType"], "Plan");
  const nlohmann::json& items = plan["mission"]["items"];
  // Two waypoints and the goal at least, and more along the turns.
  EXPECT_GT(items.size(), 3u);
  EXPECT_EQ(plan["mission"]["cruiseSpeed"].get<double>(), 15.0);
  // The first item near the start (home; the start itself is not an item), the last the goal
  // (met to well under a metre: 1e-5 deg).
  EXPECT_NEAR(items.front()["params"][4].get<double>(), 47.397, 2e-3);
  EXPECT_NEAR(items.front()["params"][5].get<double>(), 8.545, 3e-3);
  EXPECT_NEAR(items.back()["params"][4].get<double>(), 47.401451784, 1e-5);
  EXPECT_NEAR(items.back()["params"][5].get<double>(), 8.550563592, 1e-5);
  EXPECT_NEAR(items.back()["params"][6].get<double>(), 50.0, 0.01);
  // Each of the mission's waypoints is an item (met to well under a metre).
  // (Not structured bindings: clang 14 cannot capture them in the lambda.)
  for (const auto& point : std::vector<std::pair<double, double>>{{47.398618866, 8.54658951},
                                                                  {47.399428217, 8.549569897}}) {
    const double lat = point.first, lon = point.second;
    EXPECT_TRUE(std::any_of(items.begin(), items.end(),
                            [&](const nlohmann::json& item) {
                              return std::abs(item["params"][4].get<double>() - lat) < 1e-5 &&
                                     std::abs(item["params"][5].get<double>() - lon) < 1e-5;
                            }))
        << lat << ", " << lon;
  }
  for (const auto& item : items) {
    EXPECT_EQ(item["command"], 16);
    EXPECT_EQ(item["frame"], 3);
    EXPECT_LE(item["params"][1].get<double>(), 255.0);
  }
  const nlohmann::json g = nlohmann::json::parse(ReadFile(geojson_path));
  EXPECT_EQ(g["type"], "FeatureCollection");
  ASSERT_GE(g["features"].size(), 5u);  // trajectory, start, 2 waypoints, goal
  EXPECT_EQ(g["features"][0]["geometry"]["type"], "LineString");
  EXPECT_NEAR(g["features"][0]["geometry"]["coordinates"][0][0].get<double>(), 8.545, 1e-7);
  EXPECT_EQ(g["features"][2]["properties"]["met"], true);
}

TEST(ClientExportCliTest, LocalMissionIsAUsageErrorBeforeThePlan) {
  for (const char* flag : {"--export-plan", "--geojson"}) {
    const std::string path = UniqueTempPath(".out");
    const ProcessResult r =
        Client({"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--progress",
                "none", flag, path});
    EXPECT_EQ(r.exit_code, 2) << flag << "\n" << Describe(r);
    EXPECT_NE(r.err.find(std::string(flag) + ": needs a geographic mission"), std::string::npos)
        << r.err;
    EXPECT_EQ(r.out.find("PLAN_STATUS"), std::string::npos) << r.out;
    EXPECT_EQ(testing_util::RunProcess({"/usr/bin/test", "-e", path}).exit_code, 1) << path;
  }
}

TEST(ClientExportCliTest, UnwritableExportIsExitSevenNamingFlagAndPath) {
  for (const char* flag : {"--export-plan", "--geojson"}) {
    const std::string path = "/dev/null/out.file";
    const ProcessResult r =
        Client({"plan", "--embedded", "--mission", Mission("survey_geographic.json"), "--progress",
                "none", flag, path});
    EXPECT_EQ(r.exit_code, 7) << flag << "\n" << Describe(r);
    EXPECT_NE(r.err.find(std::string(flag) + ": " + path), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace mspddp::client_test
