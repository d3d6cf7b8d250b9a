// mspddp-client's output files: each --output, --csv and --svg that cannot be written is an error
// naming its flag and path, exit 7, before the plan where that shows (no such folder, a
// directory) and after it where only the write shows (/dev/full); the others are still written.
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/client/cli_runner.h"
#include "tests/support/process_util.h"

namespace mspddp::client_test {
namespace {

using testing_util::ProcessResult;
using testing_util::ReadFile;
using testing_util::UniqueTempPath;

constexpr int kExitWriteFailed = 7;
const char* const kOutputFlags[] = {"--output", "--csv", "--svg"};

std::vector<std::string> PlanArgs(const std::string& flag, const std::string& path) {
  return {"plan",       "--embedded", "--mission", Mission("scenario2_mspddp.json"),
          "--progress", "none",       flag,        path};
}

TEST(ClientOutputsTest, PathUnderAFileIsRefusedBeforeThePlan) {
  for (const char* flag : kOutputFlags) {
    const std::string path = "/dev/null/out.file";
    const ProcessResult r = Client(PlanArgs(flag, path));
    EXPECT_EQ(r.exit_code, kExitWriteFailed) << flag << "\n" << Describe(r);
    EXPECT_NE(r.err.find(std::string(flag) + ": " + path + ": cannot write"), std::string::npos)
        << flag << "\n"
        << r.err;
    // Refused before planning: no summary printed.
    EXPECT_EQ(r.out.find("PLAN_STATUS"), std::string::npos) << flag << "\n" << r.out;
  }
}

TEST(ClientOutputsTest, ExistingDirectoryIsRefusedNamingIt) {
  const std::string dir = UniqueTempPath("_dir");
  ASSERT_EQ(testing_util::RunProcess({"/bin/mkdir", "-p", dir}).exit_code, 0);
  for (const char* flag : kOutputFlags) {
    const ProcessResult r = Client(PlanArgs(flag, dir));
    EXPECT_EQ(r.exit_code, kExitWriteFailed) << flag << "\n" << Describe(r);
    EXPECT_NE(r.err.find(dir + ": cannot write the file (a directory)"), std::string::npos)
        << flag << "\n"
        << r.err;
  }
}

// /dev/full opens but every write fails (ENOSPC): only the write itself can tell.
TEST(ClientOutputsTest, FailedWriteAfterThePlanIsReportedAndTheOthersAreWritten) {
  for (const char* flag : kOutputFlags) {
    const std::string json = UniqueTempPath(".json"), csv = UniqueTempPath(".csv");
    const std::string svg = UniqueTempPath(".svg");
    std::vector<std::string> args = {
        "plan", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--progress", "none"};
    for (const char* other : kOutputFlags) {
      args.push_back(other);
      const std::string o = other;
      args.push_back(o == flag ? "/dev/full" : o == "--output" ? json : o == "--csv" ? csv : svg);
    }
    const ProcessResult r = Client(args);
    EXPECT_EQ(r.exit_code, kExitWriteFailed) << flag << "\n" << Describe(r);
    EXPECT_NE(r.err.find(std::string(flag) + ": /dev/full: cannot write the file"),
              std::string::npos)
        << flag << "\n"
        << r.err;
    EXPECT_NE(r.out.find("PLAN_STATUS_CONVERGED"), std::string::npos) << r.out;
    const std::string f = flag;
    if (f != "--output") {
      EXPECT_NE(ReadFile(json).find("\"segments\""), std::string::npos) << flag;
    }
    if (f != "--csv") {
      EXPECT_EQ(ReadFile(csv).rfind("t_s,x_m", 0), 0u) << flag;
    }
    if (f != "--svg") {
      EXPECT_NE(ReadFile(svg).find("</svg>"), std::string::npos) << flag;
    }
  }
}

TEST(ClientOutputsTest, DemoReportsAnUnwritablePlotAndDoesNotClaimIt) {
  const ProcessResult r = Client(
      {"demo", "--embedded", "--mission", Mission("scenario2_mspddp.json"), "--svg", "/dev/full"});
  EXPECT_EQ(r.exit_code, kExitWriteFailed) << Describe(r);
  EXPECT_NE(r.err.find("--svg: /dev/full: cannot write the file"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("plot written"), std::string::npos) << r.out;
}

// A new file asked for is not left behind (empty) when the plan fails before writing it.
TEST(ClientOutputsTest, FailedPlanLeavesNoEmptyOutputBehind) {
  const std::string json = UniqueTempPath(".json");
  const ProcessResult r =
      Client({"plan", "--embedded", "--mission",
              std::string(MSPDDP_SOURCE_DIR) + "/tests/client/data/invalid_mission.json",
              "--output", json});
  EXPECT_EQ(r.exit_code, 3) << Describe(r);
  EXPECT_NE(testing_util::RunProcess({"/usr/bin/test", "-e", json}).exit_code, 0) << json;
}

}  // namespace
}  // namespace mspddp::client_test
