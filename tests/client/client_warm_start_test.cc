// mspddp-client --warm-start: re-planning an edited mission from an earlier --output, the legs the
// edit did not change kept as they were; a file that holds no warm start, or one that does not fit
// the mission, is refused naming the flag or the field.
#include <fstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "mspddp/planner/v1/planner.pb.h"
#include "tests/client/cli_runner.h"
#include "tests/support/process_util.h"

namespace mspddp::client_test {
namespace {

namespace pb = ::mspddp::planner::v1;
using testing_util::ProcessResult;
using testing_util::ReadFile;
using testing_util::UniqueTempPath;

std::string WriteJson(const google::protobuf::Message& message, const std::string& suffix) {
  std::string json;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(message, &json).ok());
  const std::string path = UniqueTempPath(suffix);
  std::ofstream(path) << json;
  return path;
}

ProcessResult PlanWith(const std::string& mission, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"plan",  "--embedded", "--mission",
                                   mission, "--progress", "none"};
  args.insert(args.end(), extra.begin(), extra.end());
  return Client(args);
}

// In the pinned mode (the paper's), where legs are independent and can be kept.
TEST(ClientWarmStartTest, AnEditedMissionReplansFromTheEarlierOutput) {
  auto mission = ParseJson<pb::PlanRequest>(ReadFile(Mission("zigzag_10.json")));
  mission.mutable_options()->set_shooting(pb::SHOOTING_PINNED);
  const std::string original = WriteJson(mission, "_zigzag.json");
  const std::string first = UniqueTempPath("_first.json");
  const ProcessResult planned = PlanWith(original, {"--output", first});
  ASSERT_EQ(planned.exit_code, 0) << Describe(planned);
  const auto before = ParseJson<pb::PlanResult>(ReadFile(first));
  ASSERT_EQ(before.warm_start().segments_size(), 11);

  // The operator drags waypoint 5 by 2 m: legs 5 and 6 (1-based) change.
  mission.mutable_waypoints(4)->mutable_pose()->set_y_m(mission.waypoints(4).pose().y_m() + 2);
  const std::string edited = WriteJson(mission, "_edited.json");
  const std::string second = UniqueTempPath("_second.json");
  const ProcessResult replanned = PlanWith(edited, {"--warm-start", first, "--output", second});
  ASSERT_EQ(replanned.exit_code, 0) << Describe(replanned);
  EXPECT_NE(replanned.out.find("9 of 11 segments kept from the warm start unchanged"),
            std::string::npos)
      << replanned.out;
  const auto after = ParseJson<pb::PlanResult>(ReadFile(second));
  for (int j = 0; j < 11; ++j) {
    const bool changed = j == 4 || j == 5;
    EXPECT_EQ(after.segments(j).kept(), !changed) << j;
    // Through the JSON file and back: the same doubles.
    if (!changed) {
      EXPECT_EQ(after.segments(j).duration_s(), before.segments(j).duration_s()) << j;
    }
  }
  // The same as planning the edited mission cold.
  const ProcessResult cold = PlanWith(edited, {"--output", second});
  ASSERT_EQ(cold.exit_code, 0) << Describe(cold);
  EXPECT_NEAR(after.cost(), ParseJson<pb::PlanResult>(ReadFile(second)).cost(),
              1e-6 * after.cost());
  for (const std::string& path : {original, first, edited, second}) std::remove(path.c_str());
}

TEST(ClientWarmStartTest, AFileWithoutAWarmStartIsRefusedNamingIt) {
  const ProcessResult missing =
      PlanWith(Mission("zigzag_10.json"), {"--warm-start", "/nonexistent.json"});
  EXPECT_EQ(missing.exit_code, 2) << Describe(missing);
  EXPECT_NE(missing.err.find("--warm-start /nonexistent.json: cannot open the file"),
            std::string::npos)
      << missing.err;
  // A mission file is not a result.
  const ProcessResult not_result =
      PlanWith(Mission("zigzag_10.json"), {"--warm-start", Mission("zigzag_10.json")});
  EXPECT_EQ(not_result.exit_code, 2) << Describe(not_result);
  EXPECT_NE(not_result.err.find("--warm-start " + Mission("zigzag_10.json")), std::string::npos)
      << not_result.err;
  // A plan of 180 steps a segment for 90: the server names the field.
  const std::string other = UniqueTempPath("_s2.json");
  ASSERT_EQ(PlanWith(Mission("scenario2_mspddp.json"), {"--output", other}).exit_code, 0);
  const ProcessResult mismatch = PlanWith(Mission("scenario2_mspddp.json"),
                                          {"--warm-start", other, "--steps-per-segment", "90"});
  EXPECT_EQ(mismatch.exit_code, 3) << Describe(mismatch);
  EXPECT_NE(mismatch.err.find("warm_start.segments[0].lateral_accel_m_s2"), std::string::npos)
      << mismatch.err;
  std::remove(other.c_str());
}

}  // namespace
}  // namespace mspddp::client_test
