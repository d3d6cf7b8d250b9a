#pragma once

// Picks the trajectory points a ground station's waypoint list keeps (client/export_plan.h):
// dense where the path turns, sparse on straights.
//
// The rule, walking along the trajectory from the last kept point K: the point before the
// current one is kept when, from K to the current point,
//   - the heading has turned by more than max_heading_change_deg (default 15), or
//   - a trajectory point in between lies farther than max_cross_track_m (default 2 m) from the
//     chord K-current (the straight line a vehicle flies between two waypoints), or
//   - the path is longer than max_spacing_m (default 200 m);
// and the first point, every segment's end (the mission's waypoints and the goal) and the last
// point are always kept; a point kept by the rules closer than min_spacing_m (default 5 m) before
// a segment's end is dropped again where the chord past it keeps max_cross_track_m. So on a
// circular arc of radius R the spacing is about R * max_heading_change (a 40 m turn: 10 m), on a
// straight max_spacing_m, and every trajectory point lies within max_cross_track_m of the waypoint
// polyline.
//
// Each kept point's acceptance radius is half the shorter of the chords to its neighbours
// (so that neighbouring acceptance circles do not overlap and none is skipped), clamped to
// [min_acceptance_radius_m, max_acceptance_radius_m] (default [1, 255] m: MAVLink's param 2 is
// written by many autopilots as a byte).

#include <vector>

#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

struct DensifyOptions {
  double max_heading_change_deg = 15.0;
  double max_cross_track_m = 2.0;
  double max_spacing_m = 200.0;
  double min_spacing_m = 5.0;
  double min_acceptance_radius_m = 1.0;
  double max_acceptance_radius_m = 255.0;
};

struct DensePoint {
  int index = 0;  // into the trajectory
  double acceptance_radius_m = 0;
};

// The kept points in trajectory order. must_keep: trajectory indices always kept (segment ends).
// Consecutive points at the same position (< 1 mm apart) count once.
std::vector<DensePoint> DensifyPath(const std::vector<planner::v1::TrajectoryPoint>& trajectory,
                                    const std::vector<int>& must_keep,
                                    const DensifyOptions& options = {});

// The trajectory indices where each segment of result ends (the point at the segments' summed
// durations, to 1 microsecond; the last point for the last segment).
std::vector<int> SegmentEndIndices(const planner::v1::PlanResult& result);

}  // namespace mspddp::client
