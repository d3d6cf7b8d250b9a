// Warm starts over a real loopback channel (issue 19): a plan returned with its warm start, sent
// back after an edit to another server (nothing is kept between calls), keeps the legs the edit did
// not change and re-solves the others; bad warm starts are refused naming the field.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/support/error_details.h"
#include "tests/support/server_util.h"

namespace mspddp::server::testing {
namespace {

class WarmStartTest : public ::testing::Test {
 protected:
  // Two servers: a re-plan need not reach the server that made the first plan.
  static void SetUpTestSuite() {
    for (PlannerServer*& server : servers_) server = StartLoopbackServer(ServerConfig{}).release();
  }
  static void TearDownTestSuite() {
    for (PlannerServer*& server : servers_) {
      delete server;
      server = nullptr;
    }
  }
  static CallOutcome Call(int server, const pb::PlanRequest& request) {
    auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(servers_[server]->port()));
    return Plan(stub.get(), request);
  }
  static std::vector<std::string> BadFields(const pb::PlanRequest& request) {
    const CallOutcome outcome = Call(0, request);
    EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << outcome.status.error_message();
    return BadRequestFields(outcome.status);
  }
  static PlannerServer* servers_[2];
};
PlannerServer* WarmStartTest::servers_[2] = {nullptr, nullptr};

bool Has(const std::vector<std::string>& fields, const std::string& field) {
  for (const std::string& f : fields) {
    if (f == field) return true;
  }
  ADD_FAILURE() << field << " not among the " << fields.size() << " fields named";
  return false;
}

void SetPose(pb::Pose2D* pose, double x_m, double y_m, double heading_deg) {
  pose->set_x_m(x_m);
  pose->set_y_m(y_m);
  pose->set_heading_deg(heading_deg);
}

// Scenario 2 with three more waypoints: five legs.
pb::PlanRequest FiveLegs() {
  pb::PlanRequest request = Scenario2Request();
  request.set_return_warm_start(true);
  request.set_progress_every(1000);
  SetPose(request.add_waypoints()->mutable_pose(), 28, 33, 90);
  SetPose(request.add_waypoints()->mutable_pose(), 30, 48, 60);
  SetPose(request.mutable_goal(), 42, 55, 0);
  return request;
}

TEST_F(WarmStartTest, AnEditedMissionKeepsTheLegsItDidNotChangeOnAnotherServer) {
  const pb::PlanRequest first = FiveLegs();
  const CallOutcome before = Call(0, first);
  ASSERT_TRUE(before.status.ok()) << before.status.error_message();
  const pb::PlanResult& plan = *before.result();
  ASSERT_EQ(plan.status(), pb::PLAN_STATUS_CONVERGED) << plan.message();
  ASSERT_EQ(plan.warm_start().segments_size(), 5);
  for (const auto& s : plan.warm_start().segments()) {
    EXPECT_EQ(s.lateral_accel_m_s2_size(), 180);
    EXPECT_NE(s.key(), 0u);
  }
  // Without return_warm_start nothing extra is sent.
  pb::PlanRequest plain = first;
  plain.set_return_warm_start(false);
  const CallOutcome without = Call(0, plain);
  ASSERT_TRUE(without.status.ok());
  EXPECT_EQ(without.result()->warm_start().segments_size(), 0);

  pb::PlanRequest edited = first;
  edited.mutable_waypoints(1)->mutable_pose()->set_x_m(24.0);  // legs 1 and 2 change
  *edited.mutable_warm_start() = plan.warm_start();
  const CallOutcome after = Call(1, edited);
  ASSERT_TRUE(after.status.ok()) << after.status.error_message();
  const pb::PlanResult& replanned = *after.result();
  ASSERT_EQ(replanned.status(), pb::PLAN_STATUS_CONVERGED) << replanned.message();
  for (int j = 0; j < 5; ++j) {
    const bool changed = j == 1 || j == 2;
    EXPECT_EQ(replanned.segments(j).kept(), !changed) << j;
    if (!changed) {
      EXPECT_EQ(replanned.segments(j).duration_s(), plan.segments(j).duration_s()) << j;
    }
  }
  // The same points where a leg was kept: its trajectory is the first plan's.
  for (int i = 0; i < 180; ++i) {
    EXPECT_EQ(replanned.trajectory(i).lateral_accel(), plan.trajectory(i).lateral_accel()) << i;
  }
  // The same plan as a cold solve of the edited mission.
  pb::PlanRequest cold = edited;
  cold.clear_warm_start();
  const CallOutcome reference = Call(0, cold);
  ASSERT_TRUE(reference.status.ok());
  EXPECT_NEAR(replanned.cost(), reference.result()->cost(), 1e-6 * reference.result()->cost());
  EXPECT_LT(replanned.iterations(), reference.result()->iterations());
  // A waypoint deleted: the legs are matched by key, and the two away from it are kept.
  pb::PlanRequest deleted = first;
  deleted.mutable_waypoints()->DeleteSubrange(2, 1);  // legs 2 and 3 become one
  *deleted.mutable_warm_start() = plan.warm_start();
  const CallOutcome shorter = Call(1, deleted);
  ASSERT_TRUE(shorter.status.ok()) << shorter.status.error_message();
  ASSERT_EQ(shorter.result()->segments_size(), 4);
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(shorter.result()->segments(j).kept(), j != 2) << j;
  }
  // Its own warm start keeps everything the next time: no iterations.
  pb::PlanRequest again = edited;
  *again.mutable_warm_start() = replanned.warm_start();
  const CallOutcome unchanged = Call(0, again);
  ASSERT_TRUE(unchanged.status.ok());
  EXPECT_EQ(unchanged.result()->iterations(), 0u);
  for (const auto& s : unchanged.result()->segments()) EXPECT_TRUE(s.kept());
}

TEST_F(WarmStartTest, BadWarmStartsAreRefusedNamingTheField) {
  const CallOutcome before = Call(0, FiveLegs());
  ASSERT_TRUE(before.status.ok());
  const pb::WarmStart good = before.result()->warm_start();
  const auto with = [&](auto edit) {
    pb::PlanRequest request = FiveLegs();
    *request.mutable_warm_start() = good;
    edit(&request);
    return BadFields(request);
  };
  // 5 legs: at most 11 entries (an edit inserts or deletes waypoints; more is another mission).
  EXPECT_TRUE(Has(with([](pb::PlanRequest* r) {
                    while (r->warm_start().segments_size() < 12) {
                      *r->mutable_warm_start()->add_segments() = r->warm_start().segments(0);
                    }
                  }),
                  "warm_start.segments"));
  EXPECT_TRUE(Has(with([](pb::PlanRequest* r) {
                    r->mutable_warm_start()->mutable_segments(3)->set_duration_s(0);
                  }),
                  "warm_start.segments[3].duration_s"));
  EXPECT_TRUE(Has(
      with([](pb::PlanRequest* r) {
        r->mutable_warm_start()->mutable_segments(2)->mutable_lateral_accel_m_s2()->RemoveLast();
      }),
      "warm_start.segments[2].lateral_accel_m_s2"));
  EXPECT_TRUE(Has(with([](pb::PlanRequest* r) {
                    r->mutable_warm_start()->mutable_segments(0)->set_lateral_accel_m_s2(5, NAN);
                  }),
                  "warm_start.segments[0].lateral_accel_m_s2[5]"));
  EXPECT_TRUE(Has(with([](pb::PlanRequest* r) { r->mutable_options()->set_steps_per_segment(90); }),
                  "warm_start.segments[0].lateral_accel_m_s2"));
}

}  // namespace
}  // namespace mspddp::server::testing
