// Limits that keep one request from taking the machine's memory: the request's size in bytes
// (refused by gRPC before it is parsed) and the steps of all segments together (validation).

#include <gtest/gtest.h>
#include <signal.h>

#include <thread>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "server/validate.h"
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

std::unique_ptr<server::PlannerServer> Server(int max_request_bytes, int max_total_steps) {
  ServerConfig config;
  config.workers = 1;
  config.max_request_bytes = max_request_bytes;
  config.limits.max_total_steps = max_total_steps;
  return server::testing::StartLoopbackServer(config);
}

// The BadRequest field violations of an INVALID_ARGUMENT status.
std::vector<std::string> ViolatedFields(const grpc::Status& status) {
  std::vector<std::string> fields;
  google::rpc::Status details;
  if (!details.ParseFromString(status.error_details())) return fields;
  for (const auto& any : details.details()) {
    google::rpc::BadRequest bad;
    if (!any.UnpackTo(&bad)) continue;
    for (const auto& v : bad.field_violations()) fields.push_back(v.field());
  }
  return fields;
}

TEST(LimitsTest, RequestLargerThanMaxRequestBytesIsRefusedUnread) {
  auto server = Server(/*max_request_bytes=*/4096, /*max_total_steps=*/2000000);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  grpc::ClientContext info_context;
  pb::ServerInfo info;  // clients can size their requests by it
  ASSERT_TRUE(stub->GetServerInfo(&info_context, pb::GetServerInfoRequest(), &info).ok());
  EXPECT_EQ(info.limits().max_request_bytes(), 4096u);
  pb::PlanRequest big = Scenario2Request();
  big.set_request_id(std::string(8000, 'x'));  // over the size limit, whatever else is wrong
  ASSERT_GT(big.ByteSizeLong(), 4096u);
  const CallOutcome refused = Plan(stub.get(), big, std::chrono::seconds(60));
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << refused.status.error_message();
  EXPECT_TRUE(refused.events.empty());
  // Many waypoints make a large request too.
  pb::PlanRequest many = Scenario2Request();
  for (int i = 0; i < 200; ++i) *many.add_waypoints() = many.waypoints(0);
  ASSERT_GT(many.ByteSizeLong(), 4096u);
  EXPECT_EQ(Plan(stub.get(), many, std::chrono::seconds(60)).status.error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  // A request under the limit is served on the same server.
  ASSERT_LT(Scenario2Request().ByteSizeLong(), 4096u);
  const CallOutcome served = Plan(stub.get(), Scenario2Request(), std::chrono::seconds(120));
  ASSERT_TRUE(served.status.ok()) << served.status.error_message();
  ASSERT_NE(served.result(), nullptr);
}

TEST(LimitsTest, TotalStepsOverTheLimitGiveInvalidArgumentNamingStepsPerSegment) {
  auto server = Server(/*max_request_bytes=*/1 << 20, /*max_total_steps=*/9000);
  ASSERT_NE(server, nullptr);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server->port()));
  pb::PlanRequest request = Scenario2Request();            // three segments
  request.mutable_options()->set_steps_per_segment(3001);  // 9003 steps in total
  const CallOutcome refused = Plan(stub.get(), request, std::chrono::seconds(60));
  ASSERT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
      << refused.status.error_message();
  EXPECT_EQ(ViolatedFields(refused.status), std::vector<std::string>{"options.steps_per_segment"});
  EXPECT_NE(refused.status.error_message().find("9003"), std::string::npos)
      << refused.status.error_message();
  EXPECT_TRUE(refused.events.empty());

  request.mutable_options()->set_steps_per_segment(3000);  // exactly the limit
  request.mutable_options()->set_max_iterations(3);
  const CallOutcome served = Plan(stub.get(), request, std::chrono::seconds(120));
  ASSERT_TRUE(served.status.ok()) << served.status.error_message();
  ASSERT_NE(served.result(), nullptr);
}

TEST(LimitsTest, TotalStepsCountTheDefaultStepsAndEveryWaypoint) {
  server::RequestLimits limits;
  limits.max_total_steps = 180 * 4;              // the paper's 180 steps over four segments
  pb::PlanRequest request = Scenario2Request();  // steps unset: 180; three segments
  EXPECT_EQ(server::ValidateRequest(request, limits).field_violations_size(), 0);
  *request.add_waypoints() = request.waypoints(0);  // four segments: at the limit
  EXPECT_EQ(server::ValidateRequest(request, limits).field_violations_size(), 0);
  *request.add_waypoints() = request.waypoints(0);  // five: over
  const google::rpc::BadRequest bad = server::ValidateRequest(request, limits);
  ASSERT_EQ(bad.field_violations_size(), 1);
  EXPECT_EQ(bad.field_violations(0).field(), "options.steps_per_segment");
  // Too many waypoints is reported as such, not as a second, derived violation.
  limits.max_waypoints = 3;
  const google::rpc::BadRequest too_many = server::ValidateRequest(request, limits);
  ASSERT_EQ(too_many.field_violations_size(), 1);
  EXPECT_EQ(too_many.field_violations(0).field(), "waypoints");
}

// Found by fuzz_plan_request (tests/fuzz/regressions): a finite but absurd coordinate (7e221 m)
// gave a PlanResult with non-finite numbers; such poses are now refused, 1e6 m still served.
TEST(LimitsTest, AbsurdCoordinatesAndHeadingsAreRefusedNamingTheField) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_waypoints(0)->mutable_pose()->set_y_m(7.2294757342930368e+221);
  request.mutable_goal()->set_heading_deg(-1e7);
  request.mutable_start()->set_x_m(1e6);  // large but plausible
  const google::rpc::BadRequest bad = server::ValidateRequest(request, server::RequestLimits());
  ASSERT_EQ(bad.field_violations_size(), 2);
  EXPECT_EQ(bad.field_violations(0).field(), "waypoints[0].pose.y_m");
  EXPECT_EQ(bad.field_violations(1).field(), "goal.heading_deg");
}

TEST(LimitsTest, BadLimitsInTheConfigAreRefused) {
  ServerConfig config;
  config.listen_address = "127.0.0.1:0";
  config.limits.max_total_steps = 0;
  absl::StatusOr<std::unique_ptr<server::PlannerServer>> s = server::PlannerServer::Start(config);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("max_total_steps"), std::string::npos) << s.status();
  config.limits.max_total_steps = 1000;
  config.max_request_bytes = 10;
  s = server::PlannerServer::Start(config);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("max_request_bytes"), std::string::npos) << s.status();
}

// A bad drain linger stops the program at start, with a message that names it.
TEST(LimitsTest, ServerProgramRefusesABadDrainLinger) {
  const testing_util::ProcessResult run = testing_util::RunProcess(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1", "--drain-linger=-1"}, 60);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE((run.out + run.err).find("drain_linger_s"), std::string::npos) << run.out << run.err;
}

// The program's flags (dashed names) reach the limits.
TEST(LimitsTest, ServerProgramFlagsSetTheLimits) {
  const int port = testing_util::FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const std::string log = testing_util::UniqueTempPath(".log");
  const int pid = testing_util::SpawnBackground(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:" + std::to_string(port), "--workers=1",
       "--max-request-bytes=2048", "--max-total-steps=1000"},
      log);
  ASSERT_GT(pid, 0);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(port));
  ASSERT_TRUE(WaitReachable(stub.get())) << testing_util::ReadFile(log);
  pb::PlanRequest steps = Scenario2Request();
  steps.mutable_options()->set_steps_per_segment(334);  // 1002 in total
  const CallOutcome too_many_steps = Plan(stub.get(), steps, std::chrono::seconds(60));
  EXPECT_EQ(too_many_steps.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(ViolatedFields(too_many_steps.status),
            std::vector<std::string>{"options.steps_per_segment"});
  pb::PlanRequest big = Scenario2Request();
  big.set_request_id(std::string(4000, 'x'));
  EXPECT_EQ(Plan(stub.get(), big, std::chrono::seconds(60)).status.error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  const CallOutcome served = Plan(stub.get(), Scenario2Request(), std::chrono::seconds(120));
  EXPECT_TRUE(served.status.ok()) << served.status.error_message();
  EXPECT_EQ(testing_util::StopProcess(pid, SIGTERM, 120), 0) << testing_util::ReadFile(log);
  // At the default log level every call has its line, with the plan's status when it has one.
  const std::string lines = testing_util::ReadFile(log);
  EXPECT_NE(lines.find("PlanTrajectory request_id="), std::string::npos);
  EXPECT_NE(lines.find("status=OK plan_status=PLAN_STATUS_CONVERGED"), std::string::npos) << lines;
  EXPECT_NE(lines.find("status=INVALID_ARGUMENT plan_status=-"), std::string::npos) << lines;
}

TEST(LimitsTest, ServerProgramRefusesABadLogLevel) {
  const testing_util::ProcessResult run = testing_util::RunProcess(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1", "--log-level=loud"}, 60);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE((run.out + run.err).find("--log_level"), std::string::npos) << run.out << run.err;
}

// At --log-level=warn a served call leaves no line.
TEST(LimitsTest, ServerProgramAtWarnLogsNoCallLines) {
  const int port = testing_util::FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const std::string log = testing_util::UniqueTempPath(".log");
  const int pid = testing_util::SpawnBackground(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:" + std::to_string(port), "--workers=1",
       "--log-level=warn"},
      log);
  ASSERT_GT(pid, 0);
  auto stub = pb::TrajectoryPlanner::NewStub(LoopbackChannel(port));
  ASSERT_TRUE(WaitReachable(stub.get())) << testing_util::ReadFile(log);
  const CallOutcome served = Plan(stub.get(), Scenario2Request(), std::chrono::seconds(120));
  EXPECT_TRUE(served.status.ok()) << served.status.error_message();
  EXPECT_EQ(testing_util::StopProcess(pid, SIGTERM, 120), 0) << testing_util::ReadFile(log);
  EXPECT_EQ(testing_util::ReadFile(log).find("PlanTrajectory"), std::string::npos)
      << testing_util::ReadFile(log);
}

}  // namespace
}  // namespace mspddp::reliability
