#pragma once

// Helpers for end-to-end tests: a PlannerServer on 127.0.0.1 (port 0), stubs over a real TCP
// channel, and call drivers that collect every event and the final status.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"
#include "server/planner_server.h"

namespace mspddp::server::testing {

namespace pb = ::mspddp::planner::v1;

// Loopback only; aborts the test binary (via gtest ASSERT in the caller) when Start fails.
std::unique_ptr<PlannerServer> StartLoopbackServer(ServerConfig config);

// Receives results of any size (a long trajectory exceeds gRPC's default 4 MiB).
std::shared_ptr<grpc::Channel> LoopbackChannel(int port);

// The paper's scenario 2 (REPRODUCTION.md), written the way a client would.
pb::PlanRequest Scenario2Request();

// The home of the geographic tests: near Zurich (PX4's simulator home), its altitude AMSL.
inline constexpr double kHomeLatitude_deg = 47.397;
inline constexpr double kHomeLongitude_deg = 8.545;
inline constexpr double kHomeAltitude_m = 488;

// `local` in the geographic form at that home, as a ground station would write it: each pose as
// the latitude/longitude of its x (east) / y (north) at its height (server/geo.h), its compass
// heading, and altitude heights_above_home_m[i] (start, each waypoint, goal; missing ones 0),
// relative to home; the local poses cleared.
pb::PlanRequest ToGeographicRequest(const pb::PlanRequest& local,
                                    const std::vector<double>& heights_above_home_m = {});

// ASan slows the solver many times over (TSan much less: MSPDDP_SANITIZED is set to the factor
// by the top CMakeLists.txt). Tests that size a solve to keep a worker busy divide its steps by
// this, so that a sanitized solve lasts about as long as a plain one while each iteration (hence
// the reaction to a cancel or a deadline) stays short.
#ifdef MSPDDP_SANITIZED
inline constexpr uint32_t kSanitizerSlowdown = MSPDDP_SANITIZED;
#else
inline constexpr uint32_t kSanitizerSlowdown = 1;
#endif
uint32_t ScaledSteps(uint32_t steps_per_segment);  // divided by kSanitizerSlowdown, at least 1

// Scenario 2 made slow but bounded: more waypoints and many steps per segment (by default 13
// segments of 50000 steps, ScaledSteps: each iteration long enough for a test to act between
// them, and tens of iterations to converge).
pb::PlanRequest SlowRequest(uint32_t max_iterations = 1000, uint32_t steps_per_segment = 50000,
                            int extra_waypoints = 10);

struct CallOutcome {
  grpc::Status status;
  std::vector<pb::PlanEvent> events;
  const pb::PlanResult* result() const;  // the last event's result, or nullptr
};

CallOutcome Plan(pb::TrajectoryPlanner::Stub* stub, const pb::PlanRequest& request,
                 std::optional<std::chrono::milliseconds> timeout = std::chrono::seconds(120));

// The fields an INVALID_ARGUMENT status's google.rpc.BadRequest names, in order (none when it
// carries no BadRequest).
std::vector<std::string> BadRequestFields(const grpc::Status& status);

// A call driven step by step, for cancel/queue/shutdown tests.
class StreamingCall {
 public:
  StreamingCall(pb::TrajectoryPlanner::Stub* stub, const pb::PlanRequest& request,
                std::chrono::milliseconds timeout = std::chrono::seconds(120));
  // Reads until the first Progress event; false if the stream ended first.
  bool WaitForProgress() { return ReadUntil(&pb::PlanEvent::has_progress); }
  // Reads until the Result event; false if the stream ended first.
  bool WaitForResult() { return ReadUntil(&pb::PlanEvent::has_result); }
  void Cancel() { context_.TryCancel(); }
  // Reads the rest of the stream and returns the final status.
  CallOutcome Finish();
  const std::vector<pb::PlanEvent>& events() const { return events_; }

 private:
  bool ReadUntil(bool (pb::PlanEvent::*has)() const);

  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReader<pb::PlanEvent>> reader_;
  std::vector<pb::PlanEvent> events_;
};

// Polls GetServerInfo (bounded: at most `tries` times, 10 ms apart) until `queued` calls wait.
bool WaitForQueued(pb::TrajectoryPlanner::Stub* stub, uint32_t queued, int tries = 1000);

}  // namespace mspddp::server::testing
