#include "client/mission_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "client/mp_waypoints.h"
#include "client/qgc_plan.h"
#include "google/protobuf/util/json_util.h"
#include "nlohmann/json.hpp"

namespace mspddp::client {
namespace {

constexpr absl::string_view kUtf8Bom = "\xEF\xBB\xBF";

absl::Status Named(const std::string& path, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat("mission ", path, ": ", status.message()));
}

absl::StatusOr<planner::v1::PlanRequest> FromProtobufJson(absl::string_view text,
                                                          const std::string& path) {
  planner::v1::PlanRequest request;
  const auto status = google::protobuf::util::JsonStringToMessage(std::string(text), &request);
  if (!status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "mission ", path, ": not a PlanRequest in protobuf JSON: ", status.ToString()));
  }
  return request;
}

// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
std::string ParseErrorText(const nlohmann::json::exception& e) {
  absl::string_view what = e.what();
  if (const size_t end = what.find("] "); absl::StartsWith(what, "[") && end != what.npos) {
    what.remove_prefix(end + 2);
  }
  return std::string(what);
}

}  // namespace

absl::StatusOr<planner::v1::PlanRequest> ReadMissionText(absl::string_view text,
                                                         const std::string& path,
                                                         std::vector<std::string>* warnings) {
  if (absl::StartsWith(text, kUtf8Bom)) text.remove_prefix(kUtf8Bom.size());
  const std::string request_id = std::filesystem::path(path).stem().string();
  if (LooksLikeMpWaypoints(text)) {
    absl::StatusOr<planner::v1::PlanRequest> r = ReadMpWaypoints(text, request_id, warnings);
    if (!r.ok()) return Named(path, r.status());
    return r;
  }
  if (!absl::StartsWith(absl::StripLeadingAsciiWhitespace(text), "{")) {
    return absl::InvalidArgumentError(absl::StrCat(
        "mission ", path,
        ": neither JSON (a PlanRequest or a QGroundControl .plan) nor a Mission Planner "
        ".waypoints file (first line QGC WPL 110)"));
  }
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {  // parse_error; out_of_range: 1e400
    return absl::InvalidArgumentError(
        absl::StrCat("mission ", path, ": not valid JSON: ", ParseErrorText(e)));
  }
  const auto file_type = json.find("fileType");
  if (file_type == json.end()) return FromProtobufJson(text, path);
  if (!file_type->is_string() || file_type->get<std::string>() != "Plan") {
    return absl::InvalidArgumentError(
        absl::StrCat("mission ", path, ": fileType ", file_type->dump(),
                     " is not supported: a QGroundControl plan has fileType \"Plan\""));
  }
  absl::StatusOr<planner::v1::PlanRequest> r = ReadQgcPlan(json, request_id, warnings);
  if (!r.ok()) return Named(path, r.status());
  return r;
}

absl::StatusOr<planner::v1::PlanRequest> ReadMissionFile(const std::string& path,
                                                         std::vector<std::string>* warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("mission ", path, ": cannot open the file"));
  std::stringstream text;
  text << in.rdbuf();
  return ReadMissionText(text.str(), path, warnings);
}

}  // namespace mspddp::client
