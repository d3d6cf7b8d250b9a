// Bad requests end INVALID_ARGUMENT with a google.rpc.BadRequest naming each bad field, over a
// real loopback channel; and the pieces of the adapter (conversion, pool) on their own.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "core/mission.h"
#include "core/validation.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/support/error_details.h"
#include "server/convert.h"
#include "server/validate.h"
#include "server/worker_pool.h"
#include "tests/support/server_util.h"

namespace mspddp::server::testing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct BadCase {
  const char* name;
  std::function<void(pb::PlanRequest*)> spoil;
  const char* field;  // the expected BadRequest field path
};

const BadCase kBadCases[] = {
    {"nan_waypoint_x",
     [](pb::PlanRequest* r) {
       *r->add_waypoints() = r->waypoints(0);
       r->mutable_waypoints(2)->mutable_pose()->set_x_m(kNaN);
     },
     "waypoints[2].pose.x_m"},
    {"inf_start_heading", [](pb::PlanRequest* r) { r->mutable_start()->set_heading_deg(kInf); },
     "start.heading_deg"},
    {"nan_goal_y", [](pb::PlanRequest* r) { r->mutable_goal()->set_y_m(kNaN); }, "goal.y_m"},
    {"missing_goal", [](pb::PlanRequest* r) { r->clear_goal(); }, "goal"},
    {"missing_start", [](pb::PlanRequest* r) { r->clear_start(); }, "start"},
    {"waypoint_without_pose", [](pb::PlanRequest* r) { r->mutable_waypoints(1)->clear_pose(); },
     "waypoints[1].pose"},
    {"negative_speed",
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(-1);
       r->mutable_vehicle()->set_max_lateral_accel_deg_s2(30);
     },
     "vehicle.speed_m_s"},
    // Found by fuzz_plan_request: 1.3e284 m/s is finite but overflows the cost.
    {"absurd_speed",
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(1.3e284);
       r->mutable_vehicle()->set_max_lateral_accel_deg_s2(30);
     },
     "vehicle.speed_m_s"},
    {"denormal_speed",  // also found by fuzzing: the turn rate a_y / V overflows
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(1.27e-312);
       r->mutable_vehicle()->set_max_lateral_accel_deg_s2(30);
     },
     "vehicle.speed_m_s"},
    {"tiny_control_weight",
     [](pb::PlanRequest* r) { r->mutable_options()->set_control_weight(1e-300); },
     "options.control_weight"},
    {"absurd_lateral_accel",
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(1);
       r->mutable_vehicle()->set_max_lateral_accel_deg_s2(1e300);
     },
     "vehicle.max_lateral_accel_deg_s2"},
    {"absurd_waypoint_weight",
     [](pb::PlanRequest* r) { r->mutable_options()->set_waypoint_weight(1e300); },
     "options.waypoint_weight"},
    {"absurd_control_weight",
     [](pb::PlanRequest* r) { r->mutable_options()->set_control_weight(1e300); },
     "options.control_weight"},
    {"absurd_max_duration",
     [](pb::PlanRequest* r) { r->mutable_options()->set_max_segment_duration_s(1e300); },
     "options.max_segment_duration_s"},
    {"negative_lateral_accel",
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(1);
       r->mutable_vehicle()->set_max_lateral_accel_deg_s2(-30);
     },
     "vehicle.max_lateral_accel_deg_s2"},
    {"nan_speed",
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(kNaN);
       r->mutable_vehicle()->set_max_lateral_accel_deg_s2(30);
     },
     "vehicle.speed_m_s"},
    {"zero_steps", [](pb::PlanRequest* r) { r->mutable_options()->set_steps_per_segment(0); },
     "options.steps_per_segment"},
    {"too_many_steps",
     [](pb::PlanRequest* r) { r->mutable_options()->set_steps_per_segment(100001); },
     "options.steps_per_segment"},
    {"too_many_total_steps",
     [](pb::PlanRequest* r) {
       r->mutable_options()->set_steps_per_segment(100000);
       for (int i = 0; i < 20; ++i) *r->add_waypoints() = r->waypoints(0);  // 23 segments
     },
     "options.steps_per_segment"},
    {"too_many_waypoints",
     [](pb::PlanRequest* r) {
       for (int i = 0; i < 1000; ++i) *r->add_waypoints() = r->waypoints(0);
     },
     "waypoints"},
    {"min_above_max",
     [](pb::PlanRequest* r) {
       r->mutable_options()->set_min_segment_duration_s(20);
       r->mutable_options()->set_max_segment_duration_s(10);
     },
     "options.min_segment_duration_s"},
    {"min_above_default_max",
     [](pb::PlanRequest* r) { r->mutable_options()->set_min_segment_duration_s(40); },
     "options.min_segment_duration_s"},
    // Wrong by itself, so named by itself: not "min_segment_duration_s exceeds max".
    {"negative_max_duration",
     [](pb::PlanRequest* r) { r->mutable_options()->set_max_segment_duration_s(-2); },
     "options.max_segment_duration_s"},
    {"negative_max_duration_with_min",
     [](pb::PlanRequest* r) {
       r->mutable_options()->set_min_segment_duration_s(20);
       r->mutable_options()->set_max_segment_duration_s(-2);
     },
     "options.max_segment_duration_s"},
    {"negative_initial_duration",
     [](pb::PlanRequest* r) { r->mutable_options()->set_initial_segment_duration_s(-3); },
     "options.initial_segment_duration_s"},
    {"nan_control_weight",
     [](pb::PlanRequest* r) { r->mutable_options()->set_control_weight(kNaN); },
     "options.control_weight"},
    {"zero_min_duration",
     [](pb::PlanRequest* r) { r->mutable_options()->set_min_segment_duration_s(0); },
     "options.min_segment_duration_s"},
    {"inf_max_duration",
     [](pb::PlanRequest* r) { r->mutable_options()->set_max_segment_duration_s(kInf); },
     "options.max_segment_duration_s"},
    {"initial_outside_bounds",
     [](pb::PlanRequest* r) {
       r->mutable_options()->set_max_segment_duration_s(38);  // unset, each leg's would widen
       r->mutable_options()->set_initial_segment_duration_s(50);
     },
     "options.initial_segment_duration_s"},
    {"msddp_default_initial_outside_bounds",
     [](pb::PlanRequest* r) {
       r->mutable_options()->set_algorithm(pb::ALGORITHM_MSDDP);
       r->mutable_options()->set_max_segment_duration_s(10);  // below MSDDP's fixed 18 s
     },
     "options.initial_segment_duration_s"},
    {"zero_tolerance", [](pb::PlanRequest* r) { r->mutable_options()->set_tolerance(0); },
     "options.tolerance"},
    {"nan_tolerance", [](pb::PlanRequest* r) { r->mutable_options()->set_tolerance(kNaN); },
     "options.tolerance"},
    {"huge_max_iterations",
     [](pb::PlanRequest* r) { r->mutable_options()->set_max_iterations(100001); },
     "options.max_iterations"},
    {"nan_waypoint_weight",
     [](pb::PlanRequest* r) { r->mutable_options()->set_waypoint_weight(kNaN); },
     "options.waypoint_weight"},
    {"zero_max_iterations", [](pb::PlanRequest* r) { r->mutable_options()->set_max_iterations(0); },
     "options.max_iterations"},
    {"negative_waypoint_weight",
     [](pb::PlanRequest* r) { r->mutable_options()->set_waypoint_weight(-2); },
     "options.waypoint_weight"},
    {"zero_control_weight", [](pb::PlanRequest* r) { r->mutable_options()->set_control_weight(0); },
     "options.control_weight"},
    {"unknown_algorithm",
     [](pb::PlanRequest* r) { r->mutable_options()->set_algorithm(static_cast<pb::Algorithm>(7)); },
     "options.algorithm"},
    {"long_request_id", [](pb::PlanRequest* r) { r->set_request_id(std::string(200, 'x')); },
     "request_id"},
    {"zero_waypoint_tolerance",
     [](pb::PlanRequest* r) { r->mutable_options()->set_waypoint_tolerance_m(0); },
     "options.waypoint_tolerance_m"},
    {"nan_heading_tolerance",
     [](pb::PlanRequest* r) { r->mutable_options()->set_heading_tolerance_deg(kNaN); },
     "options.heading_tolerance_deg"},
    {"unknown_shooting",
     [](pb::PlanRequest* r) { r->mutable_options()->set_shooting(static_cast<pb::Shooting>(9)); },
     "options.shooting"},
    {"pinned_and_continuous_path",
     [](pb::PlanRequest* r) {
       r->mutable_options()->set_shooting(pb::SHOOTING_PINNED);
       r->mutable_options()->set_continuous_path(true);
     },
     "options.continuous_path"},
    {"negative_time_weight", [](pb::PlanRequest* r) { r->mutable_options()->set_time_weight(-1); },
     "options.time_weight"},
    {"nan_time_weight", [](pb::PlanRequest* r) { r->mutable_options()->set_time_weight(kNaN); },
     "options.time_weight"},
    {"negative_acceptance_radius",
     [](pb::PlanRequest* r) { r->mutable_waypoints(1)->set_acceptance_radius_m(-2); },
     "waypoints[1].acceptance_radius_m"},
    {"nan_acceptance_radius",
     [](pb::PlanRequest* r) { r->mutable_waypoints(0)->set_acceptance_radius_m(kNaN); },
     "waypoints[0].acceptance_radius_m"},
    {"infinite_goal_acceptance_radius",
     [](pb::PlanRequest* r) { r->set_goal_acceptance_radius_m(kInf); }, "goal_acceptance_radius_m"},
    // Geographic requests (ToGeographicRequest: scenario 2 at a home near Zurich).
    {"geo_pose_in_local_request",
     [](pb::PlanRequest* r) {
       *r->mutable_waypoints(1)->mutable_geo_pose() =
           ToGeographicRequest(*r).waypoints(1).geo_pose();
     },
     "waypoints[1].geo_pose"},
    {"local_pose_in_geographic_request",
     [](pb::PlanRequest* r) {
       const pb::Pose2D pose = r->waypoints(0).pose();
       *r = ToGeographicRequest(*r);
       *r->mutable_waypoints(0)->mutable_pose() = pose;
     },
     "waypoints[0].pose"},
    {"local_start_in_geographic_request",
     [](pb::PlanRequest* r) {
       const pb::Pose2D start = r->start();
       *r = ToGeographicRequest(*r);
       *r->mutable_start() = start;
     },
     "start"},
    {"geographic_without_home",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->clear_home();
     },
     "home"},
    {"geographic_without_goal",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->clear_goal_geo();
     },
     "goal_geo"},
    {"geographic_waypoint_without_pose",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->mutable_waypoints(1)->clear_geo_pose();
     },
     "waypoints[1].geo_pose"},
    {"latitude_out_of_range",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->mutable_waypoints(1)->mutable_geo_pose()->set_latitude_deg(95);
     },
     "waypoints[1].geo_pose.latitude_deg"},
    {"nan_goal_longitude",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->mutable_goal_geo()->set_longitude_deg(kNaN);
     },
     "goal_geo.longitude_deg"},
    {"longitude_out_of_range",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->mutable_start_geo()->set_longitude_deg(-180.5);
     },
     "start_geo.longitude_deg"},
    {"home_latitude_out_of_range",  // alone: not every pose again for its NaN conversion
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->mutable_home()->set_latitude_deg(-91);
     },
     "home.latitude_deg"},
    {"infinite_start_altitude",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->mutable_start_geo()->set_altitude_m(kInf);
     },
     "start_geo.altitude_m"},
    {"nan_compass_heading",
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->mutable_waypoints(0)->mutable_geo_pose()->set_heading_deg(kNaN);
     },
     "waypoints[0].geo_pose.heading_deg"},
    {"terrain_altitude_reference",  // there is none: an unknown value
     [](pb::PlanRequest* r) {
       *r = ToGeographicRequest(*r);
       r->set_altitude_reference(static_cast<pb::AltitudeReference>(3));
     },
     "altitude_reference"},
    // The Vehicle's turn limit in its forms.
    {"bank_angle_90", [](pb::PlanRequest* r) { r->mutable_vehicle()->set_max_bank_angle_deg(90); },
     "vehicle.max_bank_angle_deg"},
    {"negative_bank_angle",
     [](pb::PlanRequest* r) { r->mutable_vehicle()->set_max_bank_angle_deg(-20); },
     "vehicle.max_bank_angle_deg"},
    {"zero_turn_radius", [](pb::PlanRequest* r) { r->mutable_vehicle()->set_min_turn_radius_m(0); },
     "vehicle.min_turn_radius_m"},
    {"zero_lateral_accel_m_s2",
     [](pb::PlanRequest* r) { r->mutable_vehicle()->set_max_lateral_accel_m_s2(0); },
     "vehicle.max_lateral_accel_m_s2"},
    // Valid by itself, beyond the core's bound once converted: named as given.
    {"absurd_lateral_accel_m_s2",
     [](pb::PlanRequest* r) { r->mutable_vehicle()->set_max_lateral_accel_m_s2(1e300); },
     "vehicle.max_lateral_accel_m_s2"},
    {"bank_angle_contradicts_lateral_accel",
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(15);
       r->mutable_vehicle()->set_max_lateral_accel_m_s2(5.66);  // 30 deg is 5.6618 m/s^2
       r->mutable_vehicle()->set_max_bank_angle_deg(30);
     },
     "vehicle.max_bank_angle_deg"},
    {"turn_radius_contradicts_deprecated_field",
     [](pb::PlanRequest* r) {
       r->mutable_vehicle()->set_speed_m_s(15);
       r->mutable_vehicle()->set_min_turn_radius_m(40);
       r->mutable_vehicle()->set_max_lateral_accel_deg_s2(30);
     },
     "vehicle.max_lateral_accel_deg_s2"},
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name << " -> " << c.field; }

class BadRequestTest : public ::testing::TestWithParam<BadCase> {
 protected:
  static void SetUpTestSuite() {
    ServerConfig config;
    config.workers = 1;
    server_ = StartLoopbackServer(config).release();
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static PlannerServer* server_;
};
PlannerServer* BadRequestTest::server_ = nullptr;

google::rpc::BadRequest ExtractBadRequest(const grpc::Status& status) {
  google::rpc::Status details;
  EXPECT_TRUE(grpc::ExtractErrorDetails(status, &details).ok());
  EXPECT_EQ(details.code(), grpc::StatusCode::INVALID_ARGUMENT);
  google::rpc::BadRequest bad;
  EXPECT_EQ(details.details_size(), 1);
  if (details.details_size() == 1) {
    EXPECT_TRUE(details.details(0).UnpackTo(&bad));
  }
  return bad;
}

TEST_P(BadRequestTest, GivesInvalidArgumentNamingTheField) {
  ASSERT_NE(server_, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server_->port()));
  pb::PlanRequest request = Scenario2Request();
  GetParam().spoil(&request);
  const CallOutcome outcome = Plan(stub.get(), request, std::chrono::seconds(30));
  ASSERT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
      << outcome.status.error_message();
  EXPECT_TRUE(outcome.events.empty());
  const google::rpc::BadRequest bad = ExtractBadRequest(outcome.status);
  ASSERT_EQ(bad.field_violations_size(), 1) << bad.DebugString();
  EXPECT_EQ(bad.field_violations(0).field(), GetParam().field);
  EXPECT_FALSE(bad.field_violations(0).description().empty());
  EXPECT_NE(outcome.status.error_message().find(GetParam().field), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Table, BadRequestTest, ::testing::ValuesIn(kBadCases),
                         [](const auto& info) { return std::string(info.param.name); });

// proto3 cannot tell a zero from an unset Vehicle field: both mean the default (1 m/s,
// 30 deg/s^2), as the proto says, and plan exactly what the explicit defaults plan.
TEST_F(BadRequestTest, UnsetOrZeroVehicleFieldsGetTheDefaults) {
  ASSERT_NE(server_, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server_->port()));
  const auto plan = [&](const pb::PlanRequest& request) {
    const CallOutcome outcome = Plan(stub.get(), request, std::chrono::seconds(60));
    EXPECT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    EXPECT_NE(outcome.result(), nullptr);
    return outcome.result() != nullptr ? *outcome.result() : pb::PlanResult();
  };
  // Solved, the same way: at 2 m/s the paper's W = 20 leaves waypoint 1 10 deg off its heading,
  // which the status says (WAYPOINTS_MISSED, issue 14); at 1 m/s every waypoint is met.
  const auto same = [](const pb::PlanResult& a, const pb::PlanResult& b) {
    EXPECT_TRUE(a.status() == pb::PLAN_STATUS_CONVERGED ||
                a.status() == pb::PLAN_STATUS_WAYPOINTS_MISSED)
        << a.status();
    EXPECT_EQ(a.status(), b.status());
    EXPECT_EQ(a.message(), b.message());
    EXPECT_EQ(a.iterations(), b.iterations());
    EXPECT_EQ(a.cost(), b.cost());
    ASSERT_EQ(a.segments_size(), b.segments_size());
    for (int j = 0; j < a.segments_size(); ++j) {
      EXPECT_EQ(a.segments(j).duration_s(), b.segments(j).duration_s()) << j;
    }
  };
  pb::PlanRequest speed_only = Scenario2Request();
  speed_only.mutable_vehicle()->set_speed_m_s(2);  // no acceleration limit: the default
  pb::PlanRequest explicit_limit = speed_only;
  explicit_limit.mutable_vehicle()->set_max_lateral_accel_deg_s2(
      Mission{}.max_lateral_accel_deg_s2);
  same(plan(speed_only), plan(explicit_limit));

  pb::PlanRequest accel_only = Scenario2Request();
  accel_only.mutable_vehicle()->set_max_lateral_accel_deg_s2(45);  // no speed: the default
  pb::PlanRequest explicit_speed = accel_only;
  explicit_speed.mutable_vehicle()->set_speed_m_s(Mission{}.speed_m_s);
  same(plan(accel_only), plan(explicit_speed));

  pb::PlanRequest empty_vehicle = Scenario2Request();
  empty_vehicle.mutable_vehicle();  // present, both zero
  pb::PlanRequest no_vehicle = Scenario2Request();
  no_vehicle.clear_vehicle();
  same(plan(empty_vehicle), plan(no_vehicle));
}

TEST(ConvertTest, ZeroVehicleFieldsKeepTheMissionDefaults) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_vehicle()->set_speed_m_s(2);
  request.mutable_vehicle()->set_max_lateral_accel_deg_s2(0);
  Mission mission = ToMission(request);
  EXPECT_EQ(mission.speed_m_s, 2);
  EXPECT_EQ(mission.max_lateral_accel_deg_s2, Mission{}.max_lateral_accel_deg_s2);
  request.mutable_vehicle()->set_speed_m_s(-0.0);
  request.mutable_vehicle()->set_max_lateral_accel_deg_s2(12);
  mission = ToMission(request);
  EXPECT_EQ(mission.speed_m_s, Mission{}.speed_m_s);
  EXPECT_EQ(mission.max_lateral_accel_deg_s2, 12);
  EXPECT_EQ(ValidateRequest(request, RequestLimits()).field_violations_size(), 0);
}

// Every Mission field the core can name has a request path, and the server reports it there.
TEST(ConvertTest, MissionFieldsMapToTheRequestsPaths) {
  EXPECT_EQ(ToRequestField("start.x_m"), "start.x_m");
  EXPECT_EQ(ToRequestField("goal.heading_deg"), "goal.heading_deg");
  EXPECT_EQ(ToRequestField("waypoints[12].y_m"), "waypoints[12].pose.y_m");
  EXPECT_EQ(ToRequestField("speed_m_s"), "vehicle.speed_m_s");
  EXPECT_EQ(ToRequestField("max_lateral_accel_deg_s2"), "vehicle.max_lateral_accel_deg_s2");
  EXPECT_EQ(ToRequestField("waypoints[3].z_m"), "waypoints[3].pose.z_m");
  EXPECT_EQ(ToRequestField("wind"), "vehicle.wind");
  EXPECT_EQ(ToRequestField("wind.north_m_s"), "vehicle.wind.north_m_s");
  EXPECT_EQ(ToRequestField("max_climb_rate_m_s"), "vehicle.max_climb_rate_m_s");
  EXPECT_EQ(ToRequestField("max_sink_rate_m_s"), "vehicle.max_sink_rate_m_s");
  for (const char* field : {"climb_weight", "steps_per_segment", "initial_segment_duration_s",
                            "min_segment_duration_s", "max_segment_duration_s", "waypoint_weight",
                            "control_weight", "waypoint_tolerance_m", "heading_tolerance_deg"}) {
    EXPECT_EQ(ToRequestField(field), std::string("options.") + field);
  }
}

// The server's violations are the core's, renamed: same count, same descriptions.
TEST(ValidateTest, MissionRulesAreTheCores) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_start()->set_x_m(kNaN);
  request.mutable_vehicle()->set_speed_m_s(-1);
  request.mutable_options()->set_max_segment_duration_s(-2);
  request.mutable_options()->set_control_weight(0);
  const std::vector<FieldViolation> core = MissionViolations(ToMission(request));
  const google::rpc::BadRequest bad = ValidateRequest(request, RequestLimits());
  ASSERT_EQ(core.size(), 4u);
  ASSERT_EQ(bad.field_violations_size(), 4) << bad.DebugString();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(bad.field_violations(i).field(), ToRequestField(core[i].field));
    EXPECT_EQ(bad.field_violations(i).description(), core[i].description);
  }
  EXPECT_EQ(bad.field_violations(2).field(), "options.max_segment_duration_s");
}

TEST(ValidateTest, ListsEveryViolation) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_waypoints(0)->mutable_pose()->set_y_m(kNaN);
  request.mutable_goal()->set_heading_deg(kInf);
  request.mutable_options()->set_steps_per_segment(0);
  const google::rpc::BadRequest bad = ValidateRequest(request, RequestLimits());
  ASSERT_EQ(bad.field_violations_size(), 3);
  EXPECT_EQ(bad.field_violations(0).field(), "waypoints[0].pose.y_m");
  EXPECT_EQ(bad.field_violations(1).field(), "goal.heading_deg");
  EXPECT_EQ(bad.field_violations(2).field(), "options.steps_per_segment");
}

TEST(ValidateTest, PaperRequestAndServerLimitsAreHonoured) {
  EXPECT_EQ(ValidateRequest(Scenario2Request(), RequestLimits()).field_violations_size(), 0);
  RequestLimits tight;
  tight.max_waypoints = 1;
  tight.max_steps_per_segment = 100;
  const google::rpc::BadRequest bad = ValidateRequest(Scenario2Request(), tight);  // 180 steps
  ASSERT_EQ(bad.field_violations_size(), 2);
  EXPECT_EQ(bad.field_violations(0).field(), "waypoints");
  EXPECT_EQ(bad.field_violations(1).field(), "options.steps_per_segment");
}

// MSPDDP with the initial duration unset starts each segment within the bounds, whatever they
// are: a maximum below the paper's 18 s is valid (MSDDP's fixed 18 s is not: see kBadCases).
TEST(ValidateTest, UnsetInitialDurationFitsAnyBoundsForMspddp) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_options()->set_max_segment_duration_s(10);
  EXPECT_EQ(ValidateRequest(request, RequestLimits()).field_violations_size(), 0);
  const Problem<PlanarUav> problem = BuildProblem(ToMission(request)).value();
  for (const auto& segment : problem.segments) EXPECT_EQ(segment.initial_duration_s, 10);
}

TEST(ConvertTest, UnsetVehicleAndOptionsGiveThePaperValues) {
  pb::PlanRequest request = Scenario2Request();
  request.clear_options();
  const Mission mission = ToMission(request);
  const Mission paper = PaperScenario2(true);
  EXPECT_EQ(mission.speed_m_s, paper.speed_m_s);
  EXPECT_EQ(mission.max_lateral_accel_deg_s2, paper.max_lateral_accel_deg_s2);
  EXPECT_EQ(mission.steps_per_segment, paper.steps_per_segment);
  EXPECT_EQ(mission.free_durations, true);
  EXPECT_EQ(mission.waypoint_weight, paper.waypoint_weight);
  ASSERT_EQ(mission.waypoints.size(), 2u);
  EXPECT_EQ(mission.waypoints[1].heading_deg, 30);
  EXPECT_EQ(mission.waypoint_tolerance_m, kDefaultWaypointTolerance_m);
  EXPECT_EQ(mission.heading_tolerance_deg, kDefaultHeadingTolerance_deg);
  EXPECT_EQ(ToSolveOptions(request.options()).max_iterations, SolveOptions().max_iterations);
}

TEST(ConvertTest, SetOptionsAreApplied) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_vehicle()->set_speed_m_s(2);
  request.mutable_vehicle()->set_max_lateral_accel_deg_s2(45);
  pb::SolverOptions* o = request.mutable_options();
  o->set_algorithm(pb::ALGORITHM_MSDDP);
  o->set_steps_per_segment(90);
  o->set_initial_segment_duration_s(12);
  o->set_min_segment_duration_s(6);
  o->set_max_segment_duration_s(30);
  o->set_waypoint_weight(7);
  o->set_control_weight(3);
  o->set_max_iterations(17);
  o->set_tolerance(1e-4);
  o->set_waypoint_tolerance_m(2.5);
  o->set_heading_tolerance_deg(10);
  const Mission m = ToMission(request);
  EXPECT_EQ(m.waypoint_tolerance_m, 2.5);
  EXPECT_EQ(m.heading_tolerance_deg, 10);
  EXPECT_EQ(m.speed_m_s, 2);
  EXPECT_EQ(m.max_lateral_accel_deg_s2, 45);
  EXPECT_FALSE(m.free_durations);
  EXPECT_EQ(m.steps_per_segment, 90);
  EXPECT_EQ(m.initial_segment_duration_s, 12);
  EXPECT_EQ(m.min_segment_duration_s, 6);
  EXPECT_EQ(m.max_segment_duration_s, 30);
  EXPECT_EQ(m.waypoint_weight, 7);
  EXPECT_EQ(m.control_weight, 3);
  const SolveOptions s = ToSolveOptions(request.options());
  EXPECT_EQ(s.max_iterations, 17);
  EXPECT_EQ(s.tolerance, 1e-4);
}

// Two segments of 3 and 2 steps: points 0 1 2 | 3 4 | 5 (the final point).
TEST(ConvertTest, TrajectoryStrideCountsFromEachSegmentsFirstPoint) {
  Result<PlanarUav> result;
  result.segments.resize(2);
  result.segment_of_point = {0, 0, 0, 1, 1, 1};
  Mission mission;
  mission.waypoints.resize(1);
  for (int i = 0; i < 6; ++i) {
    result.times_s.push_back(i);
    result.states.push_back(PlanarUav::State(i, 0, 0));
    result.controls.push_back(PlanarUav::Control(0));
  }
  const auto times = [&](const TrajectoryOutput& output) {
    pb::PlanResult out;
    ToPlanResult(mission, result, output, &out);
    std::vector<double> t;
    for (const auto& point : out.trajectory()) t.push_back(point.t_s());
    return t;
  };
  EXPECT_EQ(times({}), (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(times({.stride = 2}), (std::vector<double>{0, 2, 3, 5}));
  EXPECT_EQ(times({.stride = 100}), (std::vector<double>{0, 3, 5}));
  EXPECT_TRUE(times({.stride = 2, .omit = true}).empty());
  pb::PlanRequest request;
  EXPECT_EQ(ToTrajectoryOutput(request).stride, 1);  // 0: every point
  request.set_trajectory_stride(7);
  request.set_omit_trajectory(true);
  EXPECT_EQ(ToTrajectoryOutput(request).stride, 7);
  EXPECT_TRUE(ToTrajectoryOutput(request).omit);
}

TEST(ConvertTest, ResultHeadingsInDegreesDefectsInRadians) {
  Result<PlanarUav> result;
  result.status = SolveStatus::kMaxIterations;
  result.iterations = 4;
  result.segments.resize(1);
  result.segments[0].duration_s = 12.5;
  result.segments[0].end_defect = PlanarUav::State(0.1, -0.2, 0.5);
  result.times_s = {0.0, 1.0};
  result.states = {PlanarUav::State(1, 2, M_PI / 2), PlanarUav::State(3, 4, -M_PI / 4)};
  result.controls = {PlanarUav::Control(0.25), PlanarUav::Control(-0.5)};
  pb::PlanResult out;
  ToPlanResult(Mission{}, result, {}, &out);
  EXPECT_EQ(out.status(), pb::PLAN_STATUS_MAX_ITERATIONS);
  EXPECT_EQ(out.iterations(), 4u);
  ASSERT_EQ(out.segments_size(), 1);
  EXPECT_EQ(out.segments(0).duration_s(), 12.5);
  EXPECT_DOUBLE_EQ(out.segments(0).end_defect().heading_rad(), 0.5);
  EXPECT_DOUBLE_EQ(out.segments(0).end_defect().y_m(), -0.2);
  ASSERT_EQ(out.trajectory_size(), 2);
  EXPECT_DOUBLE_EQ(out.trajectory(0).heading_deg(), 90.0);
  EXPECT_DOUBLE_EQ(out.trajectory(1).heading_deg(), -45.0);
  EXPECT_DOUBLE_EQ(out.trajectory(1).lateral_accel(), -0.5);
  EXPECT_DOUBLE_EQ(out.trajectory(1).t_s(), 1.0);
  EXPECT_EQ(ToPlanStatus(SolveStatus::kConverged), pb::PLAN_STATUS_CONVERGED);
  EXPECT_EQ(ToPlanStatus(SolveStatus::kFailed), pb::PLAN_STATUS_FAILED);
  // The service converts a stopped solve only when its time limit stopped it.
  EXPECT_EQ(ToPlanStatus(SolveStatus::kStopped), pb::PLAN_STATUS_TIME_LIMIT);
}

// The status precedence (server/convert.h): only a converged result that misses becomes
// WAYPOINTS_MISSED; the iteration limit and a failure keep theirs, with the verdicts filled.
TEST(ConvertTest, OnlyAConvergedResultThatMissesIsWaypointsMissed) {
  Mission mission;
  mission.waypoints.resize(1);
  Result<PlanarUav> result;
  result.segments.resize(2);
  result.segments[0].duration_s = 10;
  result.segments[0].end_defect = PlanarUav::State(0, 0.5, 0);  // met
  result.segments[1].duration_s = 20;
  result.segments[1].end_defect = PlanarUav::State(0, 2.0, 0);  // the goal: missed by 2 m
  const auto convert = [&](SolveStatus status) {
    result.status = status;
    pb::PlanResult out;
    ToPlanResult(mission, result, {.omit = true}, &out);
    return out;
  };
  const pb::PlanResult missed = convert(SolveStatus::kConverged);
  EXPECT_EQ(missed.status(), pb::PLAN_STATUS_WAYPOINTS_MISSED);
  EXPECT_EQ(missed.message(), "goal missed by 2 m (tolerance 1 m)");
  ASSERT_EQ(missed.waypoint_results_size(), 2);
  EXPECT_TRUE(missed.waypoint_results(0).met());
  EXPECT_DOUBLE_EQ(missed.waypoint_results(0).miss_distance_m(), 0.5);
  EXPECT_DOUBLE_EQ(missed.waypoint_results(0).arrival_time_s(), 10);
  EXPECT_FALSE(missed.waypoint_results(1).met());
  EXPECT_DOUBLE_EQ(missed.waypoint_results(1).arrival_time_s(), 30);
  const pb::PlanResult limit = convert(SolveStatus::kMaxIterations);
  EXPECT_EQ(limit.status(), pb::PLAN_STATUS_MAX_ITERATIONS);
  EXPECT_EQ(limit.waypoint_results_size(), 2);
  EXPECT_NE(limit.message().find("goal missed"), std::string::npos) << limit.message();
  EXPECT_EQ(convert(SolveStatus::kFailed).status(), pb::PLAN_STATUS_FAILED);
  mission.waypoint_tolerance_m = 2.0;  // now met: converged
  const pb::PlanResult met = convert(SolveStatus::kConverged);
  EXPECT_EQ(met.status(), pb::PLAN_STATUS_CONVERGED);
  EXPECT_TRUE(met.message().empty()) << met.message();
}

TEST(WorkerPoolTest, RejectsWhenTheQueueIsFullAndRunsQueuedJobsOnStop) {
  WorkerPool pool(1, 1);
  pool.WaitReady();
  std::mutex mu;
  std::condition_variable cv;
  bool release = false, started = false;
  int ran = 0;
  ASSERT_TRUE(pool.TrySubmit([&](WorkerContext&) {
    std::unique_lock lock(mu);
    started = true;
    cv.notify_all();
    cv.wait(lock, [&] { return release; });
    ++ran;
  }));
  {
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return started; });
  }
  ASSERT_TRUE(pool.TrySubmit([&](WorkerContext&) {
    std::lock_guard lock(mu);
    ++ran;
  }));
  EXPECT_EQ(pool.queued(), 1);
  EXPECT_EQ(pool.running(), 1);
  EXPECT_FALSE(pool.TrySubmit([](WorkerContext&) {}));  // queue full
  {
    std::lock_guard lock(mu);
    release = true;
  }
  cv.notify_all();
  pool.Stop();
  EXPECT_EQ(ran, 2);
  EXPECT_FALSE(pool.TrySubmit([](WorkerContext&) {}));  // stopped
}

// A withdrawn job never runs and its slot is free at once; a running one cannot be withdrawn.
TEST(WorkerPoolTest, AWithdrawnJobNeverRunsAndFreesItsSlot) {
  WorkerPool pool(1, 1);
  pool.WaitReady();
  std::mutex mu;
  std::condition_variable cv;
  bool release = false, started = false;
  int ran = 0;
  WorkerPool::Ticket running = 0, queued = 0, again = 0;
  ASSERT_TRUE(pool.TrySubmit(
      [&](WorkerContext&) {
        std::unique_lock lock(mu);
        started = true;
        cv.notify_all();
        cv.wait(lock, [&] { return release; });
      },
      &running));
  {
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return started; });
  }
  ASSERT_TRUE(pool.TrySubmit([&](WorkerContext&) { ++ran; }, &queued));
  EXPECT_FALSE(pool.TrySubmit([](WorkerContext&) {}));  // queue full
  EXPECT_FALSE(pool.Withdraw(running));
  EXPECT_TRUE(pool.Withdraw(queued));
  EXPECT_FALSE(pool.Withdraw(queued));  // once
  EXPECT_EQ(pool.queued(), 0);
  ASSERT_TRUE(pool.TrySubmit([](WorkerContext&) {}, &again));  // the slot is free
  EXPECT_NE(again, queued);
  {
    std::lock_guard lock(mu);
    release = true;
  }
  cv.notify_all();
  pool.Stop();
  EXPECT_EQ(ran, 0);
}

}  // namespace
}  // namespace mspddp::server::testing
