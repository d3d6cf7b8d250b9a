// SIGTERM on the real mspddp-server binary with calls in flight: every admitted call ends with its
// result or, once --grace has passed, CANCELLED; none hangs; the process exits 0.

#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <thread>
#include <vector>

#include "tests/reliability/reliability_util.h"
#include "tests/support/process_util.h"
#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

using server::testing::CallOutcome;
using server::testing::LoopbackChannel;
using server::testing::StreamingCall;

// This process's channels are polled only while a call is active (no 5 s backup poll), as in a
// client busy elsewhere: an idle connection then never answers the server's GOAWAY.
[[maybe_unused]] const bool kNoBackupPoll =
    setenv("GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS", "0", /*overwrite=*/1) == 0;

struct Cleanup {
  std::function<void()> run;
  ~Cleanup() { run(); }
};

// The server's log says it listens (bounded: 1000 looks, 20 ms apart). Tests connect only then:
// without the backup poll a failed first connection is not retried while no call is active.
bool WaitListening(const std::string& log) {
  for (int i = 0; i < 1000; ++i) {
    if (testing_util::ReadFile(log).find("listening on") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST(SigtermTest, CallsInFlightEndWithResultOrCancelledAndTheServerExitsZero) {
  const int port = testing_util::FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const std::string log = testing_util::UniqueTempPath(".log");
  // Three workers and one queue slot: two calls that need far longer than the grace, one that
  // converges well within it, and a fourth long one queued behind them.
  const int pid = testing_util::SpawnBackground(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:" + std::to_string(port), "--workers=3",
       "--max-queue=1", "--grace=1"},
      log);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(WaitListening(log)) << testing_util::ReadFile(log);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(port));
  ASSERT_TRUE(WaitReachable(stub.get())) << testing_util::ReadFile(log);

  // Some 300 iterations of 270 000 steps (three segments of 90 000), far past the grace of 1 s
  // (a third of the steps came too near it once the solver got faster).
  const pb::PlanRequest long_solve = FarWaypointRequest(/*steps=*/90000);
  pb::PlanRequest converging = server::testing::Scenario2Request();
  converging.set_progress_every(1);
  constexpr size_t kConverging = 2;  // calls[2]; the others outlast the grace
  const std::vector<const pb::PlanRequest*> requests = {&long_solve, &long_solve, &converging,
                                                        &long_solve};
  std::vector<std::unique_ptr<StreamingCall>> calls;
  calls.reserve(requests.size());  // reader threads index it while calls are added (TSan)
  std::vector<CallOutcome> outcomes(requests.size());
  std::vector<std::atomic<bool>> done(requests.size());
  std::vector<std::thread> readers;
  // On an early return (a failed ASSERT) the server is killed, which ends the calls being read.
  int live_pid = pid;
  Cleanup cleanup{[&] {
    if (live_pid > 0) testing_util::StopProcess(live_pid, SIGKILL, 60);
    for (std::thread& t : readers) t.join();
  }};
  for (size_t i = 0; i < requests.size(); ++i) {
    calls.push_back(
        std::make_unique<StreamingCall>(stub.get(), *requests[i], std::chrono::seconds(300)));
    if (i < 3) {
      ASSERT_TRUE(calls[i]->WaitForProgress()) << "call " << i << " was not solved";
    }
    readers.emplace_back([&, i] {
      outcomes[i] = calls[i]->Finish();
      done[i].store(true);
    });
  }
  // The last call is admitted: queued behind the three, or running once the converging one ended.
  bool admitted = false;
  for (int i = 0; i < 1000 && !admitted; ++i) {
    const std::optional<pb::ServerInfo> info = FetchInfo(stub.get());
    admitted = info && (info->queued_calls() == 1 ||
                        (done[kConverging].load() && info->running_calls() == 3));
    if (!admitted) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(admitted);

  const int exit_code = testing_util::StopProcess(pid, SIGTERM, /*timeout_s=*/240);
  live_pid = -1;  // reaped (or killed at the timeout)
  for (std::thread& t : readers) t.join();
  readers.clear();
  EXPECT_EQ(exit_code, 0) << testing_util::ReadFile(log);

  for (size_t i = 0; i < outcomes.size(); ++i) {
    const CallOutcome& o = outcomes[i];
    const bool long_call = i != kConverging;
    if (long_call) {
      // Needs far more than the grace: cancelled when it ends.
      EXPECT_EQ(o.status.error_code(), grpc::StatusCode::CANCELLED)
          << "call " << i << ": " << o.status.error_message();
      EXPECT_EQ(o.result(), nullptr);
    } else {
      ASSERT_TRUE(o.status.ok()) << o.status.error_message() << "\n" << testing_util::ReadFile(log);
      ASSERT_NE(o.result(), nullptr);
      EXPECT_EQ(o.result()->status(), pb::PLAN_STATUS_CONVERGED);
    }
  }
  EXPECT_NE(testing_util::ReadFile(log).find("shut down"), std::string::npos);
}

// A client that keeps its connection open but makes no call does not hold a SIGTERM up: once
// every call has ended, the server closes the idle connections rather than waiting for their
// clients to answer its GOAWAY. This one never does; without the close gRPC would wait for it
// until its own timeout, past the 10 s allowed.
TEST(SigtermTest, IdleConnectionsDoNotHoldTheDrainUp) {
  const int port = testing_util::FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const std::string log = testing_util::UniqueTempPath(".log");
  const int pid = testing_util::SpawnBackground(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:" + std::to_string(port), "--workers=1",
       "--grace=60"},
      log);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(WaitListening(log)) << testing_util::ReadFile(log);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(port));
  const CallOutcome served = server::testing::Plan(stub.get(), server::testing::Scenario2Request());
  EXPECT_TRUE(served.status.ok()) << served.status.error_message();
  EXPECT_EQ(testing_util::StopProcess(pid, SIGTERM, /*timeout_s=*/10), 0)
      << testing_util::ReadFile(log);
}

}  // namespace
}  // namespace mspddp::reliability
