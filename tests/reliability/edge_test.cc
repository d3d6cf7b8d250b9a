// Solver edge cases through the service: each gives an RPC result with a status and finite numbers
// in every field, never a crash, a hang (each call has a deadline) or NaN.

#include <gtest/gtest.h>

#include <functional>
#include <iostream>
#include <string>

#include "tests/reliability/reliability_util.h"
#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

using server::testing::CallOutcome;

void SetPose(pb::Pose2D* pose, double x_m, double y_m, double heading_deg) {
  pose->set_x_m(x_m);
  pose->set_y_m(y_m);
  pose->set_heading_deg(heading_deg);
}

// Scenario 2 with the edge applied; steps and iterations capped to keep each case short.
pb::PlanRequest Edge(const std::function<void(pb::PlanRequest*)>& apply) {
  pb::PlanRequest request = server::testing::Scenario2Request();
  request.mutable_options()->set_steps_per_segment(90);
  request.mutable_options()->set_max_iterations(150);
  request.set_progress_every(1);
  apply(&request);
  return request;
}

struct EdgeCase {
  std::string name;
  pb::PlanRequest request;
};

void PrintTo(const EdgeCase& edge, std::ostream* os) { *os << edge.name; }

std::vector<EdgeCase> EdgeCases() {
  return {
      {"waypoint_on_the_start",
       Edge([](pb::PlanRequest* r) { SetPose(r->mutable_waypoints(0)->mutable_pose(), 0, 0, 0); })},
      {"two_coincident_waypoints",
       Edge([](pb::PlanRequest* r) { *r->mutable_waypoints(1) = r->waypoints(0); })},
      {"goal_on_the_last_waypoint",
       Edge([](pb::PlanRequest* r) { *r->mutable_goal() = r->waypoints(1).pose(); })},
      {"waypoint_behind_the_vehicle", Edge([](pb::PlanRequest* r) {
         SetPose(r->mutable_waypoints(0)->mutable_pose(), -10, 0, 0);
       })},
      {"reversal_180_deg", Edge([](pb::PlanRequest* r) {
         r->clear_waypoints();
         SetPose(r->add_waypoints()->mutable_pose(), 10, 0, 180);
         SetPose(r->mutable_goal(), 0, 0, 180);
       })},
      {"reversal_in_place", Edge([](pb::PlanRequest* r) {
         r->clear_waypoints();
         SetPose(r->mutable_goal(), 0, 0, 180);
       })},
      {"waypoint_unreachable_within_max_duration",  // 1 km at 1 m/s, at most 38 s per segment
       Edge([](pb::PlanRequest* r) {
         SetPose(r->mutable_waypoints(0)->mutable_pose(), 1000, 0, 0);
       })},
      {"coordinates_of_1e6_m", Edge([](pb::PlanRequest* r) {
         for (pb::Pose2D* p : {r->mutable_start(), r->mutable_waypoints(0)->mutable_pose(),
                               r->mutable_waypoints(1)->mutable_pose(), r->mutable_goal()}) {
           p->set_x_m(p->x_m() + 1e6);
           p->set_y_m(p->y_m() - 1e6);
         }
       })},
      {"waypoint_1e6_m_away", Edge([](pb::PlanRequest* r) {
         SetPose(r->mutable_waypoints(1)->mutable_pose(), 1e6, 1e6, 45);
       })},
      {"headings_of_many_turns", Edge([](pb::PlanRequest* r) {
         r->mutable_waypoints(0)->mutable_pose()->set_heading_deg(60 + 360 * 1000);
         r->mutable_goal()->set_heading_deg(90 - 360 * 50);
       })},
      {"waypoint_weight_1e_minus9",
       Edge([](pb::PlanRequest* r) { r->mutable_options()->set_waypoint_weight(1e-9); })},
      {"waypoint_weight_1e9",
       Edge([](pb::PlanRequest* r) { r->mutable_options()->set_waypoint_weight(1e9); })},
      {"control_weight_1e_minus9",
       Edge([](pb::PlanRequest* r) { r->mutable_options()->set_control_weight(1e-9); })},
      {"control_weight_1e9",
       Edge([](pb::PlanRequest* r) { r->mutable_options()->set_control_weight(1e9); })},
      {"both_weights_extreme", Edge([](pb::PlanRequest* r) {
         r->mutable_options()->set_waypoint_weight(1e9);
         r->mutable_options()->set_control_weight(1e-9);
       })},
      {"msddp_unreachable", Edge([](pb::PlanRequest* r) {
         r->mutable_options()->set_algorithm(pb::ALGORITHM_MSDDP);
         SetPose(r->mutable_waypoints(0)->mutable_pose(), 1000, 0, 0);
       })},
  };
}

class EdgeTest : public ::testing::TestWithParam<EdgeCase> {
 protected:
  static void SetUpTestSuite() {
    server::ServerConfig config;
    config.workers = 2;
    server_ = server::testing::StartLoopbackServer(config).release();
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static server::PlannerServer* server_;
};
server::PlannerServer* EdgeTest::server_ = nullptr;

TEST_P(EdgeTest, GivesAResultWithAStatusAndFiniteNumbers) {
  ASSERT_NE(server_, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(server::testing::LoopbackChannel(server_->port()));
  const CallOutcome outcome =
      server::testing::Plan(stub.get(), GetParam().request, std::chrono::seconds(240));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  const pb::PlanResult& result = *outcome.result();
  EXPECT_NE(result.status(), pb::PLAN_STATUS_UNSPECIFIED);
  EXPECT_GT(result.iterations(), 0u);
  EXPECT_EQ(result.segments_size(), GetParam().request.waypoints_size() + 1);
  EXPECT_GT(result.trajectory_size(), 0);
  std::string bad_field;
  EXPECT_TRUE(AllFinite(result, &bad_field)) << "PlanResult." << bad_field << " is not finite";
  for (const pb::PlanEvent& event : outcome.events) {
    if (!event.has_progress()) continue;
    EXPECT_TRUE(AllFinite(event.progress(), &bad_field))
        << "Progress " << event.progress().iteration() << ": " << bad_field << " is not finite";
  }
  std::cout << GetParam().name << ": " << pb::PlanStatus_Name(result.status()) << " after "
            << result.iterations() << " iterations, cost " << result.cost() << ", max defect "
            << result.max_defect() << "\n";
}

INSTANTIATE_TEST_SUITE_P(ThroughTheService, EdgeTest, ::testing::ValuesIn(EdgeCases()),
                         [](const ::testing::TestParamInfo<EdgeCase>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace mspddp::reliability
