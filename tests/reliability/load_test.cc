// Overload, a storm of cancelled calls and a client that stops reading, against a real server on a
// loopback port. Counts and times are bounded; outcomes are checked, never durations.

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "server/worker_pool.h"
#include "tests/reliability/reliability_util.h"
#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

using server::ServerConfig;
using server::testing::CallOutcome;
using server::testing::LoopbackChannel;
using server::testing::Plan;
using server::testing::Scenario2Request;
using server::testing::StartLoopbackServer;
using server::testing::StreamingCall;

constexpr int64_t kMiB = 1 << 20;
#ifdef MSPDDP_SANITIZED
// ASan keeps freed memory in its quarantine (scripts/test.sh sets 64 MiB), TSan its shadow memory;
// LeakSanitizer checks leaks.
constexpr int64_t kAllocatorSlack = 256 * kMiB;
#else
constexpr int64_t kAllocatorSlack = 0;
#endif

std::unique_ptr<server::PlannerServer> Server(int workers, int max_queue) {
  ServerConfig config;
  config.workers = workers;
  config.max_queue = max_queue;
  return StartLoopbackServer(config);
}

void ExpectServed(pb::TrajectoryPlanner::Stub* stub) {
  const CallOutcome outcome = Plan(stub, Scenario2Request(), std::chrono::seconds(120));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  EXPECT_EQ(outcome.result()->status(), pb::PLAN_STATUS_CONVERGED);
}

// Solves every worker once so that later RSS readings do not count the solvers' first workspaces.
void WarmUp(pb::TrajectoryPlanner::Stub* stub, int workers, const pb::PlanRequest& request) {
  std::vector<std::thread> threads;
  for (int i = 0; i < workers; ++i) {
    threads.emplace_back([&] { Plan(stub, request, std::chrono::seconds(120)); });
  }
  for (std::thread& t : threads) t.join();
}

TEST(LoadTest, TenTimesCapacityOverflowIsRefusedAtOnceAndAdmittedCallsGetResults) {
  constexpr int kWorkers = 2, kQueue = 2, kCapacity = kWorkers + kQueue;
  constexpr int kCalls = 10 * kCapacity;
  auto server = Server(kWorkers, kQueue);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  // 300 iterations of 30 000 steps, far longer than sending the overflow takes: no admitted call
  // ends meanwhile.
  const pb::PlanRequest admitted_request = FarWaypointRequest(/*steps=*/10000, /*max_iter=*/300);
  WarmUp(stub.get(), kWorkers, FarWaypointRequest(10000, 2));
  const int64_t rss_before = ResidentBytes();

  std::atomic<int> admitted_done{0};
  std::vector<CallOutcome> admitted(kCapacity);
  std::vector<std::thread> admitted_threads;
  for (int i = 0; i < kCapacity; ++i) {
    admitted_threads.emplace_back([&, i] {
      admitted[i] = Plan(stub.get(), admitted_request, std::chrono::seconds(600));
      admitted_done.fetch_add(1);
    });
  }
  ASSERT_TRUE(WaitRunning(stub.get(), kWorkers));
  ASSERT_TRUE(server::testing::WaitForQueued(stub.get(), kQueue));

  struct Overflow {
    CallOutcome outcome;
    int admitted_done_when_refused = -1;
  };
  std::vector<Overflow> overflow(kCalls - kCapacity);
  std::vector<std::thread> overflow_threads;
  for (size_t i = 0; i < overflow.size(); ++i) {
    overflow_threads.emplace_back([&, i] {
      overflow[i].outcome = Plan(stub.get(), admitted_request, std::chrono::seconds(600));
      overflow[i].admitted_done_when_refused = admitted_done.load();
    });
  }
  for (std::thread& t : overflow_threads) t.join();
  for (std::thread& t : admitted_threads) t.join();
  const int64_t rss_after = ResidentBytes();

  int refused = 0;
  for (const Overflow& o : overflow) {
    EXPECT_EQ(o.outcome.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
        << o.outcome.status.error_message();
    EXPECT_TRUE(o.outcome.events.empty());
    // "At once": refused while every admitted call was still being served.
    EXPECT_EQ(o.admitted_done_when_refused, 0);
    refused += o.outcome.status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
  }
  int served = 0;
  for (const CallOutcome& a : admitted) {
    EXPECT_TRUE(a.status.ok()) << a.status.error_message();
    ASSERT_NE(a.result(), nullptr);
    EXPECT_NE(a.result()->status(), pb::PLAN_STATUS_UNSPECIFIED);
    served += a.status.ok();
  }
  std::cout << "overload: " << kCalls << " calls, " << served << " served, " << refused
            << " RESOURCE_EXHAUSTED; RSS " << rss_before / kMiB << " MiB -> " << rss_after / kMiB
            << " MiB\n";
  EXPECT_EQ(served + refused, kCalls);
  EXPECT_LT(rss_after - rss_before, 256 * kMiB + kAllocatorSlack);
  ASSERT_TRUE(WaitIdle(stub.get()));
  ExpectServed(stub.get());
}

// A burst arriving before the workers wake is admitted up to workers + queue (found by the test
// above: the pool used to count jobs idle workers were about to take as waiting).
TEST(LoadTest, BurstIsAdmittedUpToWorkersPlusQueue) {
  for (const int max_queue : {0, 2}) {
    server::WorkerPool pool(/*workers=*/2, max_queue);
    pool.WaitReady();
    std::mutex mu;
    std::condition_variable cv;
    bool release = false;
    int ran = 0;
    auto blocking = [&](server::WorkerContext&) {
      std::unique_lock lock(mu);
      cv.wait(lock, [&] { return release; });
      ++ran;
    };
    for (int i = 0; i < 2 + max_queue; ++i) {
      EXPECT_TRUE(pool.TrySubmit(blocking)) << "job " << i << ", max_queue " << max_queue;
    }
    EXPECT_FALSE(pool.TrySubmit(blocking)) << "max_queue " << max_queue;
    {
      std::lock_guard lock(mu);
      release = true;
    }
    cv.notify_all();
    pool.Stop();
    EXPECT_EQ(ran, 2 + max_queue);
  }
}

TEST(LoadTest, ThousandCallsCancelledMidSolveLeaveEveryWorkerIdle) {
  constexpr int kWorkers = 2, kClients = 6, kCalls = 1000;
  auto server = Server(kWorkers, 64);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  // Small (three segments of 300 steps) but hundreds of iterations: the cancel, sent after the
  // first progress event, lands mid-solve.
  const pb::PlanRequest request = FarWaypointRequest(/*steps=*/300);
  WarmUp(stub.get(), kWorkers, FarWaypointRequest(300, 5));
  const int64_t rss_before = ResidentBytes();

  std::atomic<int> next{0}, cancelled{0}, finished{0}, other{0}, no_progress{0};
  std::mutex mu;
  std::string first_other;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&] {
      while (next.fetch_add(1) < kCalls) {
        StreamingCall call(stub.get(), request, std::chrono::seconds(120));
        if (!call.WaitForProgress()) no_progress.fetch_add(1);  // mid-solve: after an iteration
        call.Cancel();
        const CallOutcome outcome = call.Finish();
        if (outcome.status.error_code() == grpc::StatusCode::CANCELLED && !outcome.result()) {
          cancelled.fetch_add(1);
        } else if (outcome.status.ok() && outcome.result()) {
          finished.fetch_add(1);  // the solve ended before the cancel reached it
        } else {
          other.fetch_add(1);
          std::lock_guard lock(mu);
          if (first_other.empty()) first_other = outcome.status.error_message();
        }
      }
    });
  }
  for (std::thread& t : clients) t.join();
  const double storm_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  ASSERT_TRUE(WaitIdle(stub.get()));
  const std::optional<pb::ServerInfo> info = FetchInfo(stub.get());
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->running_calls(), 0u);
  EXPECT_EQ(info->queued_calls(), 0u);
  ExpectServed(stub.get());
  const int64_t rss_after = ResidentBytes();
  std::cout << "cancel storm: " << kCalls << " calls in " << storm_s << " s, " << cancelled
            << " cancelled, " << finished << " finished first; RSS " << rss_before / kMiB
            << " MiB -> " << rss_after / kMiB << " MiB\n";
  EXPECT_EQ(no_progress.load(), 0);
  EXPECT_EQ(other.load(), 0) << "e.g. " << first_other;
  EXPECT_EQ(cancelled + finished, kCalls);
  EXPECT_GT(cancelled.load(), kCalls / 2);  // cancels do stop solves mid-way
  EXPECT_LT(rss_after - rss_before, 64 * kMiB + kAllocatorSlack);
}

TEST(LoadTest, ClientThatStopsReadingDoesNotHoldTheWorker) {
  auto server = Server(/*workers=*/1, /*max_queue=*/4);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  // Progress every iteration and a result of some 80 000 trajectory points (about 4 MB; a tenth
  // under sanitizers): more than the HTTP/2 windows, so the server's writes stall while nobody
  // reads.
  pb::PlanRequest request = server::testing::SlowRequest(/*max_iterations=*/40,
                                                         /*steps_per_segment=*/6000);
  grpc::ClientContext stalled_context;
  stalled_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(600));
  std::unique_ptr<grpc::ClientReader<pb::PlanEvent>> stalled =
      stub->PlanTrajectory(&stalled_context, request);  // sent; never read until the end

  ASSERT_TRUE(WaitRunning(stub.get(), 1));
  ASSERT_TRUE(WaitIdle(stub.get(), /*tries=*/9000))
      << "the worker stayed busy with the unread call";
  ExpectServed(stub.get());  // the only worker is free for the next call

  // Reading now delivers what the solve produced: the result, then OK.
  std::vector<pb::PlanEvent> events;
  for (pb::PlanEvent event; stalled->Read(&event);) events.push_back(std::move(event));
  const grpc::Status status = stalled->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_result());
  EXPECT_NE(events.back().result().status(), pb::PLAN_STATUS_UNSPECIFIED);
  const int segments = request.waypoints_size() + 1;
  EXPECT_EQ(events.back().result().trajectory_size(),
            segments * static_cast<int>(request.options().steps_per_segment()) + 1);
}

}  // namespace
}  // namespace mspddp::reliability
