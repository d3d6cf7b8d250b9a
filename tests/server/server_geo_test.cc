// Geographic requests: the geodesy (server/geo.h) against EPSG's published example, round trips,
// and a geographic mission planned over a real loopback channel against the same mission in local
// metres; the Vehicle's turn limit in each of its forms.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "server/convert.h"
#include "server/geo.h"
#include "tests/support/server_util.h"

namespace mspddp::server::testing {
namespace {

double Dms(double degrees, double minutes, double seconds) {
  return degrees + minutes / 60 + seconds / 3600;
}

// EPSG Guidance Note 7-2, method 9837 (geographic/topocentric conversions), its worked example.
TEST(GeoTest, EpsgTopocentricExampleToTheMillimetre) {
  const double origin_height_m = 200;
  const LocalFrame frame(55, 5, origin_height_m);
  const double height_m = 73;
  const EastNorthUp enu =
      frame.ToEnu(Dms(53, 48, 33.82), Dms(2, 7, 46.38), height_m - origin_height_m);
  EXPECT_NEAR(enu.east_m, -189013.869, 1e-3);
  EXPECT_NEAR(enu.north_m, -128642.040, 1e-3);
  // LocalCartesian's z, along the origin's normal: not the planner's altitude, which is the
  // height difference (-127 m here), 4 km above this z at 230 km from the origin.
  EXPECT_NEAR(enu.up_m, -4220.171, 1e-3);
  EXPECT_GT(std::abs(enu.up_m - (height_m - origin_height_m)), 4000);
}

TEST(GeoTest, LocalAndGeographicRoundTrip) {
  const LocalFrame frame(kHomeLatitude_deg, kHomeLongitude_deg, kHomeAltitude_m);
  for (double east_m : {-30000.0, -850.5, 0.0, 12.25, 4000.0, 50000.0}) {
    for (double north_m : {-42000.0, -3.5, 0.0, 777.0, 25000.0}) {
      for (double height_m : {-300.0, 0.0, 120.0, 2500.0}) {
        const LatLon p = frame.ToLatLon(east_m, north_m, height_m);
        const EastNorthUp enu = frame.ToEnu(p.latitude_deg, p.longitude_deg, height_m);
        EXPECT_NEAR(enu.east_m, east_m, 1e-6) << north_m << " " << height_m;
        EXPECT_NEAR(enu.north_m, north_m, 1e-6) << east_m << " " << height_m;
        const LatLon back = frame.ToLatLon(enu.east_m, enu.north_m, height_m);
        EXPECT_NEAR(back.latitude_deg, p.latitude_deg, 1e-9);
        EXPECT_NEAR(back.longitude_deg, p.longitude_deg, 1e-9);
      }
    }
  }
  // From geographic: a point ~20 km north-east and back.
  const double lat = kHomeLatitude_deg + 0.15, lon = kHomeLongitude_deg + 0.2;
  const EastNorthUp enu = frame.ToEnu(lat, lon, 80);
  EXPECT_GT(enu.east_m, 10000);
  EXPECT_GT(enu.north_m, 10000);
  const LatLon back = frame.ToLatLon(enu.east_m, enu.north_m, 80);
  EXPECT_NEAR(back.latitude_deg, lat, 1e-9);
  EXPECT_NEAR(back.longitude_deg, lon, 1e-9);
  // North is +y, east +x.
  EXPECT_GT(frame.ToEnu(kHomeLatitude_deg + 0.01, kHomeLongitude_deg, 0).north_m, 1000);
  EXPECT_NEAR(frame.ToEnu(kHomeLatitude_deg + 0.01, kHomeLongitude_deg, 0).east_m, 0, 1e-6);
  EXPECT_GT(frame.ToEnu(kHomeLatitude_deg, kHomeLongitude_deg + 0.01, 0).east_m, 700);
}

TEST(GeoTest, CompassHeadings) {
  EXPECT_DOUBLE_EQ(CompassToLocalHeadingDeg(0), 90);     // north is +y
  EXPECT_DOUBLE_EQ(CompassToLocalHeadingDeg(90), 0);     // east is +x
  EXPECT_DOUBLE_EQ(CompassToLocalHeadingDeg(180), -90);  // south
  EXPECT_DOUBLE_EQ(CompassToLocalHeadingDeg(270), 180);  // west, wrapped to (-180, 180]
  EXPECT_DOUBLE_EQ(CompassToLocalHeadingDeg(-90), 180);
  EXPECT_DOUBLE_EQ(CompassToLocalHeadingDeg(360 + 45), 45);
  for (double heading_deg : {-179.5, -90.0, -30.0, 0.0, 12.5, 90.0, 180.0}) {
    const double compass_deg = LocalToCompassHeadingDeg(heading_deg);
    EXPECT_GE(compass_deg, 0);
    EXPECT_LT(compass_deg, 360);
    EXPECT_NEAR(CompassToLocalHeadingDeg(compass_deg), heading_deg, 1e-12);
  }
  EXPECT_DOUBLE_EQ(LocalToCompassHeadingDeg(0), 90);
  EXPECT_DOUBLE_EQ(LocalToCompassHeadingDeg(90), 0);
  EXPECT_DOUBLE_EQ(LocalToCompassHeadingDeg(-90), 180);
}

class GeoPlanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ServerConfig config;
    config.workers = 2;
    server_ = StartLoopbackServer(config).release();
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static pb::PlanResult PlanOk(const pb::PlanRequest& request) {
    auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server_->port()));
    const CallOutcome outcome = Plan(stub.get(), request);
    EXPECT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    if (outcome.result() == nullptr) {
      ADD_FAILURE() << "no result";
      return {};
    }
    return *outcome.result();
  }
  static PlannerServer* server_;
};
PlannerServer* GeoPlanTest::server_ = nullptr;

void ExpectSameDurations(const pb::PlanResult& a, const pb::PlanResult& b, double tolerance_s) {
  ASSERT_EQ(a.segments_size(), b.segments_size());
  for (int k = 0; k < a.segments_size(); ++k) {
    EXPECT_NEAR(a.segments(k).duration_s(), b.segments(k).duration_s(), tolerance_s) << k;
  }
}

TEST_F(GeoPlanTest, GeographicScenario2PlansAsTheLocalOne) {
  ASSERT_NE(server_, nullptr);
  // Differing altitudes: both plan in 3D, the local request at the same z (climbs of up to 40 m
  // in legs of ~15 s need 4 m/s).
  pb::PlanRequest local = Scenario2Request();
  const std::vector<double> heights_m = {0, 40, 55, 30};  // start, two waypoints, goal
  local.mutable_vehicle()->set_max_climb_rate_m_s(4);
  local.mutable_vehicle()->set_max_sink_rate_m_s(4);
  const pb::PlanRequest geo = ToGeographicRequest(local, heights_m);
  local.mutable_start()->set_z_m(heights_m[0]);
  local.mutable_waypoints(0)->mutable_pose()->set_z_m(heights_m[1]);
  local.mutable_waypoints(1)->mutable_pose()->set_z_m(heights_m[2]);
  local.mutable_goal()->set_z_m(heights_m[3]);
  ASSERT_TRUE(IsGeographic(geo));
  const pb::PlanResult local_result = PlanOk(local);
  const pb::PlanResult geo_result = PlanOk(geo);
  ASSERT_EQ(geo_result.status(), local_result.status()) << geo_result.message();
  ExpectSameDurations(geo_result, local_result, 1e-6);
  EXPECT_NEAR(geo_result.cost(), local_result.cost(), 1e-6 * std::abs(local_result.cost()));

  ASSERT_EQ(geo_result.trajectory_size(), local_result.trajectory_size());
  ASSERT_GT(geo_result.trajectory_size(), 10);
  const LocalFrame frame(kHomeLatitude_deg, kHomeLongitude_deg, kHomeAltitude_m);
  for (int i = 0; i < geo_result.trajectory_size(); ++i) {
    const pb::TrajectoryPoint& g = geo_result.trajectory(i);
    const pb::TrajectoryPoint& l = local_result.trajectory(i);
    EXPECT_NEAR(g.x_m(), l.x_m(), 1e-6) << i;
    EXPECT_NEAR(g.y_m(), l.y_m(), 1e-6) << i;
    // The geographic point maps back to the local one.
    EXPECT_NEAR(std::abs(g.latitude_deg() - kHomeLatitude_deg), 0, 1e-3) << i;  // ~30 m away
    const EastNorthUp enu = frame.ToEnu(g.latitude_deg(), g.longitude_deg(), g.altitude_m());
    EXPECT_NEAR(enu.east_m, l.x_m(), 1e-6) << i;
    EXPECT_NEAR(enu.north_m, l.y_m(), 1e-6) << i;
    EXPECT_NEAR(CompassToLocalHeadingDeg(g.course_deg()), std::remainder(l.heading_deg(), 360.0),
                1e-6)
        << i;
    EXPECT_GE(g.course_deg(), 0);
    EXPECT_LT(g.course_deg(), 360);
    // The planned altitude, relative to home as the request's.
    EXPECT_NEAR(g.altitude_m(), l.z_m(), 1e-6) << i;
    EXPECT_NEAR(g.z_m(), l.z_m(), 1e-6) << i;
    EXPECT_EQ(l.latitude_deg(), 0);  // a local request's points carry none
  }
  EXPECT_NEAR(geo_result.trajectory(0).altitude_m(), heights_m.front(), 1e-9);
  // The paper's penalised ends: each segment's end altitude off its waypoint's by its z defect,
  // which is small.
  ASSERT_EQ(geo_result.segments_size(), 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(geo_result.segments(k).end_defect().z_m()), 0.05) << k;
    EXPECT_NEAR(geo_result.segments(k).end_defect().z_m(),
                local_result.segments(k).end_defect().z_m(), 1e-6)
        << k;
  }
  EXPECT_NEAR(geo_result.trajectory(geo_result.trajectory_size() - 1).altitude_m(),
              heights_m.back() + geo_result.segments(2).end_defect().z_m(), 1e-9);
  // Scenario 2 starts heading +x, east: a compass course of 90.
  EXPECT_NEAR(geo_result.trajectory(0).course_deg(), 90, 1e-9);
}

TEST_F(GeoPlanTest, AmslAltitudesArePlannedAsRelativeAndReportedAmsl) {
  ASSERT_NE(server_, nullptr);
  pb::PlanRequest relative = ToGeographicRequest(Scenario2Request(), {10, 20, 30, 40});
  pb::PlanRequest amsl = relative;
  amsl.set_altitude_reference(pb::ALTITUDE_REFERENCE_AMSL);
  amsl.mutable_start_geo()->set_altitude_m(kHomeAltitude_m + 10);
  amsl.mutable_waypoints(0)->mutable_geo_pose()->set_altitude_m(kHomeAltitude_m + 20);
  amsl.mutable_waypoints(1)->mutable_geo_pose()->set_altitude_m(kHomeAltitude_m + 30);
  amsl.mutable_goal_geo()->set_altitude_m(kHomeAltitude_m + 40);
  const pb::PlanResult r = PlanOk(relative);
  const pb::PlanResult a = PlanOk(amsl);
  ExpectSameDurations(a, r, 1e-9);
  ASSERT_EQ(a.trajectory_size(), r.trajectory_size());
  for (int i = 0; i < a.trajectory_size(); ++i) {
    EXPECT_NEAR(a.trajectory(i).altitude_m(), r.trajectory(i).altitude_m() + kHomeAltitude_m, 1e-9);
    EXPECT_NEAR(a.trajectory(i).latitude_deg(), r.trajectory(i).latitude_deg(), 1e-12);
  }
}

// A small fixed wing at 15 m/s with a 30 deg bank, in each form of the turn limit.
pb::PlanRequest FixedWingRequest() {
  pb::PlanRequest request = Scenario2Request();
  auto scale = [](pb::Pose2D* p) {
    p->set_x_m(15 * p->x_m());
    p->set_y_m(15 * p->y_m());
  };
  scale(request.mutable_start());
  for (auto& w : *request.mutable_waypoints()) scale(w.mutable_pose());
  scale(request.mutable_goal());
  request.mutable_vehicle()->set_speed_m_s(15);
  request.mutable_options()->set_shooting(pb::SHOOTING_CONTINUOUS);
  request.mutable_options()->set_steps_per_segment(60);
  request.set_omit_trajectory(true);
  return request;
}

TEST_F(GeoPlanTest, BankAngleAccelerationAndTurnRadiusGiveTheSamePlan) {
  ASSERT_NE(server_, nullptr);
  const double speed_m_s = 15;
  const double accel_m_s2 = kStandardGravity_m_s2 * std::tan(30 * std::numbers::pi / 180);
  pb::PlanRequest bank = FixedWingRequest();
  bank.mutable_vehicle()->set_max_bank_angle_deg(30);
  pb::PlanRequest accel = FixedWingRequest();
  accel.mutable_vehicle()->set_max_lateral_accel_m_s2(accel_m_s2);
  pb::PlanRequest radius = FixedWingRequest();
  radius.mutable_vehicle()->set_min_turn_radius_m(speed_m_s * speed_m_s / accel_m_s2);
  pb::PlanRequest deprecated = FixedWingRequest();  // 324.4 "deg/s^2" (see the proto)
  deprecated.mutable_vehicle()->set_max_lateral_accel_deg_s2(accel_m_s2 * 180 / std::numbers::pi);
  pb::PlanRequest two = FixedWingRequest();  // two forms that agree are accepted
  two.mutable_vehicle()->set_max_bank_angle_deg(30);
  two.mutable_vehicle()->set_min_turn_radius_m(speed_m_s * speed_m_s / accel_m_s2);
  pb::PlanRequest physical_in_old_field = FixedWingRequest();  // the 5.66 "deg/s^2"
  physical_in_old_field.mutable_vehicle()->set_max_lateral_accel_deg_s2(accel_m_s2);

  const pb::PlanResult reference = PlanOk(bank);
  ASSERT_EQ(reference.segments_size(), 3);
  for (const pb::PlanRequest* other : {&accel, &radius, &deprecated, &two}) {
    const pb::PlanResult result = PlanOk(*other);
    EXPECT_EQ(result.status(), reference.status()) << other->vehicle().DebugString();
    ExpectSameDurations(result, reference, 1e-6);
    EXPECT_NEAR(result.cost(), reference.cost(), 1e-6 * (1 + std::abs(reference.cost())));
  }
  // The old field read as the physical value is 57 times tighter: another plan.
  const pb::PlanResult tight = PlanOk(physical_in_old_field);
  double difference_s = 0;
  for (int k = 0; k < tight.segments_size() && k < reference.segments_size(); ++k) {
    difference_s += std::abs(tight.segments(k).duration_s() - reference.segments(k).duration_s());
  }
  EXPECT_GT(difference_s + std::abs(tight.cost() - reference.cost()), 1e-3);
}

TEST(GeoConvertTest, TurnLimitsAndTheirFields) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_vehicle()->set_speed_m_s(15);
  request.mutable_vehicle()->set_max_bank_angle_deg(30);
  const Mission mission = ToMission(request);
  EXPECT_NEAR(mission.max_lateral_accel_deg_s2,
              kStandardGravity_m_s2 * std::tan(std::numbers::pi / 6) * 180 / std::numbers::pi,
              1e-9);
  EXPECT_NEAR(mission.max_lateral_accel_deg_s2, 324.4, 0.05);  // the figure
  EXPECT_EQ(ToRequestField("max_lateral_accel_deg_s2", request), "vehicle.max_bank_angle_deg");
  request.mutable_vehicle()->clear_max_bank_angle_deg();
  EXPECT_EQ(ToRequestField("max_lateral_accel_deg_s2", request),
            "vehicle.max_lateral_accel_deg_s2");
  const pb::PlanRequest geo = ToGeographicRequest(Scenario2Request());
  EXPECT_EQ(ToRequestField("waypoints[1].x_m", geo), "waypoints[1].geo_pose");
  EXPECT_EQ(ToRequestField("start.heading_deg", geo), "start_geo.heading_deg");
  EXPECT_EQ(ToRequestField("goal.y_m", geo), "goal_geo");
  EXPECT_EQ(ToRequestField("goal.acceptance_radius_m", geo), "goal_acceptance_radius_m");
  EXPECT_EQ(ToRequestField("waypoints[1].x_m", Scenario2Request()), "waypoints[1].pose.x_m");
}

}  // namespace
}  // namespace mspddp::server::testing
