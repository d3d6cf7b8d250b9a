// mspddp-server --metrics_listen on the real binary: real PlanTrajectory calls over loopback,
// then a real scrape of its HTTP /metrics endpoint; the counters and histograms move by what the
// calls did, the gauges read the load of calls in flight.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "bench/missions.h"
#include "server/metrics.h"
#include "server/planner_server.h"
#include "tests/support/process_util.h"
#include "tests/support/server_process.h"
#include "tests/support/server_util.h"

namespace mspddp::server {
namespace {

namespace pb = ::mspddp::planner::v1;
using testing::CallOutcome;
using testing::LoopbackChannel;
using testing::Plan;
using testing::Scenario2Request;
using testing::SlowRequest;
using testing::StreamingCall;
using testing_util::ServerProcess;

// The value of the sample named exactly `series` (name and labels as exposed, labels sorted by
// name); nullopt when the scrape has no such line.
std::optional<double> Sample(const std::string& scrape, const std::string& series) {
  for (absl::string_view line : absl::StrSplit(scrape, '\n')) {
    if (line.size() > series.size() && line.substr(0, series.size()) == series &&
        line[series.size()] == ' ') {
      double value = 0;
      if (absl::SimpleAtod(line.substr(series.size() + 1), &value)) return value;
    }
  }
  return std::nullopt;
}

// A counter not incremented yet has no line: 0.
double Count(const std::string& scrape, const std::string& series) {
  return Sample(scrape, series).value_or(0);
}

std::string Scrape(int port) {
  std::optional<std::string> body = testing_util::HttpGet(port, "/metrics");
  EXPECT_TRUE(body) << "scrape of 127.0.0.1:" << port << " failed";
  return body.value_or("");
}

std::optional<ServerProcess> StartWithMetrics(std::string* log) {
  return ServerProcess::Start(MSPDDP_SERVER_BIN,
                              {"--workers=1", "--grace=1", "--metrics_listen=127.0.0.1:0"}, log);
}

TEST(MetricsTest, CountsMoveByTheCallsMade) {
  std::string failed_log;
  std::optional<ServerProcess> server = StartWithMetrics(&failed_log);
  ASSERT_TRUE(server) << failed_log;
  ASSERT_GT(server->metrics_port(), 0) << server->startup();
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));

  const std::string converged_series =
      R"(mspddp_plans_total{algorithm="ALGORITHM_MSPDDP",status="PLAN_STATUS_CONVERGED"})";
  const std::string ok_series = R"(mspddp_plan_rpcs_total{code="OK"})";
  const std::string invalid_series = R"(mspddp_plan_rpcs_total{code="INVALID_ARGUMENT"})";
  const std::string before = Scrape(server->metrics_port());
  ASSERT_NE(before, "");

  const CallOutcome converged = Plan(stub.get(), Scenario2Request());
  ASSERT_TRUE(converged.status.ok()) << converged.status.error_message();
  ASSERT_NE(converged.result(), nullptr);
  ASSERT_EQ(converged.result()->status(), pb::PLAN_STATUS_CONVERGED);
  pb::PlanRequest invalid = Scenario2Request();
  invalid.mutable_goal()->set_heading_deg(-1e7);
  const CallOutcome refused = Plan(stub.get(), invalid);
  ASSERT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  // A call is counted at its OnDone, once its result is delivered, which may follow the client's
  // status by a moment. Bounded: 500 scrapes 20 ms apart.
  std::string after;
  for (int i = 0; i < 500; ++i) {
    after = Scrape(server->metrics_port());
    if (Count(after, ok_series) - Count(before, ok_series) >= 1 &&
        Count(after, invalid_series) - Count(before, invalid_series) >= 1) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(Count(after, converged_series) - Count(before, converged_series), 1) << after;
  EXPECT_EQ(Count(after, ok_series) - Count(before, ok_series), 1) << after;
  EXPECT_EQ(Count(after, invalid_series) - Count(before, invalid_series), 1) << after;
  // Only the converged call reached a worker and the solver, and sent a result.
  for (const char* histogram :
       {"mspddp_solve_seconds_count", "mspddp_queue_seconds_count", "mspddp_solve_iterations_count",
        "mspddp_result_size_bytes_count"}) {
    EXPECT_EQ(Count(after, histogram) - Count(before, histogram), 1) << histogram << "\n" << after;
  }
  EXPECT_EQ(
      Count(after, "mspddp_solve_iterations_sum") - Count(before, "mspddp_solve_iterations_sum"),
      converged.result()->iterations());
  EXPECT_EQ(
      Count(after, "mspddp_result_size_bytes_sum") - Count(before, "mspddp_result_size_bytes_sum"),
      static_cast<double>(converged.events.back().ByteSizeLong()));
  EXPECT_NEAR(Count(after, "mspddp_solve_seconds_sum") - Count(before, "mspddp_solve_seconds_sum"),
              converged.result()->solve_time_ms() / 1000, 1e-6);

  pb::GetServerInfoRequest info_request;
  pb::ServerInfo info;
  grpc::ClientContext context;
  ASSERT_TRUE(stub->GetServerInfo(&context, info_request, &info).ok());
  EXPECT_EQ(Sample(after, "mspddp_build_info{version=\"" + info.version() + "\"}"), 1) << after;
  EXPECT_EQ(Sample(after, "mspddp_workers"), 1) << after;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

// One worker busy with a long call, a second call queued behind it: the gauges read them.
TEST(MetricsTest, GaugesReadTheCallsInFlight) {
  std::string failed_log;
  std::optional<ServerProcess> server = StartWithMetrics(&failed_log);
  ASSERT_TRUE(server) << failed_log;
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  const std::string idle = Scrape(server->metrics_port());
  EXPECT_EQ(Sample(idle, "mspddp_running_calls"), 0) << idle;
  EXPECT_EQ(Sample(idle, "mspddp_busy_workers"), 0) << idle;

  StreamingCall running(stub.get(), SlowRequest());
  ASSERT_TRUE(running.WaitForProgress());
  StreamingCall queued(stub.get(), SlowRequest());
  ASSERT_TRUE(testing::WaitForQueued(stub.get(), 1));
  const std::string busy = Scrape(server->metrics_port());
  EXPECT_EQ(Sample(busy, "mspddp_queued_calls"), 1) << busy;
  EXPECT_EQ(Sample(busy, "mspddp_running_calls"), 2) << busy;
  EXPECT_EQ(Sample(busy, "mspddp_busy_workers"), 1) << busy;
  running.Cancel();
  queued.Cancel();
  EXPECT_EQ(running.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_EQ(queued.Finish().status.error_code(), grpc::StatusCode::CANCELLED);
  // The client's cancel is local at once; the server's calls end within an iteration, and leave
  // the running gauge at their OnDone, just after. Bounded:
  // 500 scrapes 20 ms apart.
  const std::string cancelled = R"(mspddp_plan_rpcs_total{code="CANCELLED"})";
  std::string ended;
  for (int i = 0; i < 500; ++i) {
    ended = Scrape(server->metrics_port());
    if (Count(ended, cancelled) - Count(idle, cancelled) >= 2 &&
        Sample(ended, "mspddp_running_calls") == 0) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(Count(ended, cancelled) - Count(idle, cancelled), 2) << ended;
  EXPECT_EQ(Sample(ended, "mspddp_running_calls"), 0) << ended;
  EXPECT_EQ(Sample(ended, "mspddp_queued_calls"), 0) << ended;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

// The 100-waypoint zigzag (bench/missions.h) as a request, pinned: 18 180 steps, large enough
// for a segment-parallel solve.
pb::PlanRequest ZigzagRequest() {
  const Mission mission = bench::ZigzagMission(100, true, 180);
  auto set = [](const Pose2D& pose, pb::Pose2D* out) {
    out->set_x_m(pose.x_m);
    out->set_y_m(pose.y_m);
    out->set_heading_deg(pose.heading_deg);
  };
  pb::PlanRequest request;
  set(mission.start, request.mutable_start());
  for (const Pose2D& waypoint : mission.waypoints) {
    set(waypoint, request.add_waypoints()->mutable_pose());
  }
  set(mission.goal, request.mutable_goal());
  request.mutable_options()->set_algorithm(pb::ALGORITHM_MSPDDP);
  request.mutable_options()->set_shooting(pb::SHOOTING_PINNED);
  request.mutable_options()->set_steps_per_segment(180);
  request.set_omit_trajectory(true);
  return request;
}

// With two workers and one call, the idle worker runs half of the large solve's iterations; the
// answer is the one-worker server's, bit for bit.
TEST(MetricsTest, AnIdleWorkerHelpsALargeSolveAndTheAnswerIsUnchanged) {
  std::string failed_log;
  std::optional<ServerProcess> one = StartWithMetrics(&failed_log);
  ASSERT_TRUE(one) << failed_log;
  std::optional<ServerProcess> two = ServerProcess::Start(
      MSPDDP_SERVER_BIN, {"--workers=2", "--grace=1", "--metrics_listen=127.0.0.1:0"}, &failed_log);
  ASSERT_TRUE(two) << failed_log;
  const std::string series = "mspddp_segment_parallel_tasks_total";
  EXPECT_EQ(Count(Scrape(two->metrics_port()), series), 0);
  const auto plan = [](const ServerProcess& server) {
    auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server.port()));
    const CallOutcome outcome = Plan(stub.get(), ZigzagRequest());
    EXPECT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    return outcome.result() != nullptr ? *outcome.result() : pb::PlanResult();
  };
  const pb::PlanResult alone = plan(*one);
  ASSERT_EQ(alone.status(), pb::PLAN_STATUS_CONVERGED) << alone.message();
  ASSERT_EQ(alone.segments_size(), 101);
  // An offer the idle worker has not woken for by the end of the caller's half is withdrawn (on a
  // busy machine, every one may be): the same call again until some half was helped. Bounded:
  // 20 calls of about 4 ms each (unsanitized).
  double helped = 0;
  for (int call = 0; call < 20 && helped == 0; ++call) {
    const pb::PlanResult result = plan(*two);
    EXPECT_EQ(result.status(), alone.status());
    EXPECT_EQ(result.iterations(), alone.iterations());
    EXPECT_EQ(result.cost(), alone.cost());
    ASSERT_EQ(result.segments_size(), 101);
    for (int j = 0; j < 101; ++j) {
      EXPECT_EQ(result.segments(j).duration_s(), alone.segments(j).duration_s()) << j;
    }
    helped = Count(Scrape(two->metrics_port()), series);
  }
  EXPECT_GT(helped, 0);
  EXPECT_EQ(Count(Scrape(one->metrics_port()), series), 0);
  EXPECT_EQ(one->Stop(SIGTERM), 0) << one->log();
  EXPECT_EQ(two->Stop(SIGTERM), 0) << two->log();
}

// A metrics port already taken stops the program at start, naming the flag.
TEST(MetricsTest, ATakenMetricsPortIsRefusedNamingTheFlag) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(listen(fd, 1), 0);
  ASSERT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const std::string taken = "127.0.0.1:" + std::to_string(ntohs(addr.sin_port));
  const testing_util::ProcessResult run = testing_util::RunProcess(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1", "--metrics_listen=" + taken}, 60);
  close(fd);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE((run.out + run.err).find("--metrics_listen"), std::string::npos) << run.out << run.err;
}

// The same through the library (PlannerServer, as the client's embedded mode and the tests use
// it): both operations ports open on port 0, malformed addresses are refused naming the flag.
TEST(MetricsTest, ServerConfigOpensTheOperationsPortsOrRefusesNamingTheFlag) {
  ServerConfig config;
  config.workers = 1;
  config.metrics_listen = "127.0.0.1:0";
  config.health_listen = "127.0.0.1:0";
  std::unique_ptr<PlannerServer> server = testing::StartLoopbackServer(config);
  ASSERT_NE(server, nullptr);
  EXPECT_GT(server->metrics_port(), 0);
  EXPECT_GT(server->health_port(), 0);
  EXPECT_NE(server->metrics_port(), server->health_port());
  const std::string scrape = Scrape(server->metrics_port());
  EXPECT_EQ(Sample(scrape, "mspddp_workers"), 1) << scrape;
  server->Shutdown();

  for (const char* bad : {"localhost", "127.0.0.1:65536", ":9090", "127.0.0.1:x", "127.0.0.1:-1",
                          "127.0.0.1:9090/metrics"}) {
    for (const std::string flag : {"metrics_listen", "health_listen"}) {
      ServerConfig refused = config;
      (flag == "metrics_listen" ? refused.metrics_listen : refused.health_listen) = bad;
      refused.listen_address = "127.0.0.1:0";
      const absl::StatusOr<std::unique_ptr<PlannerServer>> started = PlannerServer::Start(refused);
      ASSERT_FALSE(started.ok()) << flag << "=" << bad;
      EXPECT_EQ(started.status().code(), absl::StatusCode::kInvalidArgument) << started.status();
      EXPECT_NE(started.status().message().find("--" + flag), absl::string_view::npos)
          << started.status();
    }
  }
  // A bracketed IPv6 host is well-formed (checked only, not bound: loopback IPv4 tests).
  EXPECT_TRUE(CheckListenAddress("metrics_listen", "[::1]:9090").ok());
}

}  // namespace
}  // namespace mspddp::server
