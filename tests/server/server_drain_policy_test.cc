// When a call holds its status back, and for how long, without gRPC.

#include <atomic>
#include <chrono>
#include <thread>

#include "gtest/gtest.h"
#include "server/drain_policy.h"

namespace mspddp::server {
namespace {

using std::chrono::milliseconds;
using SystemClock = std::chrono::system_clock;

TEST(DrainPolicyTest, ACallHoldsItsStatusBackInADrainOnly) {
  DrainPolicy policy(milliseconds(1000), /*max_connection_age_s=*/0,
                     /*max_connection_age_grace_s=*/600);
  policy.CallStarted("ipv4:127.0.0.1:1234");
  EXPECT_FALSE(policy.HoldsStatusBack("ipv4:127.0.0.1:1234"));
  EXPECT_FALSE(policy.draining());
  policy.BeginDrain(SystemClock::now() + std::chrono::seconds(10));
  EXPECT_TRUE(policy.draining());
  EXPECT_TRUE(policy.HoldsStatusBack("ipv4:127.0.0.1:1234"));
}

TEST(DrainPolicyTest, TheLingerLastsItsTimeButEndsWithTheGrace) {
  DrainPolicy policy(milliseconds(1000), 0, 600);
  const auto before = SystemClock::now();
  EXPECT_GE(policy.LingerEnd() - before, milliseconds(1000));
  const auto grace_end = SystemClock::now() + milliseconds(100);
  policy.BeginDrain(grace_end);
  EXPECT_EQ(policy.LingerEnd(), grace_end);
}

TEST(DrainPolicyTest, WaitUntilIdleReturnsOnceNoCallIsInFlight) {
  DrainPolicy policy(milliseconds(1000), 0, 600);
  CallRegistry calls;
  policy.BeginDrain(SystemClock::now() + std::chrono::seconds(10));
  const auto start = SystemClock::now();
  EXPECT_EQ(policy.WaitUntilIdle(calls), DrainPolicy::Idle::kQuiet);
  EXPECT_GE(SystemClock::now() - start, DrainPolicy::kQuiet);
  EXPECT_FALSE(calls.shutting_down());
}

TEST(DrainPolicyTest, WaitUntilIdleCancelsTheCallsStillInFlightAtTheGracesEnd) {
  DrainPolicy policy(milliseconds(1000), 0, 600);
  CallRegistry calls;
  std::atomic<bool> cancel{false};
  calls.Register(&cancel);
  policy.BeginDrain(SystemClock::now() + milliseconds(20));
  std::thread call([&] {
    while (!cancel.load()) std::this_thread::sleep_for(milliseconds(1));
    calls.Unregister(&cancel);  // the call ends once cancelled
  });
  EXPECT_EQ(policy.WaitUntilIdle(calls), DrainPolicy::Idle::kQuiet);
  call.join();
  EXPECT_TRUE(calls.shutting_down());
}

// A call left past the grace with no solve running (its client does not read its result) ends
// the wait after kUnread, not at the backstop: the drain then closes its connection.
TEST(DrainPolicyTest, PastTheGraceACallWithNoSolveLeftIsTakenForUnread) {
  DrainPolicy policy(milliseconds(1000), 0, 600);
  CallRegistry calls;
  std::atomic<bool> cancel{false};
  calls.Register(&cancel);  // cancelled, but it never ends on its own
  policy.BeginDrain(SystemClock::now() + milliseconds(20));
  EXPECT_EQ(policy.WaitUntilIdle(calls, [] { return false; }), DrainPolicy::Idle::kUnread);
  EXPECT_TRUE(cancel.load());
  calls.Unregister(&cancel);
}

}  // namespace
}  // namespace mspddp::server
