#include "client/mp_waypoints.h"

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/mission_items.h"
#include "client/mission_util.h"

namespace mspddp::client {
namespace {

constexpr absl::string_view kMagic = "QGC WPL";
constexpr size_t kFields = 12;
// Field columns (1-based, as a user counts them in the file).
constexpr int kParam1Column = 5;

absl::Status LineError(const std::string& where, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", what));
}

// A number field ("16", "16.000000", "nan").
absl::StatusOr<double> Number(absl::string_view text, const std::string& field) {
  double v = 0;
  if (!absl::SimpleAtod(text, &v)) {
    return LineError(field, absl::StrCat("\"", text, "\" is not a number"));
  }
  return v;
}

absl::StatusOr<int> Integer(absl::string_view text, const std::string& field) {
  absl::StatusOr<double> v = Number(text, field);
  if (!v.ok()) return v.status();
  if (std::trunc(*v) != *v || std::abs(*v) > 1e9) {
    return LineError(field, absl::StrCat("\"", text, "\" is not an integer"));
  }
  return static_cast<int>(*v);
}

// One item line: its fields into item (named "line N (item I)").
absl::Status ReadLine(const std::vector<absl::string_view>& fields, int line_number, int* index_out,
                      MissionItem* item) {
  const std::string line = absl::StrCat("line ", line_number);
  if (fields.size() != kFields) {
    return LineError(line, absl::StrCat(fields.size(), " fields, ", kFields,
                                        " expected (index current frame command p1 p2 p3 p4 "
                                        "lat lon alt autocontinue)"));
  }
  absl::StatusOr<int> index = Integer(fields[0], absl::StrCat(line, " column 1 (index)"));
  if (!index.ok()) return index.status();
  *index_out = *index;
  item->name = absl::StrCat(line, " (item ", *index, ")");
  absl::StatusOr<int> frame = Integer(fields[2], absl::StrCat(item->name, " column 3 (frame)"));
  if (!frame.ok()) return frame.status();
  item->frame = *frame;
  absl::StatusOr<int> command = Integer(fields[3], absl::StrCat(item->name, " column 4 (command)"));
  if (!command.ok()) return command.status();
  item->command = *command;
  for (int k = 0; k < 7; ++k) {
    item->param_fields[k] = absl::StrCat(item->name, " column ", kParam1Column + k);
    absl::StatusOr<double> p = Number(fields[kParam1Column - 1 + k], item->param_fields[k]);
    if (!p.ok()) return p.status();
    item->params[k] = *p;
  }
  return absl::OkStatus();
}

absl::Status ReadHome(const MissionItem& home, MissionHeader* header) {
  if (absl::Status s = CheckLatitude(home.params[4], home.param_fields[4]); !s.ok()) return s;
  if (absl::Status s = CheckLongitude(home.params[5], home.param_fields[5]); !s.ok()) return s;
  if (!std::isfinite(home.params[6])) {
    return LineError(home.param_fields[6], "home altitude is not finite");
  }
  if (home.params[4] == 0 && home.params[5] == 0) {
    return LineError(home.name, "home at latitude 0 and longitude 0: the home position is not set");
  }
  header->home_latitude_deg = home.params[4];
  header->home_longitude_deg = home.params[5];
  header->home_altitude_amsl_m = home.params[6];  // always AMSL, whatever its frame field says
  return absl::OkStatus();
}

}  // namespace

bool LooksLikeMpWaypoints(absl::string_view text) {
  return absl::StartsWith(absl::StripLeadingAsciiWhitespace(text), kMagic);
}

absl::StatusOr<planner::v1::PlanRequest> ReadMpWaypoints(absl::string_view text,
                                                         const std::string& request_id,
                                                         std::vector<std::string>* warnings) {
  const std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  MissionHeader header;
  header.request_id = request_id;
  header.items_field = "the item lines";
  std::vector<MissionItem> items;
  bool have_home = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line_number = static_cast<int>(i) + 1;
    const absl::string_view line = absl::StripAsciiWhitespace(lines[i]);  // also a CR
    if (i == 0) {
      const std::vector<absl::string_view> magic =
          absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
      if (magic.size() != 3 || magic[0] != "QGC" || magic[1] != "WPL" ||
          (magic[2] != "110" && magic[2] != "120")) {
        return LineError("line 1", absl::StrCat("\"", line, "\": QGC WPL 110 expected"));
      }
      continue;
    }
    if (line.empty()) continue;
    const std::vector<absl::string_view> fields =
        absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    MissionItem item;
    int index = 0;
    if (absl::Status s = ReadLine(fields, line_number, &index, &item); !s.ok()) return s;
    if (!have_home) {
      if (index != 0) {
        return LineError(item.name, "the first item must be item 0, the home position");
      }
      if (absl::Status s = ReadHome(item, &header); !s.ok()) return s;
      have_home = true;
      continue;
    }
    items.push_back(item);
  }
  if (!have_home) return LineError("the file", "no item lines: line 2 must be the home position");
  return BuildGeoRequest(header, items, warnings);
}

}  // namespace mspddp::client
