// The registry of calls in flight, without gRPC: what a shutdown cancels and what its drain waits
// on.

#include <atomic>
#include <chrono>
#include <thread>

#include "gtest/gtest.h"
#include "server/call_registry.h"

namespace mspddp::server {
namespace {

using std::chrono::milliseconds;
using SystemClock = std::chrono::system_clock;

TEST(CallRegistryTest, CancelAllStopsTheRegisteredCallsOnly) {
  CallRegistry registry;
  std::atomic<bool> in_flight{false}, ended{false};
  registry.Register(&in_flight);
  registry.Register(&ended);
  registry.Unregister(&ended);
  EXPECT_FALSE(registry.shutting_down());
  registry.CancelAll();
  EXPECT_TRUE(registry.shutting_down());
  EXPECT_TRUE(in_flight.load());
  EXPECT_FALSE(ended.load());
  registry.Unregister(&in_flight);
}

TEST(CallRegistryTest, WaitForQuietIsTrueOnceNoCallCameForTheQuietTime) {
  CallRegistry registry;
  const auto start = SystemClock::now();
  EXPECT_TRUE(registry.WaitForQuiet(milliseconds(20), start + std::chrono::seconds(10)));
  EXPECT_GE(SystemClock::now() - start, milliseconds(20));
}

TEST(CallRegistryTest, WaitForQuietIsFalseWhileACallIsInFlightAtTheDeadline) {
  CallRegistry registry;
  std::atomic<bool> cancel{false};
  registry.Register(&cancel);
  EXPECT_FALSE(registry.WaitForQuiet(milliseconds(1), SystemClock::now() + milliseconds(20)));
  registry.Unregister(&cancel);
}

TEST(CallRegistryTest, WaitForQuietWaitsForTheLastCallToEnd) {
  CallRegistry registry;
  std::atomic<bool> cancel{false};
  registry.Register(&cancel);
  std::thread ender([&] {
    std::this_thread::sleep_for(milliseconds(20));
    registry.Unregister(&cancel);
  });
  EXPECT_TRUE(
      registry.WaitForQuiet(milliseconds(5), SystemClock::now() + std::chrono::seconds(10)));
  ender.join();
}

}  // namespace
}  // namespace mspddp::server
