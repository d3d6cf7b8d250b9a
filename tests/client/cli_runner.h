#pragma once

// Runs the built mspddp-client (MSPDDP_CLIENT_BIN) for the client tests, with the paths of the
// example missions and the helpers to read what it wrote.

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "tests/support/process_util.h"

namespace mspddp::client_test {

inline std::string Mission(const std::string& name) {
  return std::string(MSPDDP_SOURCE_DIR) + "/examples/missions/" + name;
}

inline testing_util::ProcessResult Client(std::vector<std::string> args, double timeout_s = 240) {
  args.insert(args.begin(), MSPDDP_CLIENT_BIN);
  return testing_util::RunProcess(args, timeout_s);
}

inline std::string Describe(const testing_util::ProcessResult& r) {
  return absl::StrCat("exit ", r.exit_code, "\nstdout:\n", r.out.substr(0, 4000), "\nstderr:\n",
                      r.err);
}

template <typename Message>
Message ParseJson(const std::string& json) {
  Message message;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &message);
  EXPECT_TRUE(status.ok()) << status.ToString() << "\n" << json.substr(0, 2000);
  return message;
}

// tests/client/check_svg.py on path, with its extra arguments.
inline testing_util::ProcessResult CheckSvg(const std::string& path,
                                            const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {
      MSPDDP_PYTHON, std::string(MSPDDP_SOURCE_DIR) + "/tests/client/check_svg.py", path};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return testing_util::RunProcess(argv);
}

}  // namespace mspddp::client_test
