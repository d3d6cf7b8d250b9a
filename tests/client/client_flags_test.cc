// mspddp-client's own help per command, --version, and the vehicle flags (--speed,
// --max-lateral-accel) reaching the request, with bad values refused naming the flag.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "absl/strings/str_replace.h"
#include "gtest/gtest.h"
#include "mspddp/planner/v1/planner.pb.h"
#include "tests/client/cli_runner.h"
#include "tests/support/process_util.h"

namespace mspddp::client_test {
namespace {

using planner::v1::PlanResult;
using testing_util::ProcessResult;
using testing_util::ReadFile;
using testing_util::UniqueTempPath;

constexpr char kGlobalUsageLine[] = "mspddp-client COMMAND --help";

TEST(ClientHelpTest, EachCommandPrintsItsOwnHelp) {
  for (const std::string command : {"plan", "demo", "info", "health"}) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{command, "--help"}, {command, "-h"}, {"help", command}}) {
      const ProcessResult r = Client(args);
      EXPECT_EQ(r.exit_code, 0) << command << "\n" << Describe(r);
      EXPECT_EQ(r.out.rfind("usage: mspddp-client " + command, 0), 0u) << command << "\n" << r.out;
      EXPECT_EQ(r.out.find(kGlobalUsageLine), std::string::npos) << command << "\n" << r.out;
      EXPECT_NE(r.out.find("--server TARGET"), std::string::npos) << command << "\n" << r.out;
    }
  }
  const ProcessResult unknown = Client({"help", "fly"});
  EXPECT_EQ(unknown.exit_code, 2) << Describe(unknown);
  EXPECT_NE(unknown.err.find("unknown command 'fly'"), std::string::npos) << unknown.err;
  const ProcessResult global = Client({"--help"});
  EXPECT_EQ(global.exit_code, 0) << Describe(global);
  EXPECT_NE(global.out.find(kGlobalUsageLine), std::string::npos) << global.out;
}

// Every SolverOptions field (the descriptor's, so a new field cannot be forgotten) and every
// vehicle flag in plan's help, with units and defaults.
TEST(ClientHelpTest, PlanHelpListsEveryOptionWithUnitsAndDefaults) {
  const ProcessResult r = Client({"plan", "--help"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const auto* options = planner::v1::SolverOptions::descriptor();
  for (int i = 0; i < options->field_count(); ++i) {
    if (options->field(i)->name() == "algorithm") continue;
    const std::string flag = "--" + absl::StrReplaceAll(options->field(i)->name(), {{"_", "-"}});
    const size_t at = r.out.find(flag + " V");
    ASSERT_NE(at, std::string::npos) << flag << "\n" << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_EQ(line.find("see planner.proto"), std::string::npos) << "no note for " << line;
  }
  for (const char* text :
       {"--speed V", "m/s", "--max-lateral-accel V", "deg/s^2", "steps per segment (default 180)",
        "seconds (default 38)", "--deadline SECONDS", "exit status:", "7 an --output"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  }
  // The output fits a terminal of 100 columns.
  for (const std::string& line : testing_util::Lines(r.out)) EXPECT_LE(line.size(), 100u) << line;
}

TEST(ClientVersionTest, PrintsTheProjectVersion) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--version"}, {"plan", "--version"}}) {
    const ProcessResult r = Client(args);
    EXPECT_EQ(r.exit_code, 0) << Describe(r);
    EXPECT_EQ(r.out, std::string("mspddp-client ") + MSPDDP_VERSION + "\n") << Describe(r);
  }
}

// Speeds of the trajectory: distance over time between consecutive points of one segment.
std::vector<double> GroundSpeeds(const PlanResult& result) {
  std::vector<double> speeds;
  for (int i = 1; i < result.trajectory_size(); ++i) {
    const auto& a = result.trajectory(i - 1);
    const auto& b = result.trajectory(i);
    if (b.t_s() - a.t_s() < 1e-9) continue;
    speeds.push_back(std::hypot(b.x_m() - a.x_m(), b.y_m() - a.y_m()) / (b.t_s() - a.t_s()));
  }
  std::sort(speeds.begin(), speeds.end());
  return speeds;
}

PlanResult PlanScenario2(const std::vector<std::string>& extra) {
  const std::string out = UniqueTempPath(".json");
  std::vector<std::string> args = {
      "plan",     "--embedded", "--mission",  Mission("scenario2_mspddp.json"),
      "--output", out,          "--progress", "none"};
  args.insert(args.end(), extra.begin(), extra.end());
  const ProcessResult r = Client(args);
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1 || r.exit_code == 6) << Describe(r);
  return ParseJson<PlanResult>(ReadFile(out));
}

TEST(ClientVehicleFlagsTest, SpeedReachesTheVehicle) {
  for (const double speed : {1.0, 1.5}) {
    const PlanResult result = PlanScenario2({"--speed", std::to_string(speed)});
    const std::vector<double> speeds = GroundSpeeds(result);
    ASSERT_GT(speeds.size(), 100u);
    // The median step (chords of arcs are a little shorter than the arcs).
    EXPECT_NEAR(speeds[speeds.size() / 2], speed, 0.01 * speed) << "--speed " << speed;
  }
}

TEST(ClientVehicleFlagsTest, MaxLateralAccelBoundsTheControl) {
  auto peak = [](const PlanResult& result) {
    double m = 0;
    for (const auto& p : result.trajectory()) m = std::max(m, std::abs(p.lateral_accel()));
    return m;
  };
  const double limit_deg_s2 = 2.0;
  const double limit = limit_deg_s2 * std::numbers::pi / 180.0;
  // The file's limit (30) lets scenario 2 turn harder than the flag's 2 allows.
  ASSERT_GT(peak(PlanScenario2({})), 1.5 * limit);
  const PlanResult bounded = PlanScenario2({"--max-lateral-accel=2"});
  ASSERT_GT(bounded.trajectory_size(), 0);
  EXPECT_LE(peak(bounded), limit * (1 + 1e-6));
}

// A bank angle replaces the file's turn limit (scenario 2 gives max_lateral_accel_deg_s2): the
// peak a_y is g tan(bank), and the same bound as a turn radius at the speed gives the same plan.
TEST(ClientVehicleFlagsTest, BankAngleAndTurnRadiusReplaceTheFilesLimit) {
  auto peak = [](const PlanResult& result) {
    double m = 0;
    for (const auto& p : result.trajectory()) m = std::max(m, std::abs(p.lateral_accel()));
    return m;
  };
  const double bank_deg = 1.0;
  const double limit_m_s2 = 9.80665 * std::tan(bank_deg * std::numbers::pi / 180.0);
  const PlanResult banked = PlanScenario2({"--bank-angle=1"});
  ASSERT_GT(banked.trajectory_size(), 0) << banked.message();
  EXPECT_LE(peak(banked), limit_m_s2 * (1 + 1e-6));
  EXPECT_GT(peak(banked), 0.9 * limit_m_s2);  // scenario 2 needs every bit of it
  const PlanResult radius =
      PlanScenario2({"--min-turn-radius", std::to_string(1.0 / limit_m_s2)});  // V^2 / a at 1 m/s
  ASSERT_EQ(radius.segments_size(), banked.segments_size());
  for (int j = 0; j < radius.segments_size(); ++j) {
    EXPECT_NEAR(radius.segments(j).duration_s(), banked.segments(j).duration_s(), 1e-4);
  }
}

// --wind reaches the vehicle: every step's distance over time is |air velocity + wind|, so the
// ground speeds spread around the airspeed (1 m/s) by up to the wind's 0.4 m/s, where in calm air
// they are the airspeed.
TEST(ClientVehicleFlagsTest, WindReachesTheVehicle) {
  const std::vector<double> calm = GroundSpeeds(PlanScenario2({}));
  const std::vector<double> windy = GroundSpeeds(PlanScenario2({"--wind", "0,0.4"}));
  ASSERT_GT(calm.size(), 100u);
  ASSERT_GT(windy.size(), 100u);
  EXPECT_GT(calm.front(), 0.99);
  EXPECT_LT(calm.back(), 1.0 + 1e-9);
  EXPECT_GT(windy.back(), 1.3);  // heading north, the wind behind
  EXPECT_LT(windy.front(), 1.1);
  for (const std::string value : {"1", "1,2,3", "a,1", "1,nan", ""}) {
    const ProcessResult r = Client(
        {"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--wind=" + value});
    EXPECT_EQ(r.exit_code, 2) << value << "\n" << Describe(r);
    EXPECT_EQ(r.err.rfind("mspddp-client: --wind: '", 0), 0u) << value << "\n" << r.err;
  }
  // At the airspeed: the server's refusal, naming the field.
  const ProcessResult gale = Client(
      {"plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--wind=0.6,0.8"});
  EXPECT_NE(gale.exit_code, 0) << Describe(gale);
  EXPECT_NE(gale.err.find("vehicle.wind"), std::string::npos) << gale.err;
}

TEST(ClientVehicleFlagsTest, BadValuesAreRefusedNamingTheFlag) {
  for (const std::string flag : {"--speed", "--bank-angle", "--min-turn-radius",
                                 "--max-lateral-accel", "--max-climb-rate", "--max-sink-rate"}) {
    for (const std::string value : {"0", "-1", "abc", "nan", "inf", ""}) {
      const ProcessResult r = Client({"plan", "--embedded", "--mission",
                                      Mission("scenario2_mspddp.json"), flag + "=" + value});
      EXPECT_EQ(r.exit_code, 2) << flag << "=" << value << "\n" << Describe(r);
      EXPECT_EQ(r.err.rfind("mspddp-client: " + flag + ": '" + value + "' is not a positive", 0),
                0u)
          << flag << "=" << value << "\n"
          << r.err;
    }
  }
}

}  // namespace
}  // namespace mspddp::client_test
