#include "core/zone_clear.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mspddp {
namespace {

using Eigen::Vector2d;

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double Offset(const Zone& zone, double inflate_m) { return zone.margin_m + inflate_m; }

// Even-odd rule: either winding.
bool InsidePolygon(const std::vector<Vector2d>& v, const Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > p.y()) != (v[j].y() > p.y()) &&
        p.x() < v[j].x() + (p.y() - v[j].y()) * (v[i].x() - v[j].x()) / (v[i].y() - v[j].y())) {
      inside = !inside;
    }
  }
  return inside;
}

// Whether the segments ab and cd share a point (touching counts).
bool SegmentsMeet(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  return PointSegmentDistance(c, a, b) == 0.0 || PointSegmentDistance(d, a, b) == 0.0 ||
         PointSegmentDistance(a, c, d) == 0.0 || PointSegmentDistance(b, c, d) == 0.0;
}

double SegmentSegmentDistance(const Vector2d& a, const Vector2d& b, const Vector2d& c,
                              const Vector2d& d) {
  if (SegmentsMeet(a, b, c, d)) return 0.0;
  return std::min({PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d),
                   PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)});
}

// The least distance from the segment ab to a circle's boundary.
double SegmentBoundaryDistance(const Zone& zone, const Vector2d& a, const Vector2d& b) {
  const double near_m = PointSegmentDistance(zone.center_m, a, b);
  const double far_m = std::max((a - zone.center_m).norm(), (b - zone.center_m).norm());
  if (near_m >= zone.radius_m) return near_m - zone.radius_m;
  if (far_m <= zone.radius_m) return zone.radius_m - far_m;
  return 0.0;
}

// Whether the whole segment keeps to the zone's side by offset_m: it stays offset_m from the
// boundary without touching it, on the right side. Polygons: bounding boxes apart by more than
// the offset settle it; else edge by edge, stopping at the first too close.
bool SegmentOnSide(const Zone& zone, const Vector2d& a, const Vector2d& b, double offset_m) {
  const double need_m = std::max(offset_m - kZoneTolerance_m, 0.0);
  const Vector2d seg_lo = a.cwiseMin(b), seg_hi = a.cwiseMax(b);
  if (zone.shape == Zone::Shape::kCircle) {
    // The circle's box apart from the segment's by more than the offset (and rounding): outside.
    const double apart_m = need_m + 1e-9;
    if (((seg_lo - zone.center_m).array() > zone.radius_m + apart_m).any() ||
        ((zone.center_m - seg_hi).array() > zone.radius_m + apart_m).any()) {
      return !zone.inclusion;
    }
    const double distance_m = SegmentBoundaryDistance(zone, a, b);
    if (!(distance_m > 0.0) || distance_m < need_m) return false;
    return (ShapeSignedDistance(zone, a) > 0.0) != zone.inclusion;
  }
  const std::vector<Vector2d>& v = zone.vertices_m;
  Vector2d lo = v[0], hi = v[0];
  for (const Vector2d& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (((seg_lo - hi).array() > need_m).any() || ((lo - seg_hi).array() > need_m).any()) {
    return !zone.inclusion;  // apart: outside
  }
  const double apart_m = need_m + 1e-9;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    // An edge whose box is apart from the segment's by more than the offset is far enough.
    if (((seg_lo - v[i].cwiseMax(v[j])).array() > apart_m).any() ||
        ((v[i].cwiseMin(v[j]) - seg_hi).array() > apart_m).any()) {
      continue;
    }
    const double distance_m = SegmentSegmentDistance(a, b, v[j], v[i]);
    if (!(distance_m > 0.0) || distance_m < need_m) return false;
  }
  return InsidePolygon(v, a) == zone.inclusion;
}

// Parameters t in (0, 1) where a + t (b - a) meets the circle of radius_m about c.
void LineCircle(const Vector2d& a, const Vector2d& b, const Vector2d& c, double radius_m,
                std::vector<double>* ts) {
  const Vector2d d = b - a, f = a - c;
  const double qa = d.squaredNorm(), qb = 2.0 * f.dot(d),
               qc = f.squaredNorm() - radius_m * radius_m;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (!(qa > 0.0) || disc < 0.0) return;
  for (double sign : {-1.0, 1.0}) ts->push_back((-qb + sign * std::sqrt(disc)) / (2.0 * qa));
}

// Parameter t where a + t (b - a) crosses the segment cd, if it does.
void LineSegment(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d,
                 std::vector<double>* ts) {
  const Vector2d r = b - a, s = d - c;
  const double denom = Cross(r, s);
  if (denom == 0.0) return;
  const double u = Cross(c - a, r) / denom;
  if (u >= 0.0 && u <= 1.0) ts->push_back(Cross(c - a, s) / denom);
}

// Where along ab the fence's side can change: the crossings of its inflated boundary.
void FenceBreaks(const Zone& zone, const Vector2d& a, const Vector2d& b, double offset_m,
                 std::vector<double>* ts) {
  if (zone.shape == Zone::Shape::kCircle) {
    LineCircle(a, b, zone.center_m, zone.radius_m - offset_m, ts);
    return;
  }
  const std::vector<Vector2d>& v = zone.vertices_m;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const Vector2d edge = v[i] - v[j];
    const Vector2d normal = Vector2d(edge.y(), -edge.x()).normalized() * offset_m;
    LineSegment(a, b, v[j], v[i], ts);
    LineSegment(a, b, v[j] + normal, v[i] + normal, ts);
    LineSegment(a, b, v[j] - normal, v[i] - normal, ts);
    LineCircle(a, b, v[i], offset_m, ts);
  }
}

bool InsideSomeFence(const std::vector<Zone>& zones, const Vector2d& p, double inflate_m) {
  for (const Zone& zone : zones) {
    if (zone.inclusion &&
        -ShapeSignedDistance(zone, p) >= Offset(zone, inflate_m) - kZoneTolerance_m) {
      return true;
    }
  }
  return false;
}

// The fence part of SegmentClear: every point of ab inside some inclusion zone (true without any).
bool InsideTheFences(const std::vector<Zone>& zones, const Vector2d& a, const Vector2d& b,
                     double inflate_m) {
  int fences = 0;
  for (const Zone& zone : zones) {
    if (!zone.inclusion) continue;
    ++fences;
    if (SegmentOnSide(zone, a, b, Offset(zone, inflate_m))) return true;
  }
  if (fences <= 1) return fences == 0;
  // Across several fences: the fences' side is constant between their boundaries' crossings.
  std::vector<double> ts = {0.0, 1.0};
  for (const Zone& zone : zones) {
    if (zone.inclusion) FenceBreaks(zone, a, b, Offset(zone, inflate_m), &ts);
  }
  std::sort(ts.begin(), ts.end());
  ts.erase(std::remove_if(ts.begin(), ts.end(), [](double t) { return !(t >= 0.0 && t <= 1.0); }),
           ts.end());
  for (size_t k = 0; k < ts.size(); ++k) {
    if (!InsideSomeFence(zones, a + ts[k] * (b - a), inflate_m)) return false;
    if (k + 1 < ts.size() &&
        !InsideSomeFence(zones, a + 0.5 * (ts[k] + ts[k + 1]) * (b - a), inflate_m)) {
      return false;
    }
  }
  return true;
}

}  // namespace

double PointSegmentDistance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double ShapeSignedDistance(const Zone& zone, const Vector2d& p) {
  if (zone.shape == Zone::Shape::kCircle) return (p - zone.center_m).norm() - zone.radius_m;
  const std::vector<Vector2d>& v = zone.vertices_m;
  double least_m = std::numeric_limits<double>::infinity();
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    least_m = std::min(least_m, PointSegmentDistance(p, v[j], v[i]));
  }
  return InsidePolygon(v, p) ? -least_m : least_m;
}

bool PointClear(const std::vector<Zone>& zones, const Vector2d& p, double inflate_m) {
  bool fenced = false;
  for (const Zone& zone : zones) {
    fenced = fenced || zone.inclusion;
    if (!zone.inclusion &&
        ShapeSignedDistance(zone, p) < Offset(zone, inflate_m) - kZoneTolerance_m) {
      return false;
    }
  }
  return !fenced || InsideSomeFence(zones, p, inflate_m);
}

bool SegmentClear(const std::vector<Zone>& zones, const Vector2d& a, const Vector2d& b,
                  double inflate_m) {
  for (const Zone& zone : zones) {
    if (!zone.inclusion && !SegmentOnSide(zone, a, b, Offset(zone, inflate_m))) return false;
  }
  return InsideTheFences(zones, a, b, inflate_m);
}

bool PolylineClear(const std::vector<Zone>& zones, const std::vector<Vector2d>& points,
                   double inflate_m) {
  if (points.size() < 2) return points.empty() || PointClear(zones, points[0], inflate_m);
  Vector2d lo = points[0], hi = points[0];
  for (const Vector2d& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  bool fenced = false;
  for (const Zone& zone : zones) {
    fenced = fenced || zone.inclusion;
    if (zone.inclusion) continue;
    // The zone's box, grown by what SegmentOnSide asks of a chord: apart from the polyline's box,
    // every chord is clear of it (the chords cover the points too).
    Vector2d zone_lo, zone_hi;
    if (zone.shape == Zone::Shape::kCircle) {
      zone_lo = zone.center_m.array() - zone.radius_m;
      zone_hi = zone.center_m.array() + zone.radius_m;
    } else {
      zone_lo = zone_hi = zone.vertices_m[0];
      for (const Vector2d& v : zone.vertices_m)
        zone_lo = zone_lo.cwiseMin(v), zone_hi = zone_hi.cwiseMax(v);
    }
    const double need_m = std::max(Offset(zone, inflate_m) - kZoneTolerance_m, 0.0) + 1e-9;
    if (((lo - zone_hi).array() > need_m).any() || ((zone_lo - hi).array() > need_m).any()) {
      continue;
    }
    for (size_t k = 1; k < points.size(); ++k) {
      if (!SegmentOnSide(zone, points[k - 1], points[k], Offset(zone, inflate_m))) return false;
    }
  }
  for (size_t k = 1; fenced && k < points.size(); ++k) {
    if (!InsideTheFences(zones, points[k - 1], points[k], inflate_m)) return false;
  }
  return true;
}

}  // namespace mspddp
