// ConnectionAges on a fake clock: which calls hold their status back on an aging connection.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "server/connection_ages.h"

namespace mspddp::server {
namespace {

using Clock = ConnectionAges::Clock;
using std::chrono::seconds;

const Clock::time_point kT0 = Clock::time_point() + std::chrono::hours(1);

TEST(ConnectionAgesTest, AConnectionMayBeClosingFromNinetyPercentOfItsAge) {
  ConnectionAges ages(/*max_age_s=*/100, /*max_age_grace_s=*/50);
  ages.Seen("ipv4:127.0.0.1:4000", kT0);
  EXPECT_FALSE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0));
  EXPECT_FALSE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(89)));
  EXPECT_TRUE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(90)));
  EXPECT_TRUE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(160)));
}

TEST(ConnectionAgesTest, ItsAgeCountsFromItsFirstCall) {
  ConnectionAges ages(100, 50);
  ages.Seen("ipv4:127.0.0.1:4000", kT0);
  ages.Seen("ipv4:127.0.0.1:4000", kT0 + seconds(80));  // a later call does not make it younger
  EXPECT_TRUE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(95)));
  ages.Seen("ipv4:127.0.0.1:4001", kT0 + seconds(80));  // another connection has its own age
  EXPECT_FALSE(ages.MayBeClosing("ipv4:127.0.0.1:4001", kT0 + seconds(95)));
}

TEST(ConnectionAgesTest, UnknownPeersAndDisabledAgesNeverHoldBack) {
  ConnectionAges ages(100, 50);
  EXPECT_FALSE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(1000)));
  ConnectionAges never(/*max_age_s=*/0, 50);
  never.Seen("ipv4:127.0.0.1:4000", kT0);
  EXPECT_FALSE(never.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(1000)));
  EXPECT_EQ(never.tracked(), 0u);
}

// Past age + 10 % + grace gRPC has closed the connection; a reused port is a new one.
TEST(ConnectionAgesTest, AReusedPortAfterTheOldConnectionClosedIsYoungAgain) {
  ConnectionAges ages(100, 50);
  ages.Seen("ipv4:127.0.0.1:4000", kT0);
  ages.Seen("ipv4:127.0.0.1:4000", kT0 + seconds(200));
  EXPECT_FALSE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(201)));
  EXPECT_TRUE(ages.MayBeClosing("ipv4:127.0.0.1:4000", kT0 + seconds(290)));
}

TEST(ConnectionAgesTest, ClosedConnectionsAreForgotten) {
  ConnectionAges ages(100, 50);
  for (int port = 0; port < 100; ++port) ages.Seen(std::to_string(port), kT0);
  EXPECT_EQ(ages.tracked(), 100u);
  ages.Seen("new", kT0 + seconds(200));  // every earlier one is past 161 s
  EXPECT_EQ(ages.tracked(), 1u);
}

TEST(ConnectionAgesTest, TrackingIsBoundedAndKeepsTheOlderConnections) {
  ConnectionAges ages(100, 50, /*max_tracked=*/3);
  for (int port = 0; port < 5; ++port) ages.Seen(std::to_string(port), kT0 + seconds(port));
  EXPECT_EQ(ages.tracked(), 3u);
  EXPECT_TRUE(ages.MayBeClosing("2", kT0 + seconds(95)));
  EXPECT_FALSE(ages.MayBeClosing("3", kT0 + seconds(95)));  // not tracked: no hold-back
}

}  // namespace
}  // namespace mspddp::server
