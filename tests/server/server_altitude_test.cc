// Altitudes and wind over a real loopback channel: a 3D plan climbs within its limits and meets
// its waypoints' altitudes, one at a single altitude is the planar plan, a wind shows in every
// point's ground speed and course (read off the flown positions), a geographic mission with
// differing altitudes is planned in 3D, and malformed altitudes, winds and climb limits are
// refused naming their fields.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/support/error_details.h"
#include "tests/support/server_util.h"

namespace mspddp::server::testing {
namespace {

// Scenario 2 at altitudes (0, 20, 40, 30) m, in the server's default (continuous, hard) form:
// 20 m climbs in legs of ~15 s at 1 m/s need up to 2 m/s of climb.
pb::PlanRequest AltitudeRequest() {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_options()->clear_shooting();
  request.mutable_start()->set_z_m(0);
  request.mutable_waypoints(0)->mutable_pose()->set_z_m(20);
  request.mutable_waypoints(1)->mutable_pose()->set_z_m(40);
  request.mutable_goal()->set_z_m(30);
  request.mutable_vehicle()->set_max_climb_rate_m_s(2);
  request.mutable_vehicle()->set_max_sink_rate_m_s(2);
  return request;
}

class AltitudeTest : public ::testing::Test {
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
  static CallOutcome Call(const pb::PlanRequest& request) {
    auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server_->port()));
    return Plan(stub.get(), request);
  }
  static pb::PlanResult Solved(const pb::PlanRequest& request) {
    const CallOutcome outcome = Call(request);
    EXPECT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    return outcome.result() != nullptr ? *outcome.result() : pb::PlanResult{};
  }
  // The fields of the INVALID_ARGUMENT's BadRequest, in order.
  static std::vector<std::string> BadFields(const pb::PlanRequest& request) {
    const CallOutcome outcome = Call(request);
    EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << outcome.status.error_message();
    return BadRequestFields(outcome.status);
  }
  static PlannerServer* server_;
};
PlannerServer* AltitudeTest::server_ = nullptr;

TEST_F(AltitudeTest, ThreeDPlanClimbsWithinItsLimitsAndMeetsEveryAltitude) {
  const pb::PlanResult result = Solved(AltitudeRequest());
  ASSERT_EQ(result.status(), pb::PLAN_STATUS_CONVERGED) << result.message();
  ASSERT_EQ(result.waypoint_results_size(), 3);
  for (const auto& w : result.waypoint_results()) {
    EXPECT_TRUE(w.met());
    EXPECT_LT(std::abs(w.altitude_error_m()), 1e-3);
  }
  ASSERT_EQ(result.segments_size(), 3);
  for (const auto& s : result.segments()) EXPECT_LT(std::abs(s.end_defect().z_m()), 1e-3);
  ASSERT_GT(result.trajectory_size(), 100);
  EXPECT_DOUBLE_EQ(result.trajectory(0).z_m(), 0.0);
  EXPECT_NEAR(result.trajectory(result.trajectory_size() - 1).z_m(), 30.0, 1e-3);
  double highest_m = 0.0;
  for (int i = 0; i + 1 < result.trajectory_size(); ++i) {
    const pb::TrajectoryPoint& p = result.trajectory(i);
    const pb::TrajectoryPoint& next = result.trajectory(i + 1);
    highest_m = std::max(highest_m, p.z_m());
    EXPECT_LE(std::abs(p.climb_rate_m_s()), 2.0 + 1e-9) << "point " << i;
    // Forward Euler: the climb rate is the altitude's change over the step (none across the
    // shooting nodes, which coincide once converged).
    const double dt_s = next.t_s() - p.t_s();
    if (dt_s > 0) {
      EXPECT_NEAR((next.z_m() - p.z_m()) / dt_s, p.climb_rate_m_s(), 1e-6) << i;
    }
  }
  EXPECT_NEAR(highest_m, 40.0, 0.5);  // waypoint 2's altitude, not overshot
}

TEST_F(AltitudeTest, OneAltitudeEverywhereIsThePlanarPlan) {
  pb::PlanRequest level = AltitudeRequest();
  for (pb::Pose2D* pose : {level.mutable_start(), level.mutable_waypoints(0)->mutable_pose(),
                           level.mutable_waypoints(1)->mutable_pose(), level.mutable_goal()}) {
    pose->set_z_m(25);
  }
  pb::PlanRequest planar = AltitudeRequest();
  for (pb::Pose2D* pose : {planar.mutable_start(), planar.mutable_waypoints(0)->mutable_pose(),
                           planar.mutable_waypoints(1)->mutable_pose(), planar.mutable_goal()}) {
    pose->clear_z_m();
  }
  const pb::PlanResult a = Solved(level);
  const pb::PlanResult b = Solved(planar);
  ASSERT_EQ(a.status(), pb::PLAN_STATUS_CONVERGED) << a.message();
  ASSERT_EQ(b.status(), pb::PLAN_STATUS_CONVERGED) << b.message();
  EXPECT_NEAR(a.cost(), b.cost(), 1e-9 * std::abs(b.cost()));
  ASSERT_EQ(a.segments_size(), b.segments_size());
  for (int j = 0; j < a.segments_size(); ++j) {
    EXPECT_NEAR(a.segments(j).duration_s(), b.segments(j).duration_s(), 1e-9);
  }
  ASSERT_GT(a.trajectory_size(), 0);
  for (const auto& p : a.trajectory()) {
    ASSERT_DOUBLE_EQ(p.z_m(), 25.0);
    ASSERT_DOUBLE_EQ(p.climb_rate_m_s(), 0.0);
  }
  for (const auto& p : b.trajectory()) ASSERT_EQ(p.z_m(), 0.0);  // planar: no altitude
}

// The ground velocity the result reports is the one the flown positions show: each Euler step
// moves the point by the ground velocity times the step.
TEST_F(AltitudeTest, WindShowsInGroundSpeedAndCourseAsTheFlownPositionsMove) {
  for (const bool three_d : {false, true}) {
    SCOPED_TRACE(three_d ? "3D" : "planar");
    pb::PlanRequest request = three_d ? AltitudeRequest() : Scenario2Request();
    request.mutable_options()->clear_shooting();
    request.mutable_vehicle()->mutable_wind()->set_north_m_s(0.4);  // across the first legs
    const pb::PlanResult result = Solved(request);
    ASSERT_EQ(result.status(), pb::PLAN_STATUS_CONVERGED) << result.message();
    ASSERT_GT(result.trajectory_size(), 100);
    double slowest_m_s = 1e9, fastest_m_s = 0;
    for (int i = 0; i + 1 < result.trajectory_size(); ++i) {
      const pb::TrajectoryPoint& p = result.trajectory(i);
      const pb::TrajectoryPoint& next = result.trajectory(i + 1);
      const double dt_s = next.t_s() - p.t_s();
      if (!(dt_s > 0)) continue;
      const double east_m_s = (next.x_m() - p.x_m()) / dt_s;
      const double north_m_s = (next.y_m() - p.y_m()) / dt_s;
      EXPECT_NEAR(p.ground_speed_m_s(), std::hypot(east_m_s, north_m_s), 1e-6) << i;
      double course_deg = 90.0 - std::atan2(north_m_s, east_m_s) * 180.0 / std::numbers::pi;
      course_deg = std::fmod(course_deg + 360.0, 360.0);
      double off_deg = std::fmod(std::abs(p.course_deg() - course_deg), 360.0);
      EXPECT_LT(std::min(off_deg, 360.0 - off_deg), 1e-4) << i;
      slowest_m_s = std::min(slowest_m_s, p.ground_speed_m_s());
      fastest_m_s = std::max(fastest_m_s, p.ground_speed_m_s());
    }
    // Scenario 2 heads east to north: slower than the airspeed only where it heads south of
    // east (into the wind's component), up to 1.4 m/s heading north with the wind behind.
    EXPECT_LT(slowest_m_s, 1.0);
    EXPECT_GT(fastest_m_s, 1.3);
    for (const auto& w : result.waypoint_results()) EXPECT_TRUE(w.met());
  }
}

TEST_F(AltitudeTest, GeographicMissionWithDifferingAltitudesIsPlannedIn3D) {
  pb::PlanRequest local = Scenario2Request();
  local.mutable_options()->clear_shooting();
  pb::PlanRequest request = ToGeographicRequest(local, {0, 20, 40, 30});
  request.mutable_vehicle()->set_max_climb_rate_m_s(2);
  request.mutable_vehicle()->set_max_sink_rate_m_s(2);
  const pb::PlanResult result = Solved(request);
  ASSERT_EQ(result.status(), pb::PLAN_STATUS_CONVERGED) << result.message();
  ASSERT_GT(result.trajectory_size(), 100);
  const pb::TrajectoryPoint& last = result.trajectory(result.trajectory_size() - 1);
  EXPECT_NEAR(last.z_m(), 30.0, 1e-3);
  EXPECT_NEAR(last.altitude_m(), 30.0, 1e-3);  // relative to home, as the request's altitudes
  for (const auto& p : result.trajectory()) {
    EXPECT_NEAR(p.altitude_m(), p.z_m(), 1e-9);
    EXPECT_LE(std::abs(p.climb_rate_m_s()), 2.0 + 1e-9);
  }
}

TEST_F(AltitudeTest, ClimbTooSteepForTheLegsIsAMissNamingTheAltitude) {
  pb::PlanRequest request = AltitudeRequest();
  // 20 m at 0.1 m/s takes 200 s; the legs may take at most 38 s.
  request.mutable_vehicle()->set_max_climb_rate_m_s(0.1);
  request.mutable_options()->set_min_segment_duration_s(5);
  request.mutable_options()->set_max_segment_duration_s(38);
  const CallOutcome outcome = Call(request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  const pb::PlanResult& result = *outcome.result();
  EXPECT_NE(result.status(), pb::PLAN_STATUS_CONVERGED);
  EXPECT_NE(result.message().find("altitude off by"), std::string::npos) << result.message();
  ASSERT_EQ(result.waypoint_results_size(), 3);
  EXPECT_FALSE(result.waypoint_results(0).met());
  EXPECT_GT(std::abs(result.waypoint_results(0).altitude_error_m()), 10.0);
}

TEST_F(AltitudeTest, MalformedAltitudesWindsAndClimbLimitsAreRefusedNamingTheField) {
  pb::PlanRequest partial = AltitudeRequest();
  partial.mutable_waypoints(1)->mutable_pose()->clear_z_m();
  EXPECT_EQ(BadFields(partial), std::vector<std::string>{"waypoints[1].pose.z_m"});

  pb::PlanRequest no_start = AltitudeRequest();
  no_start.mutable_start()->clear_z_m();
  EXPECT_EQ(BadFields(no_start), (std::vector<std::string>{"waypoints[0].pose.z_m",
                                                           "waypoints[1].pose.z_m", "goal.z_m"}));

  pb::PlanRequest huge = AltitudeRequest();
  huge.mutable_goal()->set_z_m(std::nan(""));
  EXPECT_EQ(BadFields(huge), std::vector<std::string>{"goal.z_m"});

  pb::PlanRequest gale = AltitudeRequest();
  gale.mutable_vehicle()->mutable_wind()->set_east_m_s(0.6);
  gale.mutable_vehicle()->mutable_wind()->set_north_m_s(0.8);  // 1 m/s: the airspeed
  EXPECT_EQ(BadFields(gale), std::vector<std::string>{"vehicle.wind"});

  pb::PlanRequest nan_wind = AltitudeRequest();
  nan_wind.mutable_vehicle()->mutable_wind()->set_north_m_s(INFINITY);
  EXPECT_EQ(BadFields(nan_wind), std::vector<std::string>{"vehicle.wind.north_m_s"});

  pb::PlanRequest no_climb = AltitudeRequest();
  no_climb.mutable_vehicle()->set_max_climb_rate_m_s(0);
  no_climb.mutable_vehicle()->set_max_sink_rate_m_s(-1);
  EXPECT_EQ(BadFields(no_climb),
            (std::vector<std::string>{"vehicle.max_climb_rate_m_s", "vehicle.max_sink_rate_m_s"}));

  pb::PlanRequest weightless = AltitudeRequest();
  weightless.mutable_options()->set_climb_weight(0);
  EXPECT_EQ(BadFields(weightless), std::vector<std::string>{"options.climb_weight"});
}

}  // namespace
}  // namespace mspddp::server::testing
