#pragma once

// Helpers for the reliability tests: process memory, the server's load as GetServerInfo reports
// it, a walk over every number of a message, requests that run until cancelled, and test
// certificates made with the openssl command.

#include <cstdint>
#include <optional>
#include <string>

#include "google/protobuf/message.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"

namespace mspddp::reliability {

namespace pb = ::mspddp::planner::v1;

// Resident set size of this process from /proc/self/statm; 0 if unreadable.
int64_t ResidentBytes();

// GetServerInfo with a 10 s deadline; nullopt when the call fails.
std::optional<pb::ServerInfo> FetchInfo(pb::TrajectoryPlanner::Stub* stub);

// Polls (at most `tries` times, 20 ms apart) until GetServerInfo answers; false if never.
bool WaitReachable(pb::TrajectoryPlanner::Stub* stub, int tries = 1000);
// Polls (at most `tries` times, 20 ms apart) until no call runs or waits; false if never.
bool WaitIdle(pb::TrajectoryPlanner::Stub* stub, int tries = 3000);
// Polls until at least `running` calls are being solved; false if never.
bool WaitRunning(pb::TrajectoryPlanner::Stub* stub, uint32_t running, int tries = 3000);

// Every double and float field (nested and repeated too) is finite; `bad_field` gets the first
// field path that is not.
bool AllFinite(const google::protobuf::Message& message, std::string* bad_field);

// Scenario 2 with its second waypoint 1.4e6 m away, out of reach (1 m/s, at most 38 s per
// segment): the solve takes hundreds of iterations (the more steps the fewer) and runs to
// max_iterations when that is lower. Long-running but bounded. Steps are
// server::testing::ScaledSteps(steps_per_segment).
pb::PlanRequest FarWaypointRequest(uint32_t steps_per_segment, uint32_t max_iterations = 100000);

// PEM files in a fresh directory: a CA, a server certificate for localhost and 127.0.0.1 (SAN)
// signed by it, a client certificate signed by it, and a second, untrusted ("rogue") CA with a
// client certificate of its own.
struct TestCerts {
  std::string dir;
  std::string ca_cert, server_cert, server_key, client_cert, client_key;
  std::string rogue_ca_cert, rogue_client_cert, rogue_client_key;
};
// Runs openssl; nullopt (with the command's output in *log) when it fails.
std::optional<TestCerts> MakeTestCerts(std::string* log);

}  // namespace mspddp::reliability
