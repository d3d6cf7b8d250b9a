// What only the mspddp-server program does, on the real binary over loopback: --help, --version,
// the refusal of malformed operations flags, its JSON log lines, and its health during a drain (on
// the main port and on --health_listen's plaintext port).

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "server/validate.h"
#include "tests/support/process_util.h"
#include "tests/support/server_process.h"
#include "tests/support/server_util.h"

namespace mspddp::server {
namespace {

namespace health = ::grpc::health::v1;
using nlohmann::json;
namespace pb = ::mspddp::planner::v1;
using testing::CallOutcome;
using testing::LoopbackChannel;
using testing::Plan;
using testing::Scenario2Request;
using testing::StreamingCall;
using testing_util::ServerProcess;

TEST(OpsTest, HelpPrintsTheFlagsAndExitsZero) {
  const testing_util::ProcessResult run =
      testing_util::RunProcess({MSPDDP_SERVER_BIN, "--help"}, 60);
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  for (const char* flag : {"--listen", "--workers", "--tls_client_ca", "--drain_linger",
                           "--metrics_listen", "--health_listen", "--log_format", "--log_level"}) {
    EXPECT_NE(run.out.find(flag), std::string::npos) << flag << " missing from:\n" << run.out;
  }
  EXPECT_EQ(run.out.find("No flags matched"), std::string::npos) << run.out;
}

// --version prints the project's version (not Abseil's "Debug build" line) and exits 0, wherever
// it comes among the flags; --help lists it.
TEST(OpsTest, VersionPrintsTheProjectVersionAndExitsZero) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{MSPDDP_SERVER_BIN, "--version"},
        {MSPDDP_SERVER_BIN, "--workers=1", "--version"}}) {
    const testing_util::ProcessResult run = testing_util::RunProcess(args, 60);
    EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
    EXPECT_EQ(run.out, std::string("mspddp-server ") + MSPDDP_VERSION + "\n") << run.out << run.err;
    EXPECT_EQ(run.err, "");
  }
  const testing_util::ProcessResult help =
      testing_util::RunProcess({MSPDDP_SERVER_BIN, "--help"}, 60);
  EXPECT_NE(help.out.find("--version"), std::string::npos) << help.out;
}

// Each malformed value stops the program at start with a message naming its flag.
TEST(OpsTest, MalformedOperationsFlagsAreRefusedNamingTheFlag) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--metrics_listen=localhost", "--metrics_listen"},
      {"--metrics_listen=127.0.0.1:70000", "--metrics_listen"},
      {"--health_listen=127.0.0.1:", "--health_listen"},
      {"--health-listen=:8080", "--health_listen"},
      {"--log_format=xml", "--log_format"},
  };
  for (const auto& [arg, flag] : cases) {
    const testing_util::ProcessResult run = testing_util::RunProcess(
        {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1", arg}, 60);
    EXPECT_NE(run.exit_code, 0) << arg;
    EXPECT_NE((run.out + run.err).find(flag), std::string::npos)
        << arg << ": " << run.out << run.err;
  }
}

// The line of the call with this request_id; null if none.
const json* CallLine(const std::vector<json>& lines, const std::string& request_id) {
  for (const json& line : lines) {
    if (line.value("msg", "") == "PlanTrajectory" && line.value("request_id", "") == request_id) {
      return &line;
    }
  }
  return nullptr;
}

// Every line is a JSON object (startup, calls, signal, shutdown); the call lines say what the
// client was told: the gRPC code, the plan status and iterations of its result, the sizes.
TEST(OpsTest, JsonLogLinesSayWhatTheClientWasTold) {
  std::string failed_log;
  std::optional<ServerProcess> server = ServerProcess::Start(
      MSPDDP_SERVER_BIN, {"--workers=1", "--max_waypoints=40", "--max_queue=3"}, &failed_log);
  ASSERT_TRUE(server) << failed_log;
  const json& startup = server->startup();
  EXPECT_EQ(startup.value("level", ""), "info");
  EXPECT_EQ(startup.value("tls", true), false);
  EXPECT_EQ(startup.value("mutual_tls", true), false);
  EXPECT_EQ(startup.value("workers", 0), 1);
  EXPECT_EQ(startup.value("max_queue", 0), 3);
  EXPECT_EQ(startup.value("max_waypoints", 0), 40);
  EXPECT_GT(startup.value("max_total_steps", 0), 0);

  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  pb::PlanRequest converged = Scenario2Request();
  converged.set_request_id("ops-converged");
  // The case: two iterations, PLAN_STATUS_MAX_ITERATIONS, once logged as 4 and "OK".
  pb::PlanRequest capped = Scenario2Request();
  capped.set_request_id("ops-capped");
  capped.mutable_options()->set_max_iterations(2);
  pb::PlanRequest invalid = Scenario2Request();
  invalid.set_request_id("ops-invalid");
  invalid.mutable_goal()->set_heading_deg(-1e7);
  const CallOutcome converged_out = Plan(stub.get(), converged);
  const CallOutcome capped_out = Plan(stub.get(), capped);
  const CallOutcome invalid_out = Plan(stub.get(), invalid);
  ASSERT_TRUE(converged_out.status.ok()) << converged_out.status.error_message();
  ASSERT_TRUE(capped_out.status.ok()) << capped_out.status.error_message();
  ASSERT_NE(converged_out.result(), nullptr);
  ASSERT_NE(capped_out.result(), nullptr);
  ASSERT_EQ(capped_out.result()->status(), pb::PLAN_STATUS_MAX_ITERATIONS);
  EXPECT_EQ(invalid_out.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(server->Stop(SIGTERM), 0);

  const std::string log = server->log();
  std::string bad;
  const std::optional<std::vector<json>> lines = testing_util::JsonLines(log, &bad);
  ASSERT_TRUE(lines) << "not JSON: " << bad << "\n" << log;
  for (const json& line : *lines) {
    EXPECT_TRUE(line.contains("time") && line.contains("level") && line.contains("msg")) << line;
  }
  for (const auto& [request, outcome] :
       {std::pair{&converged, &converged_out}, std::pair{&capped, &capped_out}}) {
    const json* line = CallLine(*lines, request->request_id());
    ASSERT_NE(line, nullptr) << request->request_id() << "\n" << log;
    const pb::PlanResult& result = *outcome->result();
    EXPECT_EQ(line->value("code", ""), "OK") << *line;
    EXPECT_EQ(line->value("plan_status", ""), pb::PlanStatus_Name(result.status())) << *line;
    EXPECT_EQ(line->value("iterations", -1), static_cast<int>(result.iterations())) << *line;
    EXPECT_EQ(line->value("request_bytes", size_t{0}), request->ByteSizeLong()) << *line;
    EXPECT_EQ(line->value("result_bytes", size_t{0}), outcome->events.back().ByteSizeLong())
        << *line;
    EXPECT_NE(line->value("peer", ""), "") << *line;
    EXPECT_TRUE(line->contains("queue_ms") && (*line)["queue_ms"].is_number()) << *line;
    EXPECT_TRUE(line->contains("solve_ms") && (*line)["solve_ms"].is_number()) << *line;
  }
  // max_iterations bounds each attempt of the solver's multi-start (core/multi_start.h); the
  // result counts every attempt's iterations, and the log line says the same number.
  EXPECT_GE(capped_out.result()->iterations(), 2u);
  const json* refused = CallLine(*lines, "ops-invalid");
  ASSERT_NE(refused, nullptr) << log;
  EXPECT_EQ(refused->value("code", ""), "INVALID_ARGUMENT") << *refused;
  EXPECT_EQ(refused->value("plan_status", ""), "-") << *refused;
  EXPECT_NE(refused->value("message", "").find("goal.heading_deg"), std::string::npos) << *refused;
  bool signal_line = false, shut_down_line = false;
  for (const json& line : *lines) {
    signal_line |= line.value("msg", "").find("received signal") != std::string::npos;
    shut_down_line |= line.value("msg", "") == "shut down";
  }
  EXPECT_TRUE(signal_line) << log;
  EXPECT_TRUE(shut_down_line) << log;
}

// Check on a fresh channel each time, as a probe (kubelet) does; nullopt when the call fails.
std::optional<health::HealthCheckResponse::ServingStatus> Probe(int port) {
  auto stub = health::Health::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  health::HealthCheckRequest request;
  health::HealthCheckResponse response;
  if (!stub->Check(&context, request, &response).ok()) return std::nullopt;
  return response.status();
}

// SIGTERM with a call in flight: probes read NOT_SERVING (not a refused connection) on the main
// port and on the health port while the drain lingers; the call then ends and the server exits 0.
TEST(OpsTest, DrainReadsNotServingBeforeThePortCloses) {
  std::string failed_log;
  std::optional<ServerProcess> server = ServerProcess::Start(
      MSPDDP_SERVER_BIN,
      {"--workers=1", "--grace=3", "--drain_linger=3", "--health_listen=127.0.0.1:0"}, &failed_log);
  ASSERT_TRUE(server) << failed_log;
  ASSERT_GT(server->health_port(), 0);
  EXPECT_EQ(Probe(server->port()), health::HealthCheckResponse::SERVING);
  EXPECT_EQ(Probe(server->health_port()), health::HealthCheckResponse::SERVING);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  // A waypoint 1e6 m away, out of reach within the duration bounds: it never converges, so with
  // the iteration limit at its largest the call lasts until the grace cancels it (400 iterations,
  // the default limit, took about the 3 s grace itself and sometimes ended first).
  pb::PlanRequest far = Scenario2Request();
  pb::Pose2D* far_pose = far.mutable_waypoints(1)->mutable_pose();
  far_pose->set_x_m(1e6);
  far_pose->set_y_m(1e6);
  far.mutable_options()->set_steps_per_segment(testing::ScaledSteps(90000));
  far.mutable_options()->set_max_iterations(RequestLimits{}.max_iterations);
  far.set_progress_every(1);
  StreamingCall slow(stub.get(), far);
  ASSERT_TRUE(slow.WaitForProgress());

  ASSERT_TRUE(server->Signal(SIGTERM));
  // Until the signal is handled the probes read SERVING; then NOT_SERVING, never a failure.
  bool not_serving = false;
  for (int i = 0; i < 500 && !not_serving; ++i) {
    const auto status = Probe(server->port());
    ASSERT_TRUE(status) << "main port refused a probe during the drain\n" << server->log();
    not_serving = *status == health::HealthCheckResponse::NOT_SERVING;
    if (!not_serving) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(not_serving) << server->log();
  EXPECT_EQ(Probe(server->health_port()), health::HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(Probe(server->port()), health::HealthCheckResponse::NOT_SERVING);
  const CallOutcome outcome = slow.Finish();
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::CANCELLED)
      << outcome.status.error_message();
  EXPECT_EQ(server->Wait(60), 0) << server->log();
}

}  // namespace
}  // namespace mspddp::server
