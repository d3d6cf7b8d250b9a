#pragma once

// Small QGroundControl plans and Mission Planner files written inline for the mission-file tests,
// and ReadMissionText run on them.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/mission_file.h"
#include "gtest/gtest.h"

namespace mspddp::mission_test {

// Home of the inline missions: 47 N 8 E, 500 m AMSL.
inline constexpr double kHomeLat = 47.0, kHomeLon = 8.0, kHomeAmsl = 500.0;

inline std::string Example(const std::string& name) {
  return std::string(MSPDDP_SOURCE_DIR) + "/examples/missions/" + name;
}
inline std::string TestData(const std::string& name) {
  return std::string(MSPDDP_SOURCE_DIR) + "/tests/client/data/" + name;
}

// A SimpleItem; params is the 7-entry JSON array text; extra: more members ("\"AltitudeMode\": 2").
inline std::string Item(int command, int frame, const std::string& params,
                        const std::string& extra = "") {
  return absl::StrCat(R"({"type": "SimpleItem", "autoContinue": true, "command": )", command,
                      R"(, "frame": )", frame, R"(, "params": )", params, extra.empty() ? "" : ", ",
                      extra, "}");
}

// A NAV_WAYPOINT at north_deg/east_deg from home (degrees), altitude alt_m in frame.
inline std::string Wp(double dlat_deg, double dlon_deg, double alt_m = 100, int frame = 3,
                      const std::string& yaw = "null", double radius_m = 0,
                      const std::string& extra = "") {
  return Item(16, frame,
              absl::StrCat("[0, ", radius_m, ", 0, ", yaw, ", ", kHomeLat + dlat_deg, ", ",
                           kHomeLon + dlon_deg, ", ", alt_m, "]"),
              extra);
}

// A .plan with these items; mission_extra / top_extra: more members of "mission" / the top.
inline std::string Plan(const std::vector<std::string>& items,
                        const std::string& mission_extra = "", const std::string& top_extra = "") {
  return absl::StrCat(R"({"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",)",
                      top_extra.empty() ? "" : top_extra + ",",
                      R"( "mission": {"version": 2, "firmwareType": 12, "vehicleType": 1,)",
                      mission_extra.empty() ? "" : mission_extra + ",",
                      R"( "plannedHomePosition": [)", kHomeLat, ", ", kHomeLon, ", ", kHomeAmsl,
                      R"(], "items": [)", absl::StrJoin(items, ", "), "]}}");
}

inline absl::StatusOr<planner::v1::PlanRequest> Read(const std::string& text,
                                                     std::vector<std::string>* warnings = nullptr,
                                                     const std::string& name = "test.plan") {
  std::vector<std::string> ignored;
  return client::ReadMissionText(text, name, warnings != nullptr ? warnings : &ignored);
}

// The refusal's message (empty, and a test failure, where the file was read).
inline std::string Refusal(const std::string& text, const std::string& name = "test.plan") {
  absl::StatusOr<planner::v1::PlanRequest> r = Read(text, nullptr, name);
  EXPECT_FALSE(r.ok()) << "read, not refused:\n" << text;
  return r.ok() ? "" : std::string(r.status().message());
}

}  // namespace mspddp::mission_test
