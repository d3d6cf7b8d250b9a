#include "client/warm_start_file.h"

#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "google/protobuf/util/json_util.h"

namespace mspddp::client {

absl::StatusOr<planner::v1::WarmStart> ReadWarmStart(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return absl::NotFoundError(absl::StrCat("--warm-start ", path, ": cannot open the file"));
  std::stringstream text;
  text << in.rdbuf();
  planner::v1::PlanResult result;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // a result from a newer server
  const auto parsed = google::protobuf::util::JsonStringToMessage(text.str(), &result, options);
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--warm-start ", path,
                                                   ": not a PlanResult in protobuf JSON (",
                                                   parsed.message().as_string(), ")"));
  }
  if (result.warm_start().segments_size() == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--warm-start ", path,
                     ": the result carries no warm_start (write one with plan --output, from a "
                     "planar mission whose plan has segments)"));
  }
  return result.warm_start();
}

}  // namespace mspddp::client
