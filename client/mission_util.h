#pragma once

// Small helpers of the mission-file readers: coordinate checks, bearings, MAV_CMD names.

#include <string>

#include "absl/status/status.h"

namespace mspddp::client {

// Finite and in [-90, 90] / [-180, 180]; errors name the field ("latitude 95 out of range").
absl::Status CheckLatitude(double latitude_deg, const std::string& field);
absl::Status CheckLongitude(double longitude_deg, const std::string& field);

// The initial great-circle bearing from the first point to the second, compass degrees in
// [0, 360) (0 = north, clockwise); 0 for one point.
double BearingDeg(double from_latitude_deg, double from_longitude_deg, double to_latitude_deg,
                  double to_longitude_deg);

// The great-circle distance on a sphere of the Earth's mean radius, metres (good to ~0.5 %).
double DistanceM(double from_latitude_deg, double from_longitude_deg, double to_latitude_deg,
                 double to_longitude_deg);

// A MAV_CMD's name for messages ("NAV_WAYPOINT", "DO_CHANGE_SPEED"); "" where not known.
std::string CommandName(int command);

}  // namespace mspddp::client
