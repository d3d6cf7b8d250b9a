#include "server/geo.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace mspddp::server {
namespace {

absl::Status CheckRange(const char* what, double value_deg, double limit_deg) {
  if (std::isfinite(value_deg) && std::abs(value_deg) <= limit_deg) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(what, " must be in [-", limit_deg, ", ", limit_deg,
                                                 "] degrees, got ", value_deg));
}

}  // namespace

absl::Status CheckLatitude(double latitude_deg) { return CheckRange("latitude", latitude_deg, 90); }

absl::Status CheckLongitude(double longitude_deg) {
  return CheckRange("longitude", longitude_deg, 180);
}

double CompassToLocalHeadingDeg(double compass_deg) {
  double heading_deg = std::remainder(90.0 - compass_deg, 360.0);  // in [-180, 180]
  if (heading_deg <= -180.0) heading_deg += 360.0;
  return heading_deg;
}

double LocalToCompassHeadingDeg(double heading_deg) {
  double compass_deg = std::fmod(90.0 - heading_deg, 360.0);  // in (-360, 360)
  if (compass_deg < 0) compass_deg += 360.0;
  if (compass_deg >= 360.0) compass_deg -= 360.0;  // -1e-17 + 360 rounds to 360
  return compass_deg;
}

LocalFrame::LocalFrame(double home_latitude_deg, double home_longitude_deg, double home_height_m)
    : cartesian_(home_latitude_deg, home_longitude_deg, home_height_m) {}

EastNorthUp LocalFrame::ToEnu(double latitude_deg, double longitude_deg,
                              double height_above_home_m) const {
  EastNorthUp enu;
  cartesian_.Forward(latitude_deg, longitude_deg, cartesian_.HeightOrigin() + height_above_home_m,
                     enu.east_m, enu.north_m, enu.up_m);
  return enu;
}

LatLon LocalFrame::ToLatLon(double east_m, double north_m, double height_above_home_m) const {
  // The point with these east/north and the wanted height has some z: Newton on z, whose
  // derivative of the height is the cosine between home's normal and the point's, ~1 (at 100 km
  // 0.9999), so that each step gains ~8 digits.
  const double height_m = cartesian_.HeightOrigin() + height_above_home_m;
  double up_m = height_above_home_m;
  LatLon out;
  for (int step = 0; step < 8; ++step) {
    double h = 0;
    cartesian_.Reverse(east_m, north_m, up_m, out.latitude_deg, out.longitude_deg, h);
    const double error_m = height_m - h;
    if (!(std::abs(error_m) > 1e-9)) break;  // NaN too
    up_m += error_m;
  }
  return out;
}

}  // namespace mspddp::server
