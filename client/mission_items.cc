#include "client/mission_items.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/mission_altitude.h"
#include "client/mission_util.h"

namespace mspddp::client {
namespace {

using planner::v1::GeoPose;
using planner::v1::PlanRequest;

// More skipped items than this: the warning names these and counts the rest.
constexpr size_t kMaxSkippedNamed = 8;
// Points closer than this are one point for the first leg's bearing.
constexpr double kSamePointM = 1.0;

// A point of the plan as read: its altitude still in the reference the file gives it.
struct Point {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double altitude_m = 0;
  bool amsl = false;              // altitude_m above mean sea level, else above home
  double yaw_deg = std::nan("");  // compass; NaN: none given
  double acceptance_radius_m = 0;
};

std::string CommandText(int command) {
  const std::string name = CommandName(command);
  return name.empty() ? absl::StrCat(command) : absl::StrCat(command, " (", name, ")");
}

absl::Status Refuse(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

// The item's position, altitude and yaw. position_optional (TAKEOFF, LAND): latitude and
// longitude both 0 or both NaN mean "none" (ArduPilot's); *has_position says which.
absl::StatusOr<Point> ReadPoint(const MissionItem& item, const MissionHeader& header,
                                bool position_optional, bool* has_position) {
  Point p;
  p.latitude_deg = item.params[4];
  p.longitude_deg = item.params[5];
  const bool zero = p.latitude_deg == 0 && p.longitude_deg == 0;
  const bool none = std::isnan(p.latitude_deg) && std::isnan(p.longitude_deg);
  *has_position = !(zero || none);
  if (*has_position || !position_optional) {
    if (absl::Status s = CheckLatitude(p.latitude_deg, item.param_fields[4]); !s.ok()) return s;
    if (absl::Status s = CheckLongitude(p.longitude_deg, item.param_fields[5]); !s.ok()) return s;
    if (zero) return Refuse(item.name, "latitude 0 and longitude 0: the position is not set");
  }
  p.altitude_m = item.params[6];
  if (!std::isfinite(p.altitude_m)) {
    return Refuse(item.param_fields[6], absl::StrCat("altitude ", p.altitude_m, " is not finite"));
  }
  absl::StatusOr<bool> amsl = AltitudeIsAmsl(item, header);
  if (!amsl.ok()) return amsl.status();
  p.amsl = *amsl;
  p.yaw_deg = item.params[3];
  if (std::isinf(p.yaw_deg)) return Refuse(item.param_fields[3], "yaw is infinite");
  return p;
}

std::string SkippedWarning(const std::vector<std::string>& skipped) {
  std::vector<std::string> named(skipped.begin(),
                                 skipped.begin() + std::min(skipped.size(), kMaxSkippedNamed));
  std::string more;
  if (skipped.size() > kMaxSkippedNamed) {
    more = absl::StrCat(" and ", skipped.size() - kMaxSkippedNamed, " more");
  }
  return absl::StrCat(
      "skipped ", skipped.size(), " mission item", skipped.size() == 1 ? "" : "s",
      " (DO_/camera commands, which the planner does not fly): ", absl::StrJoin(named, ", "), more);
}

GeoPose ToGeoPose(const Point& p, double heading_deg, bool amsl, double home_amsl_m) {
  GeoPose g;
  g.set_latitude_deg(p.latitude_deg);
  g.set_longitude_deg(p.longitude_deg);
  // One reference for the request: AMSL = above home + home's AMSL altitude.
  const double above_home_m = p.amsl ? p.altitude_m - home_amsl_m : p.altitude_m;
  g.set_altitude_m(amsl ? above_home_m + home_amsl_m : above_home_m);
  g.set_heading_deg(heading_deg);
  return g;
}

}  // namespace

absl::StatusOr<PlanRequest> BuildGeoRequest(const MissionHeader& header,
                                            const std::vector<MissionItem>& items,
                                            std::vector<std::string>* warnings) {
  Point home;
  home.latitude_deg = header.home_latitude_deg;
  home.longitude_deg = header.home_longitude_deg;
  absl::optional<Point> start, goal;
  std::vector<Point> waypoints;
  std::vector<std::string> skipped;
  const MissionItem* last_item = nullptr;  // the LAND or RTL that ends the mission
  for (const MissionItem& item : items) {
    const int cmd = item.command;
    if (cmd > kCmdNavLast || cmd == kCmdNavDelay) {
      skipped.push_back(absl::StrCat(item.name, " ", CommandText(cmd)));
      continue;
    }
    if (last_item != nullptr) {
      return Refuse(item.name, absl::StrCat("command ", CommandText(cmd), " after the ",
                                            CommandName(last_item->command), " at ",
                                            last_item->name, ": the plan ends there"));
    }
    bool has_position = true;
    if (cmd == kCmdNavWaypoint || cmd == kCmdNavSplineWaypoint) {
      absl::StatusOr<Point> p = ReadPoint(item, header, false, &has_position);
      if (!p.ok()) return p.status();
      const double radius_m = item.params[1];
      if (radius_m < 0 || std::isinf(radius_m)) {
        return Refuse(item.param_fields[1],
                      absl::StrCat("acceptance radius ", radius_m, " m: must be >= 0 and finite"));
      }
      p->acceptance_radius_m = std::isnan(radius_m) ? 0 : radius_m;
      waypoints.push_back(*p);
    } else if (cmd == kCmdNavTakeoff || cmd == kCmdNavVtolTakeoff) {
      if (start.has_value() || !waypoints.empty()) {
        return Refuse(item.name, absl::StrCat(CommandName(cmd),
                                              " after the first item: only a first takeoff is "
                                              "supported"));
      }
      absl::StatusOr<Point> p = ReadPoint(item, header, true, &has_position);
      if (!p.ok()) return p.status();
      if (!has_position) p->latitude_deg = home.latitude_deg, p->longitude_deg = home.longitude_deg;
      start = *p;
    } else if (cmd == kCmdNavLand || cmd == kCmdNavVtolLand) {
      absl::StatusOr<Point> p = ReadPoint(item, header, true, &has_position);
      if (!p.ok()) return p.status();
      if (!has_position) {  // lands where it is: at the last waypoint
        if (waypoints.empty())
          return Refuse(item.name, "a LAND without a position needs a waypoint before it");
        p->latitude_deg = waypoints.back().latitude_deg;
        p->longitude_deg = waypoints.back().longitude_deg;
        waypoints.pop_back();
      }
      goal = *p;
      last_item = &item;
    } else if (cmd == kCmdNavReturnToLaunch) {
      Point p = home;  // back over home, at the altitude it flies in at
      const Point& before = waypoints.empty() ? start.value_or(home) : waypoints.back();
      p.altitude_m = before.altitude_m;
      p.amsl = before.amsl;
      goal = p;
      last_item = &item;
    } else {
      return Refuse(item.name, absl::StrCat("command ", CommandText(cmd),
                                            " is not supported: the planner flies waypoints, "
                                            "takeoff, land and return to launch"));
    }
  }
  if (!goal.has_value()) {
    if (waypoints.empty()) {
      return Refuse(header.items_field,
                    "no NAV_WAYPOINT, LAND or RTL item: a plan needs at least a goal");
    }
    goal = waypoints.back();
    waypoints.pop_back();
  }
  // Without a takeoff: from home at home's altitude, which either reference can state.
  const bool start_counts = start.has_value();
  if (!start.has_value()) start = home;
  if (waypoints.empty() && DistanceM(start->latitude_deg, start->longitude_deg, goal->latitude_deg,
                                     goal->longitude_deg) <= kSamePointM) {
    return Refuse(header.items_field,
                  "the goal is where the plan starts and there is no waypoint between: nothing "
                  "to plan");
  }
  if (!skipped.empty()) warnings->push_back(SkippedWarning(skipped));

  bool all_amsl = (start->amsl || !start_counts) && goal->amsl;
  for (const Point& w : waypoints) all_amsl = all_amsl && w.amsl;
  const double home_amsl_m = header.home_altitude_amsl_m;

  PlanRequest request;
  request.set_request_id(header.request_id);
  GeoPose* origin = request.mutable_home();
  origin->set_latitude_deg(home.latitude_deg);
  origin->set_longitude_deg(home.longitude_deg);
  origin->set_altitude_m(home_amsl_m);
  request.set_altitude_reference(all_amsl ? planner::v1::ALTITUDE_REFERENCE_AMSL
                                          : planner::v1::ALTITUDE_REFERENCE_HOME);
  // Headings not given: the bearing of the first leg (start) and of the last (goal).
  // The first point off the start (a waypoint may sit on it) sets the first leg.
  const Point* first_next = &*goal;
  for (const Point& w : waypoints) {
    if (DistanceM(start->latitude_deg, start->longitude_deg, w.latitude_deg, w.longitude_deg) >
        kSamePointM) {
      first_next = &w;
      break;
    }
  }
  const Point& last_before = waypoints.empty() ? *start : waypoints.back();
  const double start_heading_deg =
      std::isnan(start->yaw_deg) ? BearingDeg(start->latitude_deg, start->longitude_deg,
                                              first_next->latitude_deg, first_next->longitude_deg)
                                 : start->yaw_deg;
  const double goal_heading_deg =
      std::isnan(goal->yaw_deg) ? BearingDeg(last_before.latitude_deg, last_before.longitude_deg,
                                             goal->latitude_deg, goal->longitude_deg)
                                : goal->yaw_deg;
  *request.mutable_start_geo() = ToGeoPose(*start, start_heading_deg, all_amsl, home_amsl_m);
  for (const Point& w : waypoints) {
    planner::v1::Waypoint* out = request.add_waypoints();
    const bool free = std::isnan(w.yaw_deg);
    *out->mutable_geo_pose() = ToGeoPose(w, free ? 0 : w.yaw_deg, all_amsl, home_amsl_m);
    out->set_heading_free(free);
    out->set_acceptance_radius_m(w.acceptance_radius_m);
  }
  *request.mutable_goal_geo() = ToGeoPose(*goal, goal_heading_deg, all_amsl, home_amsl_m);
  request.set_goal_acceptance_radius_m(goal->acceptance_radius_m);
  if (header.cruise_speed_m_s.has_value()) {
    request.mutable_vehicle()->set_speed_m_s(*header.cruise_speed_m_s);
  }
  return request;
}

}  // namespace mspddp::client
