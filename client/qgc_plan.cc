#include "client/qgc_plan.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "client/json_fields.h"
#include "client/mission_items.h"
#include "client/mission_util.h"
#include "nlohmann/json.hpp"

namespace mspddp::client {
namespace {

using nlohmann::json;

absl::Status Missing(const std::string& field) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": missing"));
}

// params[k] into item->params[k], named as the file names it.
absl::Status ReadParam(const json& value, const std::string& field, int k, MissionItem* item) {
  absl::StatusOr<double> v = JsonNumber(value, field, true);
  if (!v.ok()) return v.status();
  item->params[k] = *v;
  item->param_fields[k] = field;
  return absl::OkStatus();
}

// Current layout: params [p1..p7]. Legacy: params [p1..p4] (or param1..param4) and coordinate
// [lat, lon, alt].
absl::Status ReadParams(const json& j, MissionItem* item) {
  const std::string& name = item->name;
  const json* params = Member(j, "params");
  const json* coordinate = Member(j, "coordinate");
  if (coordinate == nullptr) {
    if (params == nullptr) return Missing(absl::StrCat(name, ".params"));
    if (absl::Status s = JsonArraySize(*params, absl::StrCat(name, ".params"), 7, 7); !s.ok()) {
      return s;
    }
    for (int k = 0; k < 7; ++k) {
      const std::string field = absl::StrCat(name, ".params[", k, "]");
      if (absl::Status s = ReadParam((*params)[k], field, k, item); !s.ok()) return s;
    }
    return absl::OkStatus();
  }
  const std::string coordinate_field = absl::StrCat(name, ".coordinate");
  if (absl::Status s = JsonArraySize(*coordinate, coordinate_field, 3, 3); !s.ok()) return s;
  for (int k = 0; k < 3; ++k) {
    const std::string field = absl::StrCat(coordinate_field, "[", k, "]");
    if (absl::Status s = ReadParam((*coordinate)[k], field, 4 + k, item); !s.ok()) return s;
  }
  if (params != nullptr) {
    if (absl::Status s = JsonArraySize(*params, absl::StrCat(name, ".params"), 4, 4); !s.ok()) {
      return s;
    }
    for (int k = 0; k < 4; ++k) {
      const std::string field = absl::StrCat(name, ".params[", k, "]");
      if (absl::Status s = ReadParam((*params)[k], field, k, item); !s.ok()) return s;
    }
    return absl::OkStatus();
  }
  for (int k = 0; k < 4; ++k) {  // the oldest layout: param1 .. param4
    const std::string key = absl::StrCat("param", k + 1);
    const json* p = Member(j, key.c_str());
    const std::string field = absl::StrCat(name, ".", key);
    if (p == nullptr) return Missing(field);
    if (absl::Status s = ReadParam(*p, field, k, item); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::Status ReadSimpleItem(const json& j, const std::string& name,
                            std::vector<MissionItem>* items) {
  MissionItem item;
  item.name = name;
  const json* command = Member(j, "command");
  if (command == nullptr) return Missing(absl::StrCat(name, ".command"));
  absl::StatusOr<int> cmd = JsonInteger(*command, absl::StrCat(name, ".command"));
  if (!cmd.ok()) return cmd.status();
  item.command = *cmd;
  if (const json* frame = Member(j, "frame"); frame != nullptr) {
    absl::StatusOr<int> f = JsonInteger(*frame, absl::StrCat(name, ".frame"));
    if (!f.ok()) return f.status();
    item.frame = *f;
  } else if (item.command <= kCmdNavLast) {
    return Missing(absl::StrCat(name, ".frame"));
  }
  if (const json* mode = Member(j, "AltitudeMode"); mode != nullptr && !mode->is_null()) {
    absl::StatusOr<int> m = JsonInteger(*mode, absl::StrCat(name, ".AltitudeMode"));
    if (!m.ok()) return m.status();
    item.altitude_mode = *m;
  }
  if (item.command > kCmdNavLast) {  // skipped: its parameters are not read
    items->push_back(item);
    return absl::OkStatus();
  }
  if (absl::Status s = ReadParams(j, &item); !s.ok()) return s;
  items->push_back(item);
  return absl::OkStatus();
}

// A survey or corridor scan: the simple items QGroundControl saved with it (and uploads).
absl::Status ReadComplexItem(const json& j, const std::string& name,
                             std::vector<MissionItem>* items, std::vector<std::string>* warnings) {
  const json* kind = Member(j, "complexItemType");
  const std::string kind_text =
      kind != nullptr && kind->is_string() ? kind->get<std::string>() : "";
  const json* transect = Member(j, "TransectStyleComplexItem");
  const json* inner = transect != nullptr ? Member(*transect, "Items") : nullptr;
  if ((kind_text != "survey" && kind_text != "CorridorScan") || inner == nullptr ||
      !inner->is_array()) {
    return absl::InvalidArgumentError(absl::StrCat(
        name, ": ComplexItem \"", kind_text,
        "\" is not supported (only a survey or CorridorScan with its "
        "TransectStyleComplexItem.Items); in QGroundControl convert it to simple waypoints"));
  }
  const std::string inner_name = absl::StrCat(name, ".TransectStyleComplexItem.Items");
  for (size_t k = 0; k < inner->size(); ++k) {
    if (absl::Status s = ReadSimpleItem((*inner)[k], absl::StrCat(inner_name, "[", k, "]"), items);
        !s.ok()) {
      return s;
    }
  }
  warnings->push_back(absl::StrCat(name, ": ", kind_text, " read as its ", inner->size(),
                                   " items (", inner_name, ")"));
  return absl::OkStatus();
}

absl::Status ReadHome(const json& mission, MissionHeader* header) {
  const json* home = Member(mission, "plannedHomePosition");
  std::string field = "mission.plannedHomePosition";
  if (home != nullptr && home->is_object()) {  // legacy: a home item with a coordinate
    home = Member(*home, "coordinate");
    field += ".coordinate";
  }
  if (home == nullptr) return Missing(field);
  if (absl::Status s = JsonArraySize(*home, field, 3, 3); !s.ok()) return s;
  std::array<double, 3> v{};
  for (int k = 0; k < 3; ++k) {
    absl::StatusOr<double> x = JsonNumber((*home)[k], absl::StrCat(field, "[", k, "]"), true);
    if (!x.ok()) return x.status();
    v[k] = *x;
  }
  if (absl::Status s = CheckLatitude(v[0], field + "[0]"); !s.ok()) return s;
  if (absl::Status s = CheckLongitude(v[1], field + "[1]"); !s.ok()) return s;
  if (!std::isfinite(v[2])) {
    return absl::InvalidArgumentError(absl::StrCat(field, "[2]: home altitude is not finite"));
  }
  if (v[0] == 0 && v[1] == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": latitude 0 and longitude 0: the home position is not set"));
  }
  header->home_latitude_deg = v[0];
  header->home_longitude_deg = v[1];
  header->home_altitude_amsl_m = v[2];
  return absl::OkStatus();
}

absl::Status ReadHeader(const json& mission, MissionHeader* header) {
  if (absl::Status s = ReadHome(mission, header); !s.ok()) return s;
  if (const json* speed = Member(mission, "cruiseSpeed"); speed != nullptr && !speed->is_null()) {
    absl::StatusOr<double> v = JsonNumber(*speed, "mission.cruiseSpeed", false);
    if (!v.ok()) return v.status();
    if (!std::isfinite(*v) || *v <= 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("mission.cruiseSpeed: ", *v, " m/s: must be > 0"));
    }
    header->cruise_speed_m_s = *v;
  }
  header->global_altitude_mode_field = "mission.globalPlanAltitudeMode";
  if (const json* mode = Member(mission, "globalPlanAltitudeMode");
      mode != nullptr && !mode->is_null()) {
    absl::StatusOr<int> m = JsonInteger(*mode, header->global_altitude_mode_field);
    if (!m.ok()) return m.status();
    header->global_altitude_mode = *m;
  }
  header->items_field = "mission.items";
  return absl::OkStatus();
}

absl::StatusOr<planner::v1::PlanRequest> ReadPlan(const json& plan, const std::string& request_id,
                                                  std::vector<std::string>* warnings) {
  const json* mission = Member(plan, "mission");
  if (mission == nullptr || !mission->is_object()) return Missing("mission");
  MissionHeader header;
  header.request_id = request_id;
  if (absl::Status s = ReadHeader(*mission, &header); !s.ok()) return s;
  const json* items_json = Member(*mission, "items");
  if (items_json == nullptr) return Missing("mission.items");
  if (absl::Status s = JsonArraySize(*items_json, "mission.items", 0, SIZE_MAX); !s.ok()) return s;
  std::vector<MissionItem> items;
  for (size_t i = 0; i < items_json->size(); ++i) {
    const json& j = (*items_json)[i];
    const std::string name = absl::StrCat("mission.items[", i, "]");
    const json* type = Member(j, "type");
    const std::string type_text =
        type != nullptr && type->is_string() ? type->get<std::string>() : "";
    absl::Status s;
    if (type_text == "SimpleItem" || type_text == "missionItem") {
      s = ReadSimpleItem(j, name, &items);
    } else if (type_text == "ComplexItem") {
      s = ReadComplexItem(j, name, &items, warnings);
    } else {
      s = absl::InvalidArgumentError(
          absl::StrCat(name, ".type: \"", type_text, "\" is neither SimpleItem nor ComplexItem"));
    }
    if (!s.ok()) return s;
  }
  absl::StatusOr<planner::v1::PlanRequest> request = BuildGeoRequest(header, items, warnings);
  if (!request.ok()) return request.status();
  if (absl::Status s = ReadQgcFence(plan, &*request, warnings); !s.ok()) return s;
  return request;
}

}  // namespace

absl::StatusOr<planner::v1::PlanRequest> ReadQgcPlan(const json& plan,
                                                     const std::string& request_id,
                                                     std::vector<std::string>* warnings) {
  try {
    return ReadPlan(plan, request_id, warnings);
  } catch (const json::exception& e) {  // not expected: every access is checked
    return absl::InvalidArgumentError(absl::StrCat("QGroundControl plan: ", e.what()));
  }
}

}  // namespace mspddp::client
