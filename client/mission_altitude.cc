#include "client/mission_altitude.h"

#include <map>

#include "absl/strings/str_cat.h"

namespace mspddp::client {
namespace {

const char* FrameName(int frame) {
  static const std::map<int, const char*> kNames = {{0, "GLOBAL"},
                                                    {1, "LOCAL_NED"},
                                                    {2, "MISSION"},
                                                    {3, "GLOBAL_RELATIVE_ALT"},
                                                    {4, "LOCAL_ENU"},
                                                    {5, "GLOBAL_INT"},
                                                    {6, "GLOBAL_RELATIVE_ALT_INT"},
                                                    {7, "LOCAL_OFFSET_NED"},
                                                    {8, "BODY_NED"},
                                                    {9, "BODY_OFFSET_NED"},
                                                    {10, "GLOBAL_TERRAIN_ALT"},
                                                    {11, "GLOBAL_TERRAIN_ALT_INT"}};
  const auto it = kNames.find(frame);
  return it == kNames.end() ? "unknown" : it->second;
}

absl::Status Refuse(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

}  // namespace

absl::StatusOr<bool> AltitudeIsAmsl(const MissionItem& item, const MissionHeader& header) {
  if (item.frame == 10 || item.frame == 11) {
    return Refuse(item.name, absl::StrCat("frame ", item.frame,
                                          " (terrain) is not supported: the planner has no "
                                          "terrain model"));
  }
  absl::optional<int> mode = item.altitude_mode;
  std::string mode_field = absl::StrCat(item.name, ".AltitudeMode");
  if (!mode.has_value() && header.global_altitude_mode.value_or(0) != 0) {
    mode = header.global_altitude_mode;
    mode_field = header.global_altitude_mode_field;
  }
  if (mode == 3 || mode == 4) {
    return Refuse(mode_field,
                  absl::StrCat("AltitudeMode ", *mode,
                               *mode == 3 ? " (calculated above terrain)" : " (terrain frame)",
                               " is not supported: the planner has no terrain model"));
  }
  if (mode == 1) return false;
  if (mode == 2) return true;
  if (mode.has_value() && *mode != 0 && *mode != 5) {
    return Refuse(mode_field, absl::StrCat("AltitudeMode ", *mode, " is not one of 0-5"));
  }
  switch (item.frame) {
    case 0:
    case 5:
      return true;
    case 3:
    case 6:
      return false;
    default:
      return Refuse(item.name, absl::StrCat("frame ", item.frame, " (", FrameName(item.frame),
                                            ") is not supported: only the global frames 0, 3, 5 "
                                            "and 6"));
  }
}

}  // namespace mspddp::client
