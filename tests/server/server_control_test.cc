// End-to-end call control: cancel, deadline, a full queue, health and shutdown.

#include <gtest/gtest.h>

#include <functional>
#include <future>
#include <thread>

#include "tests/support/server_util.h"

namespace mspddp::server::testing {
namespace {

namespace health = ::grpc::health::v1;

std::unique_ptr<PlannerServer> OneWorkerServer(int max_queue = 64, double grace_s = 30) {
  ServerConfig config;
  config.workers = 1;
  config.max_queue = max_queue;
  config.grace_s = grace_s;
  return StartLoopbackServer(config);
}

void ExpectServed(pb::TrajectoryPlanner::Stub* stub) {
  // Bounded: a worker still stuck in the cancelled solve makes this fail, not hang.
  const CallOutcome outcome = Plan(stub, Scenario2Request(), std::chrono::seconds(60));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  EXPECT_EQ(outcome.result()->status(), pb::PLAN_STATUS_CONVERGED);
}

TEST(ControlTest, CancelledCallEndsCancelledAndFreesItsWorker) {
  auto server = OneWorkerServer();
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  StreamingCall slow(stub.get(), SlowRequest());
  ASSERT_TRUE(slow.WaitForProgress());
  slow.Cancel();
  const CallOutcome outcome = slow.Finish();
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_EQ(outcome.result(), nullptr);
  ExpectServed(stub.get());
}

TEST(ControlTest, ShortDeadlineGivesDeadlineExceededAndFreesItsWorker) {
  auto server = OneWorkerServer();
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const CallOutcome outcome = Plan(stub.get(), SlowRequest(), std::chrono::milliseconds(300));
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED)
      << outcome.status.error_message();
  EXPECT_EQ(outcome.result(), nullptr);
  ExpectServed(stub.get());
}

TEST(ControlTest, FullQueueGivesResourceExhaustedAtOnce) {
  auto server = OneWorkerServer(/*max_queue=*/1);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  StreamingCall running(stub.get(), SlowRequest());
  ASSERT_TRUE(running.WaitForProgress());  // holds the only worker
  StreamingCall queued(stub.get(), SlowRequest());
  ASSERT_TRUE(WaitForQueued(stub.get(), 1));  // holds the only queue slot
  const CallOutcome rejected = Plan(stub.get(), Scenario2Request());
  EXPECT_EQ(rejected.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << rejected.status.error_message();
  EXPECT_TRUE(rejected.events.empty());
  running.Cancel();
  queued.Cancel();
  EXPECT_EQ(running.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_EQ(queued.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  // The client sees CANCELLED at once; the server drops the queued call when a worker takes it.
  ASSERT_TRUE(WaitForQueued(stub.get(), 0));
  ExpectServed(stub.get());
}

TEST(ControlTest, QueuedCallIsServedWhenTheWorkerFrees) {
  auto server = OneWorkerServer(/*max_queue=*/1);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  StreamingCall first(stub.get(), SlowRequest());
  ASSERT_TRUE(first.WaitForProgress());
  StreamingCall second(stub.get(), Scenario2Request());
  ASSERT_TRUE(WaitForQueued(stub.get(), 1));
  first.Cancel();
  EXPECT_EQ(first.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  const CallOutcome outcome = second.Finish();
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  EXPECT_EQ(outcome.result()->status(), pb::PLAN_STATUS_CONVERGED);
  EXPECT_GT(outcome.result()->queue_time_ms(), 0.0);
}

TEST(ControlTest, SlowReaderStillGetsOrderedProgressAndTheResult) {
  auto server = OneWorkerServer();
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  // Not reading while the server solves: progress piles up server-side and is coalesced.
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  auto reader = stub->PlanTrajectory(&context, SlowRequest(10, 20000, 0));
  ASSERT_TRUE(WaitForQueued(stub.get(), 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::vector<pb::PlanEvent> events;
  pb::PlanEvent event;
  while (reader->Read(&event)) events.push_back(event);
  const grpc::Status status = reader->Finish();
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_result());
  EXPECT_EQ(events.back().result().status(), pb::PLAN_STATUS_MAX_ITERATIONS);
  uint32_t previous = 0;
  for (size_t i = 0; i + 1 < events.size(); ++i) {
    ASSERT_TRUE(events[i].has_progress());
    EXPECT_GT(events[i].progress().iteration(), previous);
    previous = events[i].progress().iteration();
  }
}

health::HealthCheckResponse::ServingStatus Check(health::Health::Stub* stub,
                                                 const std::string& service) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  health::HealthCheckRequest request;
  request.set_service(service);
  health::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return response.status();
}

TEST(ControlTest, HealthIsServingThenNotServingOnShutdown) {
  auto server = OneWorkerServer(64, /*grace_s=*/30);
  ASSERT_NE(server, nullptr);
  auto health_stub = health::Health::NewStub(LoopbackChannel(server->port()));
  const std::string service_name = pb::TrajectoryPlanner::service_full_name();
  EXPECT_EQ(Check(health_stub.get(), ""), health::HealthCheckResponse::SERVING);
  EXPECT_EQ(Check(health_stub.get(), service_name), health::HealthCheckResponse::SERVING);

  grpc::ClientContext watch_context;
  health::HealthCheckRequest request;
  request.set_service(service_name);
  auto watch = health_stub->Watch(&watch_context, request);
  health::HealthCheckResponse response;
  ASSERT_TRUE(watch->Read(&response));
  EXPECT_EQ(response.status(), health::HealthCheckResponse::SERVING);

  std::thread shutdown([&] { server->Shutdown(); });
  ASSERT_TRUE(watch->Read(&response));
  EXPECT_EQ(response.status(), health::HealthCheckResponse::NOT_SERVING);
  watch_context.TryCancel();  // the watch is an in-flight call too: let the drain end
  while (watch->Read(&response)) {
  }
  watch->Finish();
  shutdown.join();
  // Stopped: no new calls are accepted.
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const CallOutcome after = Plan(stub.get(), Scenario2Request(), std::chrono::seconds(5));
  EXPECT_FALSE(after.status.ok());
}

// Two calls still solving when Shutdown starts (stopped at 20 iterations, before they converge
// from 18 s), read by `read`, which fills outcomes[0] and [1]: Shutdown waits for both, and both
// end OK with their result. The results are large (18 MB): once the last call is done gRPC
// closes the connections, and before calls held their status back for the drain's linger, a
// client that had not read everything by then lost it ("Connection reset by peer", now and then
// in full ctest runs on a loaded machine).
void ExpectTheDrainToDeliverTwoLargeResults(
    const std::function<void(StreamingCall&, StreamingCall&, CallOutcome*)>& read) {
  ServerConfig config;
  config.workers = 2;
  config.grace_s = 120;
  auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const pb::PlanRequest request = SlowRequest(20, 50000, 5);
  StreamingCall a(stub.get(), request);
  StreamingCall b(stub.get(), request);
  ASSERT_TRUE(a.WaitForProgress());
  ASSERT_TRUE(b.WaitForProgress());
  std::thread shutdown([&] { server->Shutdown(); });
  CallOutcome outcomes[2];
  read(a, b, outcomes);
  shutdown.join();
  for (const CallOutcome& outcome : outcomes) {
    ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    ASSERT_NE(outcome.result(), nullptr);
    EXPECT_EQ(outcome.result()->status(), pb::PLAN_STATUS_MAX_ITERATIONS);
    EXPECT_GT(outcome.result()->iterations(), 0u);
  }
}

// A client reading both streams at once, each on its own thread.
TEST(ControlTest, ShutdownLetsInFlightCallsFinish) {
  ExpectTheDrainToDeliverTwoLargeResults([](StreamingCall& a, StreamingCall& b, CallOutcome* out) {
    std::thread read_b([&] { out[1] = b.Finish(); });
    out[0] = a.Finish();
    read_b.join();
  });
}

// A client that reads one stream after the other and takes its time over the first.
TEST(ControlTest, ShutdownKeepsAResultTheClientReadsLater) {
  ExpectTheDrainToDeliverTwoLargeResults([](StreamingCall& a, StreamingCall& b, CallOutcome* out) {
    out[0] = a.Finish();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // b's solve ends meanwhile
    out[1] = b.Finish();
  });
}

TEST(ControlTest, ShutdownCancelsCallsStillRunningAfterTheGrace) {
  auto server = OneWorkerServer(64, /*grace_s=*/0.2);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  StreamingCall slow(stub.get(), SlowRequest());
  ASSERT_TRUE(slow.WaitForProgress());
  server->Shutdown();  // bounded by the grace: the solve is stopped, not waited for
  const CallOutcome outcome = slow.Finish();
  EXPECT_FALSE(outcome.status.ok());
  EXPECT_EQ(outcome.result(), nullptr);
}

// One worker; connections closed after max_age_s (a 120 s grace); calls on an aged connection
// hold their status back for linger_s.
std::unique_ptr<PlannerServer> AgingServer(double max_age_s, double linger_s = 1) {
  ServerConfig config;
  config.workers = 1;
  config.max_connection_age_s = max_age_s;
  config.max_connection_age_grace_s = 120;
  config.drain_linger_s = linger_s;
  config.grace_s = 120;
  return StartLoopbackServer(config);
}

TEST(ControlTest, AgedConnectionLetsItsCallFinishAndClientsReconnect) {
  auto server = AgingServer(/*max_age_s=*/0.1);  // far shorter than the call below
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const CallOutcome slow = Plan(stub.get(), SlowRequest(20, 50000, 5));  // many times max_age
  ASSERT_TRUE(slow.status.ok()) << slow.status.error_message();
  ASSERT_NE(slow.result(), nullptr);
  EXPECT_EQ(slow.result()->status(), pb::PLAN_STATUS_MAX_ITERATIONS);
  ExpectServed(stub.get());  // the same channel reconnects after the GOAWAY
}

// A call holding its status back ends when its client cancels, not when the linger ends: a
// shutdown (here with a 120 s grace) waits for every call's end, and must not wait out 60 s.
TEST(ControlTest, ACancelEndsAHeldBackStatus) {
  auto server = AgingServer(/*max_age_s=*/0.1, /*linger_s=*/60);  // the call ends on an aged one
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  StreamingCall call(stub.get(), SlowRequest(20, 50000, 5));  // well past 0.1 s
  ASSERT_TRUE(call.WaitForResult());
  call.Cancel();
  EXPECT_EQ(call.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  auto shutdown = std::async(std::launch::async, [&] { server->Shutdown(); });
  EXPECT_EQ(shutdown.wait_for(std::chrono::seconds(30)), std::future_status::ready);
}

// Only a connection near its age holds the status back: here a held-back status would wait out
// a 60 s linger and miss the call's 20 s deadline.
TEST(ControlTest, YoungConnectionDoesNotHoldItsStatusBack) {
  auto server = AgingServer(/*max_age_s=*/3600, /*linger_s=*/60);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const CallOutcome outcome = Plan(stub.get(), SlowRequest(3, 5000, 0), std::chrono::seconds(20));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
}

}  // namespace
}  // namespace mspddp::server::testing
