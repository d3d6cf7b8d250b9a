// QGroundControl's geoFence (polygons and circles, each with its inclusion flag) as zones, and
// the rally points, which the planner does not use.

#include <cmath>

#include "absl/strings/str_cat.h"
#include "client/json_fields.h"
#include "client/mission_util.h"
#include "client/qgc_plan.h"
#include "nlohmann/json.hpp"

namespace mspddp::client {
namespace {

using nlohmann::json;
using planner::v1::GeoPose;

// [lat, lon] (QGroundControl writes fence points without altitude; a third entry is ignored).
absl::StatusOr<GeoPose> ReadLatLon(const json& point, const std::string& field) {
  if (absl::Status s = JsonArraySize(point, field, 2, 3); !s.ok()) return s;
  absl::StatusOr<double> lat = JsonNumber(point[0], field + "[0]", true);
  if (!lat.ok()) return lat.status();
  absl::StatusOr<double> lon = JsonNumber(point[1], field + "[1]", true);
  if (!lon.ok()) return lon.status();
  if (absl::Status s = CheckLatitude(*lat, field + "[0]"); !s.ok()) return s;
  if (absl::Status s = CheckLongitude(*lon, field + "[1]"); !s.ok()) return s;
  GeoPose g;
  g.set_latitude_deg(*lat);
  g.set_longitude_deg(*lon);
  return g;
}

// The inclusion flag; missing: true (QGroundControl's default for a new fence).
absl::StatusOr<bool> ReadInclusion(const json& j, const std::string& name) {
  const json* inclusion = Member(j, "inclusion");
  if (inclusion == nullptr) return true;
  if (!inclusion->is_boolean()) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ".inclusion: true or false expected, found ", inclusion->type_name()));
  }
  return inclusion->get<bool>();
}

absl::Status ReadPolygon(const json& j, const std::string& name, planner::v1::Zone* zone) {
  const json* vertices = Member(j, "polygon");
  const std::string field = name + ".polygon";
  if (vertices == nullptr) return absl::InvalidArgumentError(field + ": missing");
  if (absl::Status s = JsonArraySize(*vertices, field, 0, SIZE_MAX); !s.ok()) return s;
  planner::v1::Polygon* polygon = zone->mutable_polygon();
  for (size_t k = 0; k < vertices->size(); ++k) {
    absl::StatusOr<GeoPose> v = ReadLatLon((*vertices)[k], absl::StrCat(field, "[", k, "]"));
    if (!v.ok()) return v.status();
    *polygon->add_vertices_geo() = *v;
  }
  // A closed ring (the last vertex repeating the first) is the same polygon.
  const int n = polygon->vertices_geo_size();
  if (n > 1 &&
      polygon->vertices_geo(0).latitude_deg() == polygon->vertices_geo(n - 1).latitude_deg() &&
      polygon->vertices_geo(0).longitude_deg() == polygon->vertices_geo(n - 1).longitude_deg()) {
    polygon->mutable_vertices_geo()->RemoveLast();
  }
  if (polygon->vertices_geo_size() < 3) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", polygon->vertices_geo_size(),
                                                   " vertices: a polygon needs at least 3"));
  }
  absl::StatusOr<bool> inclusion = ReadInclusion(j, name);
  if (!inclusion.ok()) return inclusion.status();
  zone->set_inclusion(*inclusion);
  return absl::OkStatus();
}

absl::Status ReadCircle(const json& j, const std::string& name, planner::v1::Zone* zone) {
  const json* circle = Member(j, "circle");
  const std::string field = name + ".circle";
  if (circle == nullptr || !circle->is_object()) {
    return absl::InvalidArgumentError(field + ": missing");
  }
  const json* center = Member(*circle, "center");
  if (center == nullptr) return absl::InvalidArgumentError(field + ".center: missing");
  absl::StatusOr<GeoPose> c = ReadLatLon(*center, field + ".center");
  if (!c.ok()) return c.status();
  const json* radius = Member(*circle, "radius");
  if (radius == nullptr) return absl::InvalidArgumentError(field + ".radius: missing");
  absl::StatusOr<double> r = JsonNumber(*radius, field + ".radius", false);
  if (!r.ok()) return r.status();
  if (!std::isfinite(*r) || *r <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".radius: ", *r, " m: must be > 0"));
  }
  *zone->mutable_circle()->mutable_center_geo() = *c;
  zone->mutable_circle()->set_radius_m(*r);
  absl::StatusOr<bool> inclusion = ReadInclusion(j, name);
  if (!inclusion.ok()) return inclusion.status();
  zone->set_inclusion(*inclusion);
  return absl::OkStatus();
}

// Each entry of geoFence.<key> as a zone named "geoFence.<key>[i]".
template <typename ReadShape>
absl::Status ReadShapes(const json& fence, const char* key, ReadShape read,
                        planner::v1::PlanRequest* request) {
  const json* shapes = Member(fence, key);
  if (shapes == nullptr || shapes->is_null()) return absl::OkStatus();
  const std::string field = absl::StrCat("geoFence.", key);
  if (absl::Status s = JsonArraySize(*shapes, field, 0, SIZE_MAX); !s.ok()) return s;
  for (size_t i = 0; i < shapes->size(); ++i) {
    planner::v1::Zone* zone = request->add_zones();
    zone->set_name(absl::StrCat(field, "[", i, "]"));
    if (absl::Status s = read((*shapes)[i], zone->name(), zone); !s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ReadQgcFence(const json& plan, planner::v1::PlanRequest* request,
                          std::vector<std::string>* warnings) {
  if (const json* fence = Member(plan, "geoFence"); fence != nullptr && fence->is_object()) {
    if (absl::Status s = ReadShapes(*fence, "polygons", ReadPolygon, request); !s.ok()) return s;
    if (absl::Status s = ReadShapes(*fence, "circles", ReadCircle, request); !s.ok()) return s;
  }
  const json* rally = Member(plan, "rallyPoints");
  const json* points = rally != nullptr ? Member(*rally, "points") : nullptr;
  if (points != nullptr && points->is_array() && !points->empty()) {
    warnings->push_back(absl::StrCat("ignored ", points->size(), " rally point",
                                     points->size() == 1 ? "" : "s",
                                     " (rallyPoints.points): the planner plans the mission only"));
  }
  return absl::OkStatus();
}

}  // namespace mspddp::client
