// Writes the binary PlanRequest seed corpus for fuzz_plan_request from mission JSON files:
// make_seeds OUT_DIR mission.json...  (each becomes OUT_DIR/<name>.bin)

#include <filesystem>
#include <fstream>
#include <iostream>

#include "client/output.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: make_seeds OUT_DIR mission.json...\n";
    return 2;
  }
  const std::filesystem::path out_dir = argv[1];
  std::filesystem::create_directories(out_dir);
  for (int i = 2; i < argc; ++i) {
    absl::StatusOr<mspddp::planner::v1::PlanRequest> request = mspddp::client::LoadMission(argv[i]);
    if (!request.ok()) {
      std::cerr << request.status() << "\n";
      return 1;
    }
    const std::filesystem::path out =
        out_dir / std::filesystem::path(argv[i]).filename().replace_extension(".bin");
    std::ofstream(out, std::ios::binary) << request->SerializeAsString();
  }
  return 0;
}
