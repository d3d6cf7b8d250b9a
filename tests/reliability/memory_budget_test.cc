// The server-wide memory budget (--memory_budget_mb): plans are admitted while their estimates fit
// beside what the calls in flight hold, refused RESOURCE_EXHAUSTED naming the budget when they do
// not, and the budget is given back when a call is over.

#include "server/memory_budget.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

using server::EstimatePlanBytes;
using server::MemoryBudget;
using server::ServerConfig;
using server::testing::CallOutcome;
using server::testing::LoopbackChannel;
using server::testing::Plan;
using server::testing::Scenario2Request;
using server::testing::SlowRequest;
using server::testing::StreamingCall;
namespace pb = ::mspddp::planner::v1;

TEST(MemoryBudgetTest, ReservesWhatFitsAndGivesItBack) {
  MemoryBudget budget(1000);
  EXPECT_TRUE(budget.TryReserve(600));
  EXPECT_FALSE(budget.TryReserve(401));
  EXPECT_TRUE(budget.TryReserve(400));
  EXPECT_EQ(budget.used_bytes(), 1000);
  budget.Release(600);
  EXPECT_TRUE(budget.TryReserve(500));
  MemoryBudget unlimited(0);
  EXPECT_TRUE(unlimited.TryReserve(int64_t{1} << 50));
}

TEST(MemoryBudgetTest, EstimateCountsStepsAndTrajectoryPoints) {
  EXPECT_EQ(EstimatePlanBytes(1000, 0), 1000 * server::kSolverBytesPerStep);
  EXPECT_EQ(EstimatePlanBytes(1000, 1001) - EstimatePlanBytes(1000, 0),
            1001 * server::kResultBytesPerPoint);
}

// The request's total steps for an estimate of about `mib` MiB with its full trajectory.
uint32_t StepsPerSegmentFor(double mib, int segments) {
  const double per_step = server::kSolverBytesPerStep + server::kResultBytesPerPoint;
  return static_cast<uint32_t>(mib * 1024 * 1024 / per_step / segments);
}

// A call's share is given back at OnDone, which gRPC may run just after the client has seen the
// call's status: a call right after another is retried (bounded) while it is refused for memory.
CallOutcome PlanWhenAdmitted(pb::TrajectoryPlanner::Stub* stub, const pb::PlanRequest& request) {
  CallOutcome outcome;
  for (int i = 0; i < 100; ++i) {
    outcome = Plan(stub, request);
    if (outcome.status.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return outcome;
}

std::unique_ptr<StreamingCall> StartWhenAdmitted(pb::TrajectoryPlanner::Stub* stub,
                                                 const pb::PlanRequest& request) {
  for (int i = 0; i < 100; ++i) {
    auto call = std::make_unique<StreamingCall>(stub, request, std::chrono::seconds(60));
    if (call->WaitForProgress()) return call;
    call->Finish();  // refused: its status read before the next try
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return nullptr;
}

TEST(MemoryBudgetTest, ServerRefusesWhatExceedsTheBudgetAndAdmitsOnceItIsGivenBack) {
  ServerConfig config;
  config.workers = 2;
  config.memory_budget_mb = 64;
  const auto server = server::testing::StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));

  // GetServerInfo says the budget.
  {
    grpc::ClientContext context;
    pb::ServerInfo info;
    ASSERT_TRUE(stub->GetServerInfo(&context, pb::GetServerInfoRequest(), &info).ok());
    EXPECT_EQ(info.limits().memory_budget_mb(), 64u);
  }
  // More than the whole budget on its own: refused at once, naming the budget.
  pb::PlanRequest huge = Scenario2Request();
  huge.mutable_options()->set_steps_per_segment(StepsPerSegmentFor(80, 3));
  const CallOutcome refused = Plan(stub.get(), huge);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.status.error_message().find("--memory_budget_mb"), std::string::npos)
      << refused.status.error_message();
  EXPECT_NE(refused.status.error_message().find("whole memory budget"), std::string::npos);
  EXPECT_TRUE(refused.events.empty());
  // Without its trajectory the same plan fits: the result's share of the estimate is gone.
  huge.set_omit_trajectory(true);
  huge.mutable_options()->set_max_iterations(1);
  EXPECT_TRUE(PlanWhenAdmitted(stub.get(), huge).status.ok());

  // A slow call holding about 40 MiB: a second of the same size does not fit beside it...
  pb::PlanRequest held = SlowRequest(100000, 1000, 10);
  held.mutable_options()->set_steps_per_segment(StepsPerSegmentFor(40, 13));
  held.mutable_options()->set_tolerance(1e-300);  // runs until cancelled
  const std::unique_ptr<StreamingCall> first = StartWhenAdmitted(stub.get(), held);
  ASSERT_NE(first, nullptr);
  const CallOutcome second = Plan(stub.get(), held);
  EXPECT_EQ(second.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(second.status.error_message().find("calls in flight hold"), std::string::npos)
      << second.status.error_message();
  // ... while a small plan does.
  EXPECT_TRUE(PlanWhenAdmitted(stub.get(), Scenario2Request()).status.ok());
  // Once the first call is over its share is given back: the same plan is admitted.
  first->Cancel();
  EXPECT_EQ(first->Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  pb::PlanRequest again = held;
  again.mutable_options()->set_max_iterations(1);
  again.mutable_options()->clear_tolerance();
  const CallOutcome admitted = PlanWhenAdmitted(stub.get(), again);
  EXPECT_TRUE(admitted.status.ok()) << admitted.status.error_message();
}

}  // namespace
}  // namespace mspddp::reliability
