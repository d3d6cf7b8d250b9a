#pragma once

// Whether a solved plan keeps its zones: the least clearance of the flown path (every trajectory
// point and the chord to the next) from each zone's boundary, against the zone's margin. The
// solver constrains the nodes (and tightens where a chord comes closer, core/zone_solve.h); this
// is what tells the caller, whatever the solver did.

#include <optional>
#include <string>
#include <vector>

#include "core/dubins_airplane.h"
#include "core/planar_uav.h"
#include "core/result.h"
#include "core/zone.h"

namespace mspddp {

// How far past its margin a path may come and still count as keeping a zone: the augmented
// Lagrangian stops within 1e-6 m at the nodes, and a margin is a ground station's figure in metres.
inline constexpr double kZoneSlack_m = 1e-3;

// One zone's verdict: the fields of the proto's ZoneResult, and where the path comes closest.
struct ZoneVerdict {
  // Least clearance along the path (negative: on the wrong side). For inclusion zones, over the
  // chords this zone holds best of all inclusion zones (PX4's rule: inside at least one); a zone
  // that holds none reports its least clearance over the whole path.
  double min_clearance_m = 0.0;
  bool kept = true;
  // False for an inclusion zone that holds none of the path (another inclusion zone holds it).
  bool holds_path = true;
  double closest_time_s = 0.0;                          // when the path comes closest
  Eigen::Vector2d closest_m = Eigen::Vector2d::Zero();  // the chord's start there
};

// One verdict per zone (in their order) for the result's trajectory; empty for no zones or a
// result without a trajectory.
// For either model: the path's x and y are the states' first two components.
template <class Model>
std::vector<ZoneVerdict> JudgeZones(const std::vector<Zone>& zones, const Result<Model>& result);
extern template std::vector<ZoneVerdict> JudgeZones(const std::vector<Zone>&,
                                                    const Result<PlanarUav>&);
extern template std::vector<ZoneVerdict> JudgeZones(const std::vector<Zone>&,
                                                    const Result<DubinsAirplane>&);

// The first zone not kept, said for a message: "zones[1] ('pad') crossed: clearance -2.3 m
// (margin 5 m) at t = 12.4 s, (x, y) = (30.1, 4.2) m", with how many more; nullopt when all are
// kept.
std::optional<std::string> FirstBreach(const std::vector<Zone>& zones,
                                       const std::vector<ZoneVerdict>& verdicts);

}  // namespace mspddp
