#include "core/zone_verdict.h"

#include <algorithm>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace mspddp {
namespace {

using Vec = Eigen::Vector2d;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

void Record(double clearance_m, double t_s, const Vec& at, ZoneVerdict* v) {
  if (clearance_m < v->min_clearance_m) {
    v->min_clearance_m = clearance_m;
    v->closest_time_s = t_s;
    v->closest_m = at;
  }
}

// The union of the inclusion zones over one chord, beyond their margins: the best single zone's
// chord clearance where one holds the whole chord, else (a chord passing from one fence into an
// overlapping one, or leaving them) the least over sampled points of the best zone there.
double UnionChordClearance(const std::vector<const Zone*>& fences, const Vec& a, const Vec& b,
                           size_t* holder) {
  double best = -kInfinity;
  for (size_t i = 0; i < fences.size(); ++i) {
    const double c = ChordClearance(*fences[i], a, b) - fences[i]->margin_m;
    if (c > best) best = c, *holder = i;
  }
  if (best >= 0.0 || fences.size() == 1) return best;
  constexpr int kSamples = 16;
  double least = kInfinity;
  for (int s = 0; s <= kSamples; ++s) {
    const Vec p = a + (b - a) * (static_cast<double>(s) / kSamples);
    double here = -kInfinity;
    for (const Zone* fence : fences) here = std::max(here, Clearance(*fence, p) - fence->margin_m);
    least = std::min(least, here);
  }
  return std::min(least, 0.0);
}

// A zone's bounding box: a circle's, or its vertices'.
struct Box {
  Vec lo, hi;
};
Box BoxOf(const Zone& zone) {
  if (zone.shape == Zone::Shape::kCircle) {
    return {zone.center_m.array() - zone.radius_m, zone.center_m.array() + zone.radius_m};
  }
  Box box{zone.vertices_m[0], zone.vertices_m[0]};
  for (const Vec& v : zone.vertices_m) box.lo = box.lo.cwiseMin(v), box.hi = box.hi.cwiseMax(v);
  return box;
}

// The distance between the chord ab's box and `box`: where it is positive, the chord is outside
// the zone and its clearance at least this.
double BoxGap(const Vec& a, const Vec& b, const Box& box) {
  const Vec gap = (box.lo - a.cwiseMax(b)).cwiseMax(a.cwiseMin(b) - box.hi).cwiseMax(0.0);
  return gap.norm();
}

}  // namespace

template <class Model>
std::vector<ZoneVerdict> JudgeZones(const std::vector<Zone>& zones, const Result<Model>& result) {
  const size_t points = std::min(result.states.size(), result.times_s.size());
  if (zones.empty() || points == 0) return {};
  std::vector<ZoneVerdict> verdicts(zones.size());
  std::vector<const Zone*> fences;
  std::vector<size_t> fence_index;
  for (size_t z = 0; z < zones.size(); ++z) {
    verdicts[z].min_clearance_m = kInfinity;
    if (zones[z].inclusion) fences.push_back(&zones[z]), fence_index.push_back(z);
  }
  std::vector<Box> boxes;
  for (const Zone& zone : zones) boxes.push_back(BoxOf(zone));
  std::vector<bool> holds(zones.size(), false);
  double union_least = kInfinity;
  for (size_t i = 0; i < points; ++i) {
    const Vec a = result.states[i].template head<2>();
    const Vec b = result.states[std::min(i + 1, points - 1)].template head<2>();
    const double t_s = result.times_s[i];
    for (size_t z = 0; z < zones.size(); ++z) {
      if (zones[z].inclusion) continue;
      // A chord whose box is farther off than the least clearance so far cannot lower it.
      const double gap_m = BoxGap(a, b, boxes[z]);
      if (gap_m > 0.0 && gap_m > verdicts[z].min_clearance_m + 1e-9) continue;
      Record(ChordClearance(zones[z], a, b), t_s, a, &verdicts[z]);
    }
    if (fences.empty()) continue;
    size_t holder = 0;
    const double c = UnionChordClearance(fences, a, b, &holder);
    union_least = std::min(union_least, c);
    const size_t z = fence_index[holder];
    holds[z] = true;
    Record(c + zones[z].margin_m, t_s, a, &verdicts[z]);
  }
  for (size_t z = 0; z < zones.size(); ++z) {
    ZoneVerdict& v = verdicts[z];
    if (!zones[z].inclusion) {
      v.kept = v.min_clearance_m >= zones[z].margin_m - kZoneSlack_m;
      continue;
    }
    v.kept = union_least >= -kZoneSlack_m;
    v.holds_path = holds[z];
    if (holds[z]) continue;
    for (size_t i = 0; i < points; ++i) {  // holding no chord: its own least over the path
      const Vec a = result.states[i].template head<2>();
      const Vec b = result.states[std::min(i + 1, points - 1)].template head<2>();
      Record(ChordClearance(zones[z], a, b), result.times_s[i], a, &v);
    }
  }
  return verdicts;
}

std::optional<std::string> FirstBreach(const std::vector<Zone>& zones,
                                       const std::vector<ZoneVerdict>& verdicts) {
  int breached = 0;
  size_t first = verdicts.size();
  for (size_t z = 0; z < verdicts.size(); ++z) {
    if (verdicts[z].kept) continue;
    if (breached++ == 0 || verdicts[z].min_clearance_m - zones[z].margin_m <
                               verdicts[first].min_clearance_m - zones[first].margin_m) {
      first = z;
    }
  }
  if (breached == 0) return std::nullopt;
  const Zone& zone = zones[first];
  const ZoneVerdict& v = verdicts[first];
  std::string text = absl::StrFormat(
      "zones[%d]%s (%s) %s: clearance %.3g m (margin %g m) at t = %.4g s, (x, y) = (%.6g, %.6g) m",
      first, zone.name.empty() ? "" : absl::StrCat(" '", zone.name, "'"),
      zone.inclusion ? "inclusion" : "exclusion", zone.inclusion ? "left" : "crossed",
      v.min_clearance_m, zone.margin_m, v.closest_time_s, v.closest_m.x(), v.closest_m.y());
  if (breached > 1) absl::StrAppend(&text, "; ", breached - 1, " more zone(s) not kept");
  return text;
}

template std::vector<ZoneVerdict> JudgeZones(const std::vector<Zone>&, const Result<PlanarUav>&);
template std::vector<ZoneVerdict> JudgeZones(const std::vector<Zone>&,
                                             const Result<DubinsAirplane>&);

}  // namespace mspddp
