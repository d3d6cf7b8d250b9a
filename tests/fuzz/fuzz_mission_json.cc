// libFuzzer: bytes -> a mission file read by the client's LoadMission (protobuf JSON) ->
// validation -> core problem; the request is also written back as JSON. Properties: no crash or
// sanitizer report; a validated mission builds a problem; JSON written reads back equal.

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "client/output.h"
#include "google/protobuf/util/field_comparator.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

namespace pb = ::mspddp::planner::v1;

// The input as a file without touching the disk: LoadMission takes a path.
std::string InMemoryFile(const uint8_t* data, size_t size, int* fd) {
  *fd = memfd_create("mission.json", 0);
  if (*fd < 0) return "";
  size_t written = 0;
  while (written < size) {
    const ssize_t n = write(*fd, data + written, size - written);
    if (n <= 0) break;
    written += static_cast<size_t>(n);
  }
  return "/proc/self/fd/" + std::to_string(*fd);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  int fd = -1;
  const std::string path = InMemoryFile(data, size, &fd);
  if (path.empty()) return 0;
  absl::StatusOr<pb::PlanRequest> request = mspddp::client::LoadMission(path);
  close(fd);
  if (!request.ok()) {
    mspddp::fuzz::Require(!request.status().message().empty(), "a load error says why");
    return 0;
  }
  // What the client would write: it must read back as the same request.
  const std::string json = mspddp::client::ToJson(*request, false);
  pb::PlanRequest again;
  const bool reparsed = google::protobuf::util::JsonStringToMessage(json, &again).ok();
  mspddp::fuzz::Require(reparsed, "written JSON parses");
  // NaN reads back as NaN, which never equals itself (found by this target: "NaN" in a field).
  google::protobuf::util::DefaultFieldComparator nan_equal;
  nan_equal.set_treat_nan_as_equal(true);
  google::protobuf::util::MessageDifferencer differencer;
  differencer.set_message_field_comparison(google::protobuf::util::MessageDifferencer::EQUIVALENT);
  differencer.set_field_comparator(&nan_equal);
  mspddp::fuzz::Require(differencer.Compare(*request, again), "written JSON reads back equal");
  if (!mspddp::fuzz::Validate(*request)) return 0;
  const mspddp::Mission mission = mspddp::server::ToMission(mspddp::fuzz::Capped(*request));
  mspddp::fuzz::Require(mspddp::BuildProblem(mission).ok(), "a validated mission builds a problem");
  return 0;
}
