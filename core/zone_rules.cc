#include "core/zone_rules.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/limits.h"

namespace mspddp {
namespace {

std::string ZoneName(const Mission& m, size_t i) {
  const std::string& name = m.zones[i].name;
  return absl::StrCat("zones[", i, "]", name.empty() ? "" : absl::StrCat(" ('", name, "')"));
}

// Whether zone i is well formed; its broken rules go to `c`.
bool CheckShape(const Zone& zone, size_t i, Checker* c) {
  bool ok = true;
  const int index = static_cast<int>(i);
  c->Scope("zones", index);
  ok &= c->NonNegative("margin_m", zone.margin_m, kMaxCoordinate_m);
  if (zone.shape == Zone::Shape::kCircle) {
    ok &= c->Bounded("circle.center.x_m", zone.center_m.x(), kMaxCoordinate_m);
    ok &= c->Bounded("circle.center.y_m", zone.center_m.y(), kMaxCoordinate_m);
    ok &= c->Positive("circle.radius_m", zone.radius_m, kMaxCoordinate_m, 0, "m");
  } else {
    for (size_t k = 0; k < zone.vertices_m.size(); ++k) {
      const std::string vertex = absl::StrCat("polygon.vertices[", k, "]");
      ok &= c->Bounded(vertex + ".x_m", zone.vertices_m[k].x(), kMaxCoordinate_m);
      ok &= c->Bounded(vertex + ".y_m", zone.vertices_m[k].y(), kMaxCoordinate_m);
    }
    if (zone.vertices_m.size() < 3) {
      c->Add("polygon.vertices",
             absl::StrCat("a polygon needs at least 3 vertices, got ", zone.vertices_m.size()));
      ok = false;
    } else if (ok && !IsSimplePolygon(zone.vertices_m)) {
      c->Add("polygon.vertices",
             "the polygon is not simple: its edges cross or overlap, a vertex repeats, or it has "
             "no area (list each vertex once, in order around the boundary)");
      ok = false;
    }
  }
  c->Scope("", 0);
  return ok;
}

// The rules the point `field` (a pose's request path) breaks against the zones.
void CheckPoint(const Mission& m, const std::string& field, const Pose2D& pose, Checker* c) {
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  std::vector<std::string> fences;
  bool in_a_fence = false;
  for (size_t i = 0; i < m.zones.size(); ++i) {
    const Zone& zone = m.zones[i];
    const double clearance = Clearance(zone, p);
    if (zone.inclusion) {
      fences.push_back(ZoneName(m, i));
      in_a_fence |= clearance >= zone.margin_m;
    } else if (clearance < 0.0) {
      c->Add(field, absl::StrCat("lies inside the exclusion zone ", ZoneName(m, i), ", ",
                                 -clearance, " m from its boundary"));
    } else if (clearance < zone.margin_m) {
      c->Add(field,
             absl::StrCat("lies within the ", zone.margin_m, " m margin of the exclusion zone ",
                          ZoneName(m, i), ": ", clearance, " m from its boundary"));
    }
  }
  if (!fences.empty() && !in_a_fence) {
    c->Add(field, absl::StrCat("lies outside every inclusion zone (", absl::StrJoin(fences, ", "),
                               ") by their margins"));
  }
}

}  // namespace

void CheckZones(const Mission& mission, Checker* c) {
  bool ok = true;
  for (size_t i = 0; i < mission.zones.size(); ++i) ok &= CheckShape(mission.zones[i], i, c);
  if (!ok || mission.zones.empty()) return;
  CheckPoint(mission, "start", mission.start, c);
  for (size_t i = 0; i < mission.waypoints.size(); ++i) {
    CheckPoint(mission, absl::StrCat("waypoints[", i, "].pose"), mission.waypoints[i], c);
  }
  CheckPoint(mission, "goal", mission.goal, c);
}

}  // namespace mspddp
