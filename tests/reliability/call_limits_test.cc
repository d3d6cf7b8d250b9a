// What one call may take and leave behind (issue 20): a solve's time (--max_solve_s), a queued
// call's slot once its client left or its deadline passed, a result its client does not read
// (--max_send_s), the log lines a client's values reach, and request bytes that are
// not a PlanRequest. A real server on a loopback port; counts and times bounded, outcomes checked
// (never durations), every wait a bounded poll for the state it needs.

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/impl/codegen/sync_stream.h"
#include "server/log_format.h"
#include "server/memory_budget.h"
#include "spdlog/sinks/base_sink.h"
#include "spdlog/spdlog.h"
#include "tests/reliability/reliability_util.h"
#include "tests/support/process_util.h"
#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

using server::ServerConfig;
using server::testing::CallOutcome;
using server::testing::LoopbackChannel;
using server::testing::Plan;
using server::testing::Scenario2Request;
using server::testing::SlowRequest;
using server::testing::StartLoopbackServer;
using server::testing::StreamingCall;
using server::testing::WaitForQueued;

// A solve far longer than any test: a waypoint out of reach at an unreachable tolerance never
// converges (measured: 13 865 iterations of about 7 ms in 100 s, so some 12 minutes to its 100 000
// iterations), and each iteration is short, so a cancel ends it at once. No trajectory.
pb::PlanRequest LongRequest() {
  pb::PlanRequest request = FarWaypointRequest(/*steps_per_segment=*/50000);
  request.mutable_options()->set_tolerance(1e-300);
  request.set_omit_trajectory(true);
  return request;
}

// A solve that cannot end within a millisecond: 13 x 40 000 steps, whose first rollout alone
// takes longer. Against --max_solve_s=0.001 it always runs out of time; every 1000th trajectory
// point is returned.
constexpr double kTinyMaxSolve_s = 0.001;
pb::PlanRequest LongerThanAMillisecondRequest() {
  pb::PlanRequest request = SlowRequest(/*max_iterations=*/100000, /*steps_per_segment=*/1000);
  request.mutable_options()->set_steps_per_segment(40000);
  request.set_trajectory_stride(1000);
  return request;
}

// A result of 13 x 40 000 trajectory points (about 26 MB serialised), past every HTTP/2 window:
// its write stalls while its client does not read. Two iterations: the solve itself is short.
// Not scaled for sanitizers: the size is the point.
pb::PlanRequest LargeResultRequest(uint32_t max_iterations = 2) {
  pb::PlanRequest request = SlowRequest(max_iterations, 1000);
  request.mutable_options()->set_steps_per_segment(40000);
  request.set_progress_every(1000000);
  return request;
}

// The log lines of the in-process server, kept for the test to read.
class CapturingSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::string text() {
    std::lock_guard lock(mutex_);
    return text_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t line;
    formatter_->format(msg, line);
    text_.append(line.data(), line.size());
  }
  void flush_() override {}

 private:
  std::string text_;
};

// Adds a capturing sink to spdlog's default logger for the test's life.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<CapturingSink>()) {
    spdlog::default_logger()->sinks().push_back(sink_);
  }
  ~LogCapture() {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
  }
  std::string text() { return sink_->text(); }
  // Polls (at most 1000 times, 20 ms apart) until a line contains `needle`; that line, or "".
  std::string WaitForLine(const std::string& needle) {
    for (int i = 0; i < 1000; ++i) {
      const std::string all = text();
      const size_t at = all.find(needle);
      if (at != std::string::npos) {
        const size_t begin = all.rfind('\n', at);
        const size_t end = all.find('\n', at);
        return all.substr(begin == std::string::npos ? 0 : begin + 1,
                          end == std::string::npos
                              ? std::string::npos
                              : end - (begin == std::string::npos ? 0 : begin + 1));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return "";
  }

 private:
  std::shared_ptr<CapturingSink> sink_;
};

// PlanTrajectory with `bytes` as its request, whatever they are; the call's status.
grpc::Status RawPlan(const std::shared_ptr<grpc::Channel>& channel, const std::string& bytes) {
  const grpc::internal::RpcMethod method("/mspddp.planner.v1.TrajectoryPlanner/PlanTrajectory",
                                         grpc::internal::RpcMethod::SERVER_STREAMING);
  grpc::Slice slice(bytes.data(), bytes.size());
  const grpc::ByteBuffer request(&slice, 1);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  std::unique_ptr<grpc::ClientReader<grpc::ByteBuffer>> reader(
      grpc::internal::ClientReaderFactory<grpc::ByteBuffer>::Create(channel.get(), method, &context,
                                                                    request));
  for (grpc::ByteBuffer event; reader->Read(&event);) {
  }
  return reader->Finish();
}

// Row "two requests with tolerance 0 and no deadline held both workers for hours": the server's
// time limit ends the solve with the plan so far, its status saying so (before: the solve ran on,
// here to its convergence, with no limit at all).
TEST(CallLimitsTest, ASolvePastMaxSolveSecondsEndsWithThePlanSoFarAndTimeLimit) {
  ServerConfig config;
  config.workers = 1;
  config.limits.max_solve_s = kTinyMaxSolve_s;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const std::optional<pb::ServerInfo> info = FetchInfo(stub.get());
  ASSERT_TRUE(info);
  EXPECT_EQ(info->limits().max_solve_s(), kTinyMaxSolve_s);

  const pb::PlanRequest request = LongerThanAMillisecondRequest();
  // The client's deadline is far past the limit: only the server's limit can end it in time.
  const CallOutcome outcome = Plan(stub.get(), request, std::chrono::seconds(120));
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  const pb::PlanResult& result = *outcome.result();
  EXPECT_EQ(result.status(), pb::PLAN_STATUS_TIME_LIMIT) << result.message();
  EXPECT_NE(result.message().find("--max_solve_s"), std::string::npos) << result.message();
  // The plan reached: every segment and its trajectory.
  EXPECT_EQ(result.segments_size(), request.waypoints_size() + 1);
  EXPECT_GT(result.trajectory_size(), 0);
  EXPECT_EQ(result.waypoint_results_size(), request.waypoints_size() + 1);
  EXPECT_TRUE(WaitIdle(stub.get()));
}

// The program's flag reaches the limit, is refused out of range naming it, and the client exits 9
// (its own code) on a plan out of time.
TEST(CallLimitsTest, ServerFlagSetsTheLimitAndTheClientExitsNineOnATimeLimit) {
  const testing_util::ProcessResult refused = testing_util::RunProcess(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1", "--max_solve_s=0"}, 60);
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE((refused.out + refused.err).find("max_solve_s"), std::string::npos)
      << refused.out << refused.err;

  ServerConfig config;
  config.workers = 1;
  config.limits.max_solve_s = kTinyMaxSolve_s;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  pb::PlanRequest request = LongerThanAMillisecondRequest();
  request.set_omit_trajectory(true);
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(request, &json).ok());
  const std::string mission = testing_util::UniqueTempPath(".json");
  std::ofstream(mission) << json;
  const testing_util::ProcessResult run =
      testing_util::RunProcess({MSPDDP_CLIENT_BIN, "plan", "--mission", mission, "--server",
                                "127.0.0.1:" + std::to_string(server->port())},
                               240);
  EXPECT_EQ(run.exit_code, 9) << run.out << run.err;
  EXPECT_NE(run.err.find("time limit"), std::string::npos) << run.err;
}

// Row "calls whose deadline passed in the queue keep their slots": a queued call whose deadline
// passes, or whose client cancels, leaves the queue at once, and a fresh call takes its slot.
// max_iterations bounds the whole plan: a mission that retries (its far waypoint is missed, and
// the first solve does not converge within the limit) reports exactly that many iterations, and
// its progress never counts past them. Before, every retry and hard-target round had the whole
// limit (the attacker's 100 000 came back as 200 000).
TEST(CallLimitsTest, MaxIterationsBoundsThePlanRetriesAndRoundsIncluded) {
  ServerConfig config;
  config.workers = 1;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  for (const pb::Shooting shooting : {pb::SHOOTING_PINNED, pb::SHOOTING_CONTINUOUS}) {
    // A limit below what the first solve needs (it converges in more, pinned, or never), at a
    // fixed 50 steps (not scaled down for the sanitizers: fewer steps converge sooner).
    pb::PlanRequest request = FarWaypointRequest(/*steps_per_segment=*/50, /*max_iterations=*/4);
    request.mutable_options()->set_steps_per_segment(50);
    request.mutable_options()->set_tolerance(1e-300);
    request.mutable_options()->set_shooting(shooting);
    request.set_omit_trajectory(true);
    SCOPED_TRACE(pb::Shooting_Name(shooting));
    const CallOutcome outcome = Plan(stub.get(), request, std::chrono::seconds(60));
    ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    ASSERT_NE(outcome.result(), nullptr);
    const pb::PlanResult& result = *outcome.result();
    EXPECT_EQ(result.iterations(), 4u);
    EXPECT_EQ(result.status(), pb::PLAN_STATUS_MAX_ITERATIONS) << result.message();
    EXPECT_EQ(result.message().rfind("iteration limit 4 reached", 0), 0u) << result.message();
    int progress = 0;
    for (const pb::PlanEvent& event : outcome.events) {
      if (!event.has_progress()) continue;
      ++progress;
      EXPECT_LE(event.progress().iteration(), 4u);
    }
    EXPECT_GT(progress, 0);
  }
}

TEST(CallLimitsTest, QueuedCallsPastTheirDeadlineOrCancelledFreeTheirSlotAtOnce) {
  ServerConfig config;
  config.workers = 1;
  config.max_queue = 1;
  config.limits.max_solve_s = 3600;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));

  // The only worker is held until the test cancels its call.
  StreamingCall held(stub.get(), LongRequest(), std::chrono::seconds(600));
  ASSERT_TRUE(held.WaitForProgress());
  {
    StreamingCall expiring(stub.get(), Scenario2Request(), std::chrono::milliseconds(1000));
    // Queued, or (on a slow machine) already past its deadline on arrival: either way it ends so.
    EXPECT_EQ(expiring.Finish().status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  }
  // The worker is still busy: only leaving the queue frees the slot.
  EXPECT_TRUE(WaitForQueued(stub.get(), 0)) << "the expired call kept its queue slot";
  StreamingCall fresh(stub.get(), Scenario2Request(), std::chrono::seconds(600));
  ASSERT_TRUE(WaitForQueued(stub.get(), 1)) << "the fresh call was not queued";
  fresh.Cancel();
  EXPECT_EQ(fresh.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(WaitForQueued(stub.get(), 0)) << "the cancelled call kept its queue slot";
  // And the slot is usable again.
  StreamingCall again(stub.get(), Scenario2Request(), std::chrono::seconds(600));
  ASSERT_TRUE(WaitForQueued(stub.get(), 1));
  held.Cancel();
  EXPECT_EQ(held.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  const CallOutcome served = again.Finish();
  EXPECT_TRUE(served.status.ok()) << served.status.error_message();
}

// Row "request_id with a newline and a forged log line; with ESC/NUL; of 1 MB": escaped, and cut.
TEST(CallLimitsTest, ClientValuesInTheLogAreEscapedAndCut) {
  LogCapture log;
  ServerConfig config;
  config.workers = 1;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));

  pb::PlanRequest forged = Scenario2Request();
  const std::string forged_id =
      std::string("id\nPlanTrajectory request_id=forged status=OK\x1b[2J") + '\0' + "end\\";
  forged.set_request_id(forged_id);
  const CallOutcome served = Plan(stub.get(), forged);
  EXPECT_TRUE(served.status.ok()) << served.status.error_message();
  pb::PlanRequest long_id = Scenario2Request();
  long_id.set_request_id(std::string(100000, 'x'));
  EXPECT_EQ(Plan(stub.get(), long_id).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  ASSERT_NE(log.WaitForLine("xxxx"), "");
  server->Shutdown();

  const std::string text = log.text();
  EXPECT_EQ(text.find("\nPlanTrajectory request_id=forged"), std::string::npos) << text;
  EXPECT_NE(
      text.find("request_id=id\\nPlanTrajectory request_id=forged status=OK\\x1b[2J\\x00end\\\\ "),
      std::string::npos)
      << text;
  EXPECT_EQ(text.find('\x1b'), std::string::npos);
  EXPECT_EQ(text.find('\0'), std::string::npos);
  EXPECT_NE(text.find(std::string(256, 'x') + "...[cut 99744 bytes]"), std::string::npos);
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_LT(line.size(), 2000u) << line.substr(0, 300);
  }
}

// The escaping itself: UTF-8 text kept, every control and stray byte escaped, the cut marked.
TEST(CallLimitsTest, LogEscapingKeepsUtf8AndEscapesEveryControlByte) {
  using server::CutForLog;
  using server::EscapeForTextLog;
  EXPECT_EQ(EscapeForTextLog("a\nb\r\t\x1b[1m\x7f\\"), "a\\nb\\r\\t\\x1b[1m\\x7f\\\\");
  EXPECT_EQ(EscapeForTextLog(std::string("nul\0", 4)), "nul\\x00");
  EXPECT_EQ(EscapeForTextLog("h\xc3\xa9llo \xe2\x9c\x93"), "h\xc3\xa9llo \xe2\x9c\x93");
  EXPECT_EQ(EscapeForTextLog("\xc2\x9b"), "\\xc2\\x9b");           // U+009B, a C1 control (CSI)
  EXPECT_EQ(EscapeForTextLog("\xff\xe2\x9c"), "\\xff\\xe2\\x9c");  // not UTF-8, truncated
  EXPECT_EQ(EscapeForTextLog(std::string(300, 'a')), std::string(256, 'a') + "...[cut 44 bytes]");
  EXPECT_EQ(CutForLog(std::string(300, 'a')), std::string(256, 'a') + "...[cut 44 bytes]");
  EXPECT_EQ(CutForLog("short\n"), "short\n");
}

// Row "bytes that are not a PlanRequest": INVALID_ARGUMENT with a message, logged as a refused
// call; bad UTF-8 in a string field is refused naming the field, not logged by protobuf.
TEST(CallLimitsTest, BytesThatAreNotAPlanRequestAreRefusedAsInvalidArgumentAndLogged) {
  LogCapture log;
  ServerConfig config;
  config.workers = 1;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  const auto channel = LoopbackChannel(server->port());

  const grpc::Status garbage = RawPlan(channel, "\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff");
  EXPECT_EQ(garbage.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << garbage.error_message();
  EXPECT_NE(garbage.error_message().find("not a PlanRequest"), std::string::npos)
      << garbage.error_message();
  const std::string line = log.WaitForLine("not a PlanRequest");
  EXPECT_NE(line.find("PlanTrajectory request_id="), std::string::npos) << line;
  EXPECT_NE(line.find("status=INVALID_ARGUMENT"), std::string::npos) << line;

  // request_id (field 1... whatever its number: serialised by the real message) not UTF-8.
  pb::PlanRequest request = Scenario2Request();
  request.set_request_id("marker");
  std::string bytes = request.SerializeAsString();
  const size_t at = bytes.find("marker");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 6, "mark\xff\xfe");
  const grpc::Status utf8 = RawPlan(channel, bytes);
  EXPECT_EQ(utf8.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << utf8.error_message();
  EXPECT_NE(utf8.error_message().find("PlanRequest.request_id is not valid UTF-8"),
            std::string::npos)
      << utf8.error_message();
  EXPECT_NE(log.WaitForLine("PlanRequest.request_id is not valid UTF-8"), "");

  // A good request on the same channel is still served.
  auto stub = pb::TrajectoryPlanner::NewStub(channel);
  EXPECT_TRUE(Plan(stub.get(), Scenario2Request()).status.ok());
}

// Row "results larger than the client's receive limit ... log a failed send as a failed call":
// the client leaves while its result is being sent; the call's line says CANCELLED, not OK.
TEST(CallLimitsTest, AResultItsClientLeftBeforeReadingIsLoggedAsAFailedCall) {
  LogCapture log;
  ServerConfig config;
  config.workers = 1;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));

  pb::PlanRequest request = LargeResultRequest();
  request.set_request_id("left-before-reading");
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(600));
  std::unique_ptr<grpc::ClientReader<pb::PlanEvent>> unread =
      stub->PlanTrajectory(&context, request);  // never read
  ASSERT_TRUE(WaitRunning(stub.get(), 1));
  // The worker has handed the result to gRPC, whose write waits for a reader.
  ASSERT_TRUE(WaitIdle(stub.get(), /*tries=*/9000));
  context.TryCancel();
  EXPECT_EQ(unread->Finish().error_code(), grpc::StatusCode::CANCELLED);
  const std::string line = log.WaitForLine("request_id=left-before-reading");
  EXPECT_NE(line.find("status=CANCELLED"), std::string::npos) << line;
  EXPECT_EQ(line.find("status=OK"), std::string::npos) << line;
  EXPECT_NE(line.find("not delivered"), std::string::npos) << line;
}

// Row "10 clients ask for a max-size plan and never read it": an unread result holds its share
// of the memory budget until max_send_s after it was handed to gRPC, then its call is cancelled
// and the share given back: a call the budget refused beside it is then admitted.
TEST(CallLimitsTest, AnUnreadResultIsDroppedAfterMaxSendSecondsAndGivesItsMemoryBack) {
  const pb::PlanRequest large = LargeResultRequest();
  const int64_t segments = large.waypoints_size() + 1;
  const int64_t steps = segments * large.options().steps_per_segment();
  const int64_t estimate_mib = server::EstimatePlanBytes(steps, steps + segments + 1) >> 20;
  ServerConfig config;
  config.workers = 1;
  config.max_send_s = 1;
  config.memory_budget_mb = estimate_mib * 3 / 2;  // one such call fits, two do not
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));

  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(600));
  std::unique_ptr<grpc::ClientReader<pb::PlanEvent>> unread =
      stub->PlanTrajectory(&context, large);  // not read until the end
  ASSERT_TRUE(WaitRunning(stub.get(), 1));
  ASSERT_TRUE(WaitIdle(stub.get(), /*tries=*/9000));

  // Refused while the unread result holds its share; admitted once it is dropped. Bounded: 300
  // tries 100 ms apart, far past max_send_s. Without its trajectory: its estimate is the solver's
  // share alone (2/3 of the unread call's, so the two do not fit), and its small result reaches
  // this client well within max_send_s even in a sanitized build under load (a 24 MB one did not:
  // the server dropped it as unread, CANCELLED).
  pb::PlanRequest next = LargeResultRequest(/*max_iterations=*/1);
  next.set_omit_trajectory(true);
  ASSERT_GT(server::EstimatePlanBytes(steps, 0) + (estimate_mib << 20),
            config.memory_budget_mb << 20);
  bool admitted = false;
  for (int i = 0; i < 300 && !admitted; ++i) {
    const CallOutcome outcome = Plan(stub.get(), next, std::chrono::seconds(120));
    admitted = outcome.status.ok();
    if (!admitted) {
      ASSERT_EQ(outcome.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
          << outcome.status.error_message();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  EXPECT_TRUE(admitted) << "the unread result kept its share of the memory budget";
  // Its client reads at last: the call was cancelled, the result dropped.
  for (pb::PlanEvent event; unread->Read(&event);) {
  }
  EXPECT_EQ(unread->Finish().error_code(), grpc::StatusCode::CANCELLED);
}

// Row "Results larger than the client's default receive limit: say so in ServerInfo and the
// docs, and log a failed send as a failed call". ServerInfo's bounds hold for real results (a
// geographic 3D plan, whose points carry the most fields), a client at gRPC's default limit gets
// a plan of trajectory_points_within_default_receive_limit points, and one of three times as many
// ends RESOURCE_EXHAUSTED in that client. The client refuses it once it has it whole, after the
// server's side ended OK: the server cannot tell, so its log line marks every result past 4 MiB.
TEST(CallLimitsTest, ServerInfoSaysHowLargeAResultCanBeAndADefaultClientGetsThatMany) {
  LogCapture log;
  ServerConfig config;
  config.workers = 1;
  const auto server = StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const std::string address = "127.0.0.1:" + std::to_string(server->port());
  auto default_stub = pb::TrajectoryPlanner::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));  // 4 MiB receive limit
  const std::optional<pb::ServerInfo> info = FetchInfo(stub.get());
  ASSERT_TRUE(info);
  const pb::ServerLimits& limits = info->limits();
  EXPECT_EQ(limits.max_send_s(), config.max_send_s);
  ASSERT_GT(limits.max_trajectory_point_bytes(), 0u);
  const uint32_t points = limits.trajectory_points_within_default_receive_limit();
  ASSERT_GT(points, 10000u);
  std::cout << "point <= " << limits.max_trajectory_point_bytes()
            << " B, result <= " << limits.max_result_bytes() << " B, " << points
            << " points within 4 MiB\n";
  // At the default limits the largest result is far past the default receive limit.
  EXPECT_GT(limits.max_result_bytes(), 16u << 20);

  // 3 segments x steps: 3 x steps + 1 points. Climbs and descents: z and climb rates are set.
  const auto geographic_3d = [](uint32_t steps, const std::string& id) {
    pb::PlanRequest request =
        server::testing::ToGeographicRequest(Scenario2Request(), {0, 5, 10, 0});
    request.mutable_options()->set_steps_per_segment(steps);
    request.mutable_options()->set_max_iterations(3);  // the size is the point
    request.set_progress_every(1000000);
    request.set_request_id(id);
    return request;
  };
  const uint32_t fitting_steps = (points - 1) / 3;
  const CallOutcome fits =
      Plan(default_stub.get(), geographic_3d(fitting_steps, std::string(128, 'f')));
  ASSERT_TRUE(fits.status.ok()) << fits.status.error_message();
  ASSERT_NE(fits.result(), nullptr);
  EXPECT_EQ(fits.result()->trajectory_size(), static_cast<int>(3 * fitting_steps + 1));
  for (const pb::TrajectoryPoint& point : fits.result()->trajectory()) {
    ASSERT_LE(point.ByteSizeLong() + 2, limits.max_trajectory_point_bytes());
  }
  EXPECT_NE(fits.result()->trajectory(1).climb_rate_m_s(), 0);  // a 3D plan's widest points
  EXPECT_NE(fits.result()->trajectory(1).latitude_deg(), 0);
  EXPECT_LE(fits.events.back().ByteSizeLong(), limits.max_result_bytes());

  const CallOutcome refused = Plan(default_stub.get(), geographic_3d(points, "past-the-limit"));
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << refused.status.error_message();
  const std::string line = log.WaitForLine("request_id=past-the-limit");
  EXPECT_NE(line.find("over_default_receive_limit=true"), std::string::npos) << line;
  const std::string fitting_line = log.WaitForLine("request_id=" + std::string(128, 'f'));
  ASSERT_FALSE(fitting_line.empty());
  EXPECT_EQ(fitting_line.find("over_default_receive_limit"), std::string::npos) << fitting_line;
  // A client that raised its limit gets it.
  const CallOutcome raised = Plan(stub.get(), geographic_3d(points, "raised"));
  ASSERT_TRUE(raised.status.ok()) << raised.status.error_message();
  EXPECT_GT(raised.events.back().ByteSizeLong(), 4u << 20);
  EXPECT_LE(raised.events.back().ByteSizeLong(), limits.max_result_bytes());
}

}  // namespace
}  // namespace mspddp::reliability
