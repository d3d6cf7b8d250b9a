// The real mspddp-client plans a QGroundControl .plan and a Mission Planner .waypoints file end to
// end (the embedded service), and refuses an unreadable one with exit 2 naming the item.
//
// The files carry no turn limit: until the service's geographic vehicle defaults exist, the turn
// limit of a 30 deg bank at 15 m/s is given on the command line (9.80665 tan 30 deg = 5.662 m/s^2,
// the deprecated flag's 324.4).
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "mspddp/planner/v1/planner.pb.h"
#include "tests/client/cli_runner.h"
#include "tests/support/process_util.h"

namespace mspddp::client_test {
namespace {

using mspddp::planner::v1::PlanResult;
using testing_util::ProcessResult;
using testing_util::ReadFile;
using testing_util::UniqueTempPath;

constexpr const char* kBankFlag = "--max-lateral-accel";
constexpr const char* kBank30At15 = "324.4";

PlanResult PlanOk(const std::vector<std::string>& extra, ProcessResult* run) {
  const std::string out = UniqueTempPath(".json");
  std::vector<std::string> args = {"plan", "--embedded", "--progress", "none", "--output", out};
  args.insert(args.end(), extra.begin(), extra.end());
  *run = Client(args);
  EXPECT_EQ(run->exit_code, 0) << Describe(*run);
  return run->exit_code == 0 ? ParseJson<PlanResult>(ReadFile(out)) : PlanResult();
}

TEST(MissionFileCliTest, PlansTheSurveyPlanAndWarnsOnceAboutSkippedItems) {
  ProcessResult r;
  const PlanResult result =
      PlanOk({"--mission", Mission("survey.plan"), kBankFlag, kBank30At15}, &r);
  EXPECT_EQ(result.status(), mspddp::planner::v1::PLAN_STATUS_CONVERGED) << result.message();
  ASSERT_EQ(result.waypoint_results_size(), 8);  // 7 waypoints and the goal
  for (const auto& w : result.waypoint_results()) EXPECT_TRUE(w.met());
  ASSERT_FALSE(result.trajectory().empty());
  EXPECT_NEAR(result.trajectory(0).latitude_deg(), 47.3977419, 1e-6);
  EXPECT_NEAR(result.trajectory(0).altitude_m(), 50.0, 1e-6);  // the takeoff's, above home
  size_t count = 0;
  for (size_t at = r.err.find("skipped 4 mission items"); at != std::string::npos;
       at = r.err.find("skipped", at + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 1u) << r.err;
}

TEST(MissionFileCliTest, PlansTheWaypointsFileWithTheSpeedOnTheCommandLine) {
  ProcessResult r;
  const PlanResult result = PlanOk(
      {"--mission", Mission("survey.waypoints"), "--speed", "15", kBankFlag, kBank30At15}, &r);
  EXPECT_EQ(result.status(), mspddp::planner::v1::PLAN_STATUS_CONVERGED) << result.message();
  EXPECT_EQ(result.waypoint_results_size(), 8);
}

TEST(MissionFileCliTest, UnreadableItemIsAMissionFileErrorNamingIt) {
  const std::string path = std::string(MSPDDP_SOURCE_DIR) + "/tests/client/data/terrain.waypoints";
  const ProcessResult r = Client({"plan", "--embedded", "--mission", path});
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("line 6 (item 4): frame 10 (terrain) is not supported"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace mspddp::client_test
