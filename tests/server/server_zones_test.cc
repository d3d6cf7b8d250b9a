// Zones over a real loopback channel: a plan that keeps its zones says so per zone, zones in
// geographic form, and every malformed zone refused naming its field.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/support/error_details.h"
#include "server/geo.h"
#include "tests/support/server_util.h"

namespace mspddp::server::testing {
namespace {

// Scenario 2 in the server's default formulation with a keep-out disc across its first leg's
// chord ((0, 0) to (8, 12)).
pb::PlanRequest DiscRequest() {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_options()->clear_shooting();
  request.mutable_options()->clear_waypoint_weight();
  pb::Zone* zone = request.add_zones();
  zone->mutable_circle()->mutable_center()->set_x_m(4.5);
  zone->mutable_circle()->mutable_center()->set_y_m(5.5);
  zone->mutable_circle()->set_radius_m(1.5);
  zone->set_margin_m(0.5);
  zone->set_name("mast");
  return request;
}

class ZonesTest : public ::testing::Test {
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
  static std::vector<std::string> BadFields(const pb::PlanRequest& request) {
    const CallOutcome outcome = Call(request);
    EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << outcome.status.error_message();
    return BadRequestFields(outcome.status);
  }
  static PlannerServer* server_;
};
PlannerServer* ZonesTest::server_ = nullptr;

double LeastDistanceToDisc(const pb::PlanResult& result, double cx, double cy, double r) {
  double least = 1e300;
  for (int i = 0; i + 1 < result.trajectory_size(); ++i) {
    const auto &a = result.trajectory(i), &b = result.trajectory(i + 1);
    for (int s = 0; s <= 20; ++s) {
      const double x = a.x_m() + (b.x_m() - a.x_m()) * s / 20.0;
      const double y = a.y_m() + (b.y_m() - a.y_m()) * s / 20.0;
      least = std::min(least, std::hypot(x - cx, y - cy) - r);
    }
  }
  return least;
}

TEST_F(ZonesTest, PlanKeepsTheDiscAndSaysSo) {
  const CallOutcome outcome = Call(DiscRequest());
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  const pb::PlanResult& result = *outcome.result();
  EXPECT_EQ(result.status(), pb::PLAN_STATUS_CONVERGED) << result.message();
  ASSERT_EQ(result.zone_results_size(), 1);
  EXPECT_TRUE(result.zone_results(0).kept());
  EXPECT_GE(result.zone_results(0).min_clearance_m(), 0.5 - 1e-3);
  EXPECT_LT(result.zone_results(0).min_clearance_m(), 0.6);  // the disc is in the way
  EXPECT_GE(LeastDistanceToDisc(result, 4.5, 5.5, 1.5), 0.5 - 1e-3);
  for (const auto& w : result.waypoint_results()) EXPECT_TRUE(w.met());
  // Without the disc the plan flies through it: the zone changed the plan.
  pb::PlanRequest free = DiscRequest();
  free.clear_zones();
  const CallOutcome unconstrained = Call(free);
  ASSERT_NE(unconstrained.result(), nullptr);
  EXPECT_EQ(unconstrained.result()->zone_results_size(), 0);
  EXPECT_LT(LeastDistanceToDisc(*unconstrained.result(), 4.5, 5.5, 1.5), 0.0);
}

TEST_F(ZonesTest, GeographicZoneIsTheLocalOne) {
  const pb::PlanRequest local = DiscRequest();
  pb::PlanRequest geo = ToGeographicRequest(local);
  // The same disc by its centre's latitude and longitude: (4.5, 5.5) m east/north of home.
  geo.mutable_vehicle()->set_speed_m_s(1.0);
  geo.mutable_vehicle()->set_max_lateral_accel_deg_s2(30.0);
  const LocalFrame frame(geo.home().latitude_deg(), geo.home().longitude_deg(),
                         geo.home().altitude_m());
  const LatLon centre = frame.ToLatLon(4.5, 5.5, 0.0);
  pb::Zone* zone = geo.mutable_zones(0);
  zone->mutable_circle()->clear_center();
  zone->mutable_circle()->mutable_center_geo()->set_latitude_deg(centre.latitude_deg);
  zone->mutable_circle()->mutable_center_geo()->set_longitude_deg(centre.longitude_deg);
  const CallOutcome outcome = Call(geo);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  ASSERT_EQ(outcome.result()->zone_results_size(), 1);
  EXPECT_TRUE(outcome.result()->zone_results(0).kept());
  EXPECT_GE(LeastDistanceToDisc(*outcome.result(), 4.5, 5.5, 1.5), 0.5 - 0.01);
}

void AddPolygon(pb::PlanRequest* request, bool inclusion,
                std::vector<std::pair<double, double>> vertices) {
  pb::Zone* zone = request->add_zones();
  zone->set_inclusion(inclusion);
  for (auto [x, y] : vertices) {
    pb::Point2D* v = zone->mutable_polygon()->add_vertices();
    v->set_x_m(x);
    v->set_y_m(y);
  }
}

// A wall across the fence between the first and second waypoints: no path, and the result says
// which leg, promptly (no solve), with no trajectory to fly.
TEST_F(ZonesTest, LegCutOffIsInfeasibleNamingTheLeg) {
  pb::PlanRequest request = DiscRequest();
  AddPolygon(&request, true, {{-20, -20}, {60, -20}, {60, 60}, {-20, 60}});
  AddPolygon(&request, false, {{14, -30}, {15, -30}, {15, 70}, {14, 70}});
  const CallOutcome outcome = Call(request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  const pb::PlanResult& result = *outcome.result();
  EXPECT_EQ(result.status(), pb::PLAN_STATUS_INFEASIBLE);
  EXPECT_NE(result.message().find("waypoints[0] -> waypoints[1]"), std::string::npos)
      << result.message();
  EXPECT_NE(result.message().find("zones[2]"), std::string::npos) << result.message();
  EXPECT_EQ(result.trajectory_size(), 0);
  EXPECT_EQ(result.segments_size(), 0);
}

TEST_F(ZonesTest, MalformedZonesAreRefusedByField) {
  pb::PlanRequest inside = DiscRequest();
  inside.mutable_zones(0)->mutable_circle()->mutable_center()->set_x_m(8.0);
  inside.mutable_zones(0)->mutable_circle()->mutable_center()->set_y_m(12.5);
  EXPECT_EQ(BadFields(inside), std::vector<std::string>{"waypoints[0].pose"});

  pb::PlanRequest shapeless = DiscRequest();
  shapeless.add_zones()->set_name("nothing");
  EXPECT_EQ(BadFields(shapeless), std::vector<std::string>{"zones[1]"});

  pb::PlanRequest radius = DiscRequest();
  radius.mutable_zones(0)->mutable_circle()->set_radius_m(0.0);
  radius.mutable_zones(0)->set_margin_m(-1.0);
  EXPECT_EQ(BadFields(radius),
            (std::vector<std::string>{"zones[0].margin_m", "zones[0].circle.radius_m"}));

  pb::PlanRequest polygon = DiscRequest();
  pb::Polygon* p = polygon.add_zones()->mutable_polygon();
  for (auto [x, y] : {std::pair{50.0, 50.0}, {51.0, 51.0}, {51.0, 50.0}, {50.0, 51.0}}) {
    pb::Point2D* v = p->add_vertices();
    v->set_x_m(x);
    v->set_y_m(y);
  }
  EXPECT_EQ(BadFields(polygon), std::vector<std::string>{"zones[1].polygon.vertices"});
  p->mutable_vertices(1)->set_x_m(std::nan(""));
  EXPECT_EQ(BadFields(polygon), std::vector<std::string>{"zones[1].polygon.vertices[1].x_m"});

  pb::PlanRequest mixed = ToGeographicRequest(DiscRequest());  // the disc still local
  EXPECT_EQ(BadFields(mixed), std::vector<std::string>{"zones[0].circle.center"});

  pb::PlanRequest many = DiscRequest();
  for (int i = 0; i < 64; ++i) *many.add_zones() = many.zones(0);
  EXPECT_EQ(BadFields(many), std::vector<std::string>{"zones"});
}

}  // namespace
}  // namespace mspddp::server::testing
