#pragma once

// Geodesy for geographic requests, with GeographicLib: WGS84 latitude/longitude and the local
// plane tangent at home (LocalCartesian at home: x east, y north, z up along home's ellipsoid
// normal), and compass headings. Knows neither the core nor the wire types (server/convert.cc
// maps those).
//
// The planner is planar. A point's local x/y are the east and north LocalCartesian gives the
// point at its own height; its z (which sags below the plane, ~7.8 m at 10 km from home) is not
// used: the altitude the planner carries is the height difference to home instead.

#include "GeographicLib/LocalCartesian.hpp"
#include "absl/status/status.h"

namespace mspddp::server {

// WGS84 latitude in [-90, 90], longitude in [-180, 180] degrees; InvalidArgument saying the range
// and the value otherwise (NaN included).
absl::Status CheckLatitude(double latitude_deg);
absl::Status CheckLongitude(double longitude_deg);

// A compass heading (0 = north, clockwise) as the local frame's (0 = +x = east,
// counter-clockwise): 90 - compass, wrapped to (-180, 180].
double CompassToLocalHeadingDeg(double compass_deg);
// The local frame's heading as a compass heading: 90 - heading, wrapped to [0, 360).
double LocalToCompassHeadingDeg(double heading_deg);

struct EastNorthUp {
  double east_m = 0;
  double north_m = 0;
  double up_m = 0;  // LocalCartesian's z: along home's normal, not the height above home
};

struct LatLon {
  double latitude_deg = 0;
  double longitude_deg = 0;
};

class LocalFrame {
 public:
  // Home at its ellipsoidal height home_height_m (the AMSL altitude stands in for it: there is no
  // geoid model). Total: out of range values give NaN conversions (check them first).
  LocalFrame(double home_latitude_deg, double home_longitude_deg, double home_height_m);

  // The point at latitude/longitude, height_above_home_m above home's height.
  EastNorthUp ToEnu(double latitude_deg, double longitude_deg, double height_above_home_m) const;

  // The inverse of ToEnu's east and north: the point height_above_home_m above home's height
  // whose east/north are (east_m, north_m) (its z is found, a few Newton steps).
  LatLon ToLatLon(double east_m, double north_m, double height_above_home_m) const;

 private:
  GeographicLib::LocalCartesian cartesian_;
};

}  // namespace mspddp::server
