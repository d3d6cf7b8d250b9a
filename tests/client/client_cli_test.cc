// Runs the built mspddp-client against the embedded service, an in-test PlannerServer on a loopback
// port and a spawned mspddp-server binary; checks exit codes, messages and the files it writes.
#include <signal.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "mspddp/planner/v1/planner.pb.h"
#include "server/planner_server.h"
#include "tests/support/process_util.h"

namespace mspddp {
namespace {

using planner::v1::PlanEvent;
using planner::v1::PlanResult;
using planner::v1::ServerInfo;
using testing_util::Lines;
using testing_util::ProcessResult;
using testing_util::ReadFile;
using testing_util::RunProcess;
using testing_util::UniqueTempPath;

constexpr char kInstanceId[] = "client-test-instance";
// The reference optimum for scenario 2 (shared/paper/REPRODUCTION.md).
constexpr double kReferenceDurations_s[] = {15.5032, 16.6342, 16.6590};
constexpr double kDurationTolerance_s = 0.02;

std::string Mission(const std::string& name) {
  return std::string(MSPDDP_SOURCE_DIR) + "/examples/missions/" + name;
}
std::string TestData(const std::string& name) {
  return std::string(MSPDDP_SOURCE_DIR) + "/tests/client/data/" + name;
}

ProcessResult Client(std::vector<std::string> args) {
  args.insert(args.begin(), MSPDDP_CLIENT_BIN);
  return RunProcess(args);
}

template <typename Message>
Message ParseJson(const std::string& json) {
  Message message;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &message);
  EXPECT_TRUE(status.ok()) << status.ToString() << "\n" << json;
  return message;
}

std::string Describe(const ProcessResult& r) {
  return absl::StrCat("exit ", r.exit_code, "\nstdout:\n", r.out.substr(0, 4000), "\nstderr:\n",
                      r.err);
}

class ClientCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server::ServerConfig config;
    config.listen_address = "127.0.0.1:0";
    config.workers = 2;
    config.instance_id = kInstanceId;
    auto started = server::PlannerServer::Start(config);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = started->release();
  }
  static void TearDownTestSuite() {
    server_->Shutdown();
    delete server_;
    server_ = nullptr;
  }
  static std::string Target() { return absl::StrCat("127.0.0.1:", server_->port()); }

  static server::PlannerServer* server_;
};
server::PlannerServer* ClientCliTest::server_ = nullptr;

TEST_F(ClientCliTest, EmbeddedScenario2WritesConvergedResultWithProtoFieldNames) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--output", out,
              "--progress", "none"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const std::string json = ReadFile(out);
  EXPECT_NE(json.find("\"duration_s\""), std::string::npos);
  EXPECT_NE(json.find("\"end_defect\""), std::string::npos);
  EXPECT_EQ(json.find("\"durationS\""), std::string::npos) << "JSON names must be the proto's";
  const PlanResult result = ParseJson<PlanResult>(json);
  EXPECT_EQ(result.status(), planner::v1::PLAN_STATUS_CONVERGED);
  ASSERT_EQ(result.segments_size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(result.segments(i).duration_s(), kReferenceDurations_s[i], kDurationTolerance_s);
  }
  EXPECT_GT(result.trajectory_size(), 3 * 180);
  // The human summary names the status and every segment.
  EXPECT_NE(r.out.find("PLAN_STATUS_CONVERGED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("segment 3"), std::string::npos) << r.out;
}

TEST_F(ClientCliTest, ServerScenario2MsddpKeepsDurationsFixed) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r = Client({"plan", "--server", Target(), "--mission",
                                  Mission("scenario2_msddp.json"), "--output", out});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const PlanResult result = ParseJson<PlanResult>(ReadFile(out));
  EXPECT_EQ(result.status(), planner::v1::PLAN_STATUS_CONVERGED);
  ASSERT_EQ(result.segments_size(), 3);
  for (const auto& segment : result.segments()) EXPECT_DOUBLE_EQ(segment.duration_s(), 18.0);
}

TEST_F(ClientCliTest, NotATerminalPrintsOneJsonPlanEventPerLine) {
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json")});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_GE(lines.size(), 2u) << r.out;
  int64_t last_iteration = -1;
  for (size_t i = 0; i + 1 < lines.size(); ++i) {
    const PlanEvent event = ParseJson<PlanEvent>(lines[i]);
    ASSERT_TRUE(event.has_progress()) << lines[i];
    EXPECT_GT(static_cast<int64_t>(event.progress().iteration()), last_iteration);
    EXPECT_EQ(event.progress().segment_durations_s_size(), 3) << lines[i];
    last_iteration = event.progress().iteration();
  }
  const PlanEvent last = ParseJson<PlanEvent>(lines.back());
  ASSERT_TRUE(last.has_result()) << lines.back();
  EXPECT_EQ(last.result().status(), planner::v1::PLAN_STATUS_CONVERGED);
  EXPECT_EQ(last.result().segments_size(), 3);
}

TEST_F(ClientCliTest, InvalidMissionListsEveryFieldViolationOnOneLine) {
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", TestData("invalid_mission.json")});
  EXPECT_EQ(r.exit_code, 3) << Describe(r);
  EXPECT_EQ(Lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("invalid request"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("waypoints[1].pose.x_m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("vehicle.speed_m_s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("min_segment_duration_s"), std::string::npos) << r.err;
}

TEST_F(ClientCliTest, InvalidMissionIsRejectedByTheEmbeddedServiceToo) {
  const ProcessResult r =
      Client({"plan", "--embedded", "--mission", TestData("invalid_mission.json")});
  EXPECT_EQ(r.exit_code, 3) << Describe(r);
  EXPECT_NE(r.err.find("waypoints[1].pose.x_m"), std::string::npos) << r.err;
}

// The embedded service applies the core's rules (core/validation.h) like a remote one: a bound
// that is wrong by itself is named by itself, not as the pair's order.
TEST_F(ClientCliTest, EmbeddedModeNamesAWrongBoundByItself) {
  const ProcessResult r = Client({"plan", "--embedded", "--mission",
                                  Mission("scenario2_mspddp.json"), "--max-segment-duration-s=-2"});
  EXPECT_EQ(r.exit_code, 3) << Describe(r);
  EXPECT_NE(r.err.find("options.max_segment_duration_s"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("min_segment_duration_s"), std::string::npos) << r.err;
}

TEST_F(ClientCliTest, MalformedMissionFileIsNamedWithTheBadField) {
  const std::string path = TestData("malformed_mission.json");
  const ProcessResult r = Client({"plan", "--server", Target(), "--mission", path});
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("top_speed_knots"), std::string::npos) << r.err;
}

TEST_F(ClientCliTest, MissingMissionFileIsAUsageError) {
  const ProcessResult r = Client({"plan", "--embedded", "--mission", "/nonexistent/mission.json"});
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

TEST_F(ClientCliTest, UnreachableServerGivesOneClearLine) {
  const int port = testing_util::FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const ProcessResult r = Client({"plan", "--server", absl::StrCat("127.0.0.1:", port), "--mission",
                                  Mission("scenario2_mspddp.json"), "--deadline", "20"});
  EXPECT_EQ(r.exit_code, 4) << Describe(r);
  EXPECT_EQ(Lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("server unreachable"), std::string::npos) << r.err;
  const ProcessResult health = Client({"health", "--server", absl::StrCat("127.0.0.1:", port)});
  EXPECT_EQ(health.exit_code, 4) << Describe(health);
}

TEST_F(ClientCliTest, CsvAndSvgAreWrittenAndWellFormed) {
  // The SVG goes into a folder that does not exist yet: the client creates it.
  const std::string csv = UniqueTempPath(".csv"), svg = UniqueTempPath("_dir/plot.svg");
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario1_case3.json"), "--csv",
              csv, "--svg", svg, "--output", out, "--progress", "none"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const PlanResult result = ParseJson<PlanResult>(ReadFile(out));
  const std::vector<std::string> rows = Lines(ReadFile(csv));
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0],
            "t_s,x_m,y_m,heading_deg,lateral_accel,z_m,climb_rate_m_s,ground_speed_m_s,course_deg");
  EXPECT_EQ(static_cast<int>(rows.size()) - 1, result.trajectory_size());
  double last_t_s = -1;
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> cells = absl::StrSplit(rows[i], ',');
    ASSERT_EQ(cells.size(), 9u) << rows[i];
    for (const std::string& cell : cells) ASSERT_TRUE(std::isfinite(std::stod(cell))) << rows[i];
    EXPECT_GE(std::stod(cells[0]), last_t_s) << rows[i];
    last_t_s = std::stod(cells[0]);
  }
  const ProcessResult check = RunProcess(
      {MSPDDP_PYTHON, std::string(MSPDDP_SOURCE_DIR) + "/tests/client/check_svg.py", svg, "1"});
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

// Exit 7, the flag and the path named; every output flag and failure: client_outputs_test.cc.
TEST_F(ClientCliTest, UnwritableOutputIsReported) {
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--output", "/dev/null/result.json", "--progress", "none"});
  EXPECT_EQ(r.exit_code, 7) << Describe(r);
  EXPECT_NE(r.err.find("--output: /dev/null/result.json: cannot write"), std::string::npos)
      << r.err;
}

TEST_F(ClientCliTest, SvgCheckerRejectsBrokenXml) {
  // The checker itself must be able to fail.
  const std::string svg = UniqueTempPath(".svg");
  ASSERT_EQ(RunProcess({"/bin/sh", "-c", "printf '<svg><polyline></svg>' > " + svg}).exit_code, 0);
  const ProcessResult check = RunProcess(
      {MSPDDP_PYTHON, std::string(MSPDDP_SOURCE_DIR) + "/tests/client/check_svg.py", svg, "1"});
  EXPECT_NE(check.exit_code, 0) << Describe(check);
}

TEST_F(ClientCliTest, DemoPrintsBothAlgorithmsNextToThePaper) {
  const std::string svg = UniqueTempPath(".svg");
  const ProcessResult r = Client(
      {"demo", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"), "--svg", svg});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  for (const char* text :
       {"MSPDDP: PLAN_STATUS_CONVERGED", "MSDDP: PLAN_STATUS_CONVERGED", "15.5034", "16.6591",
        "(1.2e-3, -3.4e-4, 5.6e-3)", "(0.0026, 0.0029, 0.0114)", "defect at goal"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  }
  const ProcessResult check = RunProcess(
      {MSPDDP_PYTHON, std::string(MSPDDP_SOURCE_DIR) + "/tests/client/check_svg.py", svg, "2"});
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

TEST_F(ClientCliTest, ComparePaperOnPlanPrintsTheTable) {
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--progress", "none", "--compare-paper"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("next to the paper"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("15.5034"), std::string::npos) << r.out;
}

TEST_F(ClientCliTest, NotConvergedExitsOneWithTheStatusButStillWritesTheResult) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--max-iterations", "1", "--output", out, "--progress", "none"});
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.err.find("not converged: PLAN_STATUS_MAX_ITERATIONS"), std::string::npos) << r.err;
  EXPECT_EQ(ParseJson<PlanResult>(ReadFile(out)).status(), planner::v1::PLAN_STATUS_MAX_ITERATIONS);
}

// A goal 100 m away with at most 38 s at 1 m/s converges but misses: exit 6 (not 1, which is
// "not converged"), the miss named on stderr, the verdicts in the summary and the result.
TEST_F(ClientCliTest, MissedGoalExitsSixNamingIt) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", TestData("unreachable_goal.json"),
              "--output", out, "--progress", "line"});
  EXPECT_EQ(r.exit_code, 6) << Describe(r);
  EXPECT_NE(r.err.find("waypoints missed: goal missed by 6"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("PLAN_STATUS_WAYPOINTS_MISSED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("goal:       MISSED"), std::string::npos) << r.out;
  const PlanResult result = ParseJson<PlanResult>(ReadFile(out));
  EXPECT_EQ(result.status(), planner::v1::PLAN_STATUS_WAYPOINTS_MISSED);
  ASSERT_EQ(result.waypoint_results_size(), 1);
  EXPECT_FALSE(result.waypoint_results(0).met());
}

// A wall across the fence: no path keeps the zones, exit 8 naming the leg and the zone.
TEST_F(ClientCliTest, CutOffMissionExitsEightNamingTheLeg) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", TestData("cut_off_mission.json"),
              "--output", out, "--progress", "none"});
  EXPECT_EQ(r.exit_code, 8) << Describe(r);
  EXPECT_NE(r.err.find("infeasible: leg 0 (start -> goal)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'wall'"), std::string::npos) << r.err;
  EXPECT_EQ(ParseJson<PlanResult>(ReadFile(out)).status(), planner::v1::PLAN_STATUS_INFEASIBLE);
}

// The tolerance flags reach the request; JSON lines carry the verdicts.
TEST_F(ClientCliTest, ToleranceFlagDecidesTheVerdict) {
  const ProcessResult strict =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--waypoint-tolerance-m", "1e-4", "--progress", "json"});
  EXPECT_EQ(strict.exit_code, 6) << Describe(strict);
  EXPECT_NE(strict.err.find("waypoint 1 (waypoints[0]) missed by"), std::string::npos)
      << strict.err;
  const PlanEvent last = ParseJson<PlanEvent>(Lines(strict.out).back());
  ASSERT_TRUE(last.has_result());
  ASSERT_EQ(last.result().waypoint_results_size(), 3);
  EXPECT_FALSE(last.result().waypoint_results(0).met());
  const ProcessResult met = Client({"plan", "--server", Target(), "--mission",
                                    Mission("scenario2_mspddp.json"), "--progress", "line"});
  ASSERT_EQ(met.exit_code, 0) << Describe(met);
  EXPECT_NE(met.out.find("waypoint 1: met"), std::string::npos) << met.out;
  EXPECT_NE(met.out.find("goal:       met"), std::string::npos) << met.out;
}

TEST_F(ClientCliTest, SolverOptionFlagsOverrideTheMission) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--algorithm", "msddp", "--initial-segment-duration-s", "20",
              "--steps-per-segment=90", "--output", out, "--progress", "none"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const PlanResult result = ParseJson<PlanResult>(ReadFile(out));
  ASSERT_EQ(result.segments_size(), 3);
  for (const auto& segment : result.segments()) EXPECT_DOUBLE_EQ(segment.duration_s(), 20.0);
  // steps_per_segment=90: 90 (or 91 with the segment's end) points per segment.
  EXPECT_GE(result.trajectory_size(), 3 * 90);
  EXPECT_LE(result.trajectory_size(), 3 * 91 + 1);
}

TEST_F(ClientCliTest, TrajectoryStrideThinsTheCsv) {
  const std::string csv = UniqueTempPath(".csv");
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--trajectory-stride", "30", "--csv", csv, "--progress", "none"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  // 3 segments of 180 steps: points 0, 30, ..., 150 of each (6) and the final point.
  EXPECT_EQ(Lines(ReadFile(csv)).size(), 1u + 3 * 6 + 1);
}

// The boolean solver options: hard waypoints are met exactly (REPRODUCTION.md: defect 0 there).
TEST_F(ClientCliTest, BooleanSolverOptionFlagsAreApplied) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--hard-waypoints", "true", "--continuous-path=false", "--output", out, "--progress",
              "none"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const PlanResult result = ParseJson<PlanResult>(ReadFile(out));
  ASSERT_EQ(result.segments_size(), 3);
  for (int j = 0; j < 2; ++j) {
    const auto& defect = result.segments(j).end_defect();
    EXPECT_LT(
        std::max({std::abs(defect.x_m()), std::abs(defect.y_m()), std::abs(defect.heading_rad())}),
        1e-6)
        << "waypoint " << j + 1;
  }
}

// 3 x 40000 points of 5 doubles: a result well past gRPC's default 4 MiB receive limit.
// An enum option by its value's name, whole or without the prefix: the mission file asks for the
// pinned mode (a jump at each waypoint), the flag for the continuous one (none, targets met).
TEST_F(ClientCliTest, EnumSolverOptionFlagsAreApplied) {
  for (const std::string value : {"SHOOTING_CONTINUOUS", "continuous"}) {
    const std::string out = UniqueTempPath(".json");
    const ProcessResult r =
        Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
                "--shooting", value, "--output", out, "--progress", "none"});
    ASSERT_EQ(r.exit_code, 0) << Describe(r);
    const PlanResult result = ParseJson<PlanResult>(ReadFile(out));
    ASSERT_EQ(result.segments_size(), 3);
    // The penalised weight the file sets keeps the targets soft; the path is continuous: the
    // second segment's first point is the first segment's end, not waypoint 1.
    ASSERT_GT(result.trajectory_size(), 181);
    EXPECT_GT(std::hypot(result.trajectory(180).x_m() - 8.0, result.trajectory(180).y_m() - 12.0),
              1e-4)
        << value;
  }
}

TEST_F(ClientCliTest, ResultLargerThanFourMebibytesIsReceived) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r = Client({"plan", "--server", Target(), "--mission",
                                  Mission("scenario2_mspddp.json"), "--steps-per-segment=40000",
                                  "--max-iterations=2", "--output", out, "--progress", "none"});
  // Two iterations keep it quick (under sanitizers too): not converged (exit 1), still written.
  ASSERT_EQ(r.exit_code, 1) << Describe(r);
  const PlanResult result = ParseJson<PlanResult>(ReadFile(out));
  EXPECT_EQ(result.trajectory_size(), 3 * 40000 + 1);
  EXPECT_GT(result.ByteSizeLong(), 4u << 20);
}

// The in-process channel of --embedded once kept gRPC's 4 MiB receive limit ("server busy").
TEST_F(ClientCliTest, EmbeddedResultLargerThanFourMebibytesIsReceived) {
  const std::string out = UniqueTempPath(".json");
  const ProcessResult r = Client({"plan", "--embedded", "--mission",
                                  Mission("scenario2_mspddp.json"), "--steps-per-segment=40000",
                                  "--max-iterations=2", "--output", out, "--progress", "none"});
  ASSERT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_GT(ParseJson<PlanResult>(ReadFile(out)).ByteSizeLong(), 4u << 20);
}

TEST_F(ClientCliTest, ShortDeadlineIsReported) {
  // 300 000 steps take far longer than 50 ms (scenario 2 itself solves too fast for any
  // deadline short enough to test).
  const ProcessResult r =
      Client({"plan", "--server", Target(), "--mission", Mission("scenario2_mspddp.json"),
              "--steps-per-segment=100000", "--deadline", "0.05"});
  EXPECT_EQ(r.exit_code, 5) << Describe(r);
  EXPECT_NE(r.err.find("deadline exceeded"), std::string::npos) << r.err;
}

TEST_F(ClientCliTest, InfoPrintsServerInfoWithTheInstanceId) {
  const ProcessResult r = Client({"info", "--server", Target()});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const ServerInfo info = ParseJson<ServerInfo>(r.out);
  EXPECT_EQ(info.instance_id(), kInstanceId);
  EXPECT_EQ(info.workers(), 2u);
}

TEST_F(ClientCliTest, HealthReportsServing) {
  const ProcessResult r = Client({"health", "--server", Target()});
  EXPECT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_EQ(r.out, "SERVING\n");
  const ProcessResult embedded = Client({"health", "--embedded"});
  EXPECT_EQ(embedded.exit_code, 0) << Describe(embedded);
}

TEST_F(ClientCliTest, BadCommandLinesAreUsageErrorsNamingTheFlag) {
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--bogus", "1"},
       "--bogus"},
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--algorithm", "ilqr"},
       "--algorithm"},
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--max-iterations",
        "-3"},
       "--max-iterations"},
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--tolerance", "abc"},
       "--tolerance"},
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--deadline", "0"},
       "--deadline"},
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--hard-waypoints",
        "maybe"},
       "--hard-waypoints"},
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--trajectory-stride",
        "-1"},
       "--trajectory-stride"},
      {{"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--shooting",
        "sideways"},
       "--shooting: 'sideways' is not one of SHOOTING_UNSPECIFIED"},
      {{"plan", "--embedded"}, "--mission"},
      {{"fly"}, "unknown command"},
      {{}, "missing command"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = Client(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.expected << "\n" << Describe(r);
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.expected << "\n" << r.err;
  }
}

// The real mspddp-server program on a loopback port: plan, info, then SIGTERM drains and exits 0.
TEST(ClientAgainstServerBinary, PlansScenario2AndServerStopsCleanly) {
  const int port = testing_util::FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const std::string target = absl::StrCat("127.0.0.1:", port);
  const std::string log = UniqueTempPath(".log");
  const int pid = testing_util::SpawnBackground(
      {MSPDDP_SERVER_BIN, "--listen=" + target, "--workers=1", "--instance_id=binary-under-test"},
      log);
  ASSERT_GT(pid, 0);
  bool serving = false;
  for (int attempt = 0; attempt < 100 && !serving; ++attempt) {  // at most ~10 s
    serving = Client({"health", "--server", target}).exit_code == 0;
    if (!serving) usleep(100 * 1000);
  }
  ASSERT_TRUE(serving) << ReadFile(log);
  const std::string out = UniqueTempPath(".json");
  const ProcessResult plan = Client(
      {"plan", "--server", target, "--mission", Mission("scenario2_mspddp.json"), "--output", out});
  EXPECT_EQ(plan.exit_code, 0) << Describe(plan);
  EXPECT_EQ(ParseJson<PlanResult>(ReadFile(out)).status(), planner::v1::PLAN_STATUS_CONVERGED);
  const ProcessResult info = Client({"info", "--server", target});
  EXPECT_EQ(ParseJson<ServerInfo>(info.out).instance_id(), "binary-under-test") << Describe(info);
  EXPECT_EQ(testing_util::StopProcess(pid, SIGTERM, 30), 0) << ReadFile(log);
}

}  // namespace
}  // namespace mspddp
