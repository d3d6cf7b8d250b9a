#include "client/mission_util.h"

#include <cmath>
#include <map>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace mspddp::client {
namespace {

constexpr double kEarthMeanRadiusM = 6371008.8;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;

absl::Status CheckAngle(double value_deg, double limit_deg, const char* what,
                        const std::string& field) {
  if (!std::isfinite(value_deg)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", what, " ", value_deg, " is not a finite number"));
  }
  if (std::abs(value_deg) > limit_deg) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": ", what, " ", value_deg, " out of range [-", limit_deg, ", ", limit_deg, "]"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckLatitude(double latitude_deg, const std::string& field) {
  return CheckAngle(latitude_deg, 90, "latitude", field);
}

absl::Status CheckLongitude(double longitude_deg, const std::string& field) {
  return CheckAngle(longitude_deg, 180, "longitude", field);
}

double BearingDeg(double from_latitude_deg, double from_longitude_deg, double to_latitude_deg,
                  double to_longitude_deg) {
  const double phi1 = from_latitude_deg * kRadPerDeg;
  const double phi2 = to_latitude_deg * kRadPerDeg;
  const double dlambda = (to_longitude_deg - from_longitude_deg) * kRadPerDeg;
  const double y = std::sin(dlambda) * std::cos(phi2);
  const double x =
      std::cos(phi1) * std::sin(phi2) - std::sin(phi1) * std::cos(phi2) * std::cos(dlambda);
  if (x == 0 && y == 0) return 0;
  const double bearing_deg = std::atan2(y, x) / kRadPerDeg;
  return bearing_deg < 0 ? bearing_deg + 360 : bearing_deg;
}

double DistanceM(double from_latitude_deg, double from_longitude_deg, double to_latitude_deg,
                 double to_longitude_deg) {
  const double phi1 = from_latitude_deg * kRadPerDeg;
  const double phi2 = to_latitude_deg * kRadPerDeg;
  const double dphi = phi2 - phi1;
  const double dlambda = (to_longitude_deg - from_longitude_deg) * kRadPerDeg;
  const double a = std::pow(std::sin(dphi / 2), 2) +
                   std::cos(phi1) * std::cos(phi2) * std::pow(std::sin(dlambda / 2), 2);
  return 2 * kEarthMeanRadiusM * std::asin(std::min(1.0, std::sqrt(a)));
}

std::string CommandName(int command) {
  static const std::map<int, const char*> kNames = {
      {16, "NAV_WAYPOINT"},
      {17, "NAV_LOITER_UNLIM"},
      {18, "NAV_LOITER_TURNS"},
      {19, "NAV_LOITER_TIME"},
      {20, "NAV_RETURN_TO_LAUNCH"},
      {21, "NAV_LAND"},
      {22, "NAV_TAKEOFF"},
      {31, "NAV_LOITER_TO_ALT"},
      {82, "NAV_SPLINE_WAYPOINT"},
      {84, "NAV_VTOL_TAKEOFF"},
      {85, "NAV_VTOL_LAND"},
      {93, "NAV_DELAY"},
      {112, "CONDITION_DELAY"},
      {177, "DO_JUMP"},
      {178, "DO_CHANGE_SPEED"},
      {183, "DO_SET_SERVO"},
      {189, "DO_LAND_START"},
      {201, "DO_SET_ROI"},
      {203, "DO_DIGICAM_CONTROL"},
      {205, "DO_MOUNT_CONTROL"},
      {206, "DO_SET_CAM_TRIGG_DIST"},
      {214, "DO_SET_CAM_TRIGG_INTERVAL"},
      {530, "SET_CAMERA_MODE"},
      {1000, "DO_GIMBAL_MANAGER_PITCHYAW"},
      {2000, "IMAGE_START_CAPTURE"},
      {2001, "IMAGE_STOP_CAPTURE"},
      {2500, "VIDEO_START_CAPTURE"},
      {2501, "VIDEO_STOP_CAPTURE"},
      {3000, "DO_VTOL_TRANSITION"},
  };
  const auto it = kNames.find(command);
  return it == kNames.end() ? "" : it->second;
}

}  // namespace mspddp::client
