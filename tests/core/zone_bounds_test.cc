// The shortcuts the zone solve takes past zones far away, each against the exact answer it stands
// in for, on random zones and boxes: a constraint's bound over a box (no sampled point of the box
// above it), its bounding disc (nothing active outside), a segment's path terms summed at once
// (its nodes' terms, and where called inactive zero derivatives at every node), a polyline's
// clearance (the same verdict as every point and chord checked one by one), a segment's
// clearance of a keep-out zone (against its chord clearance, computed apart), and the verdict on
// a flown path (the same least clearance, and where, as every chord's).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/al_terms.h"
#include "core/planar_uav.h"
#include "core/result.h"
#include "core/zone.h"
#include "core/zone_clear.h"
#include "core/zone_constraint.h"
#include "core/zone_verdict.h"

namespace mspddp {
namespace {

using Vec = Eigen::Vector2d;
using State = PlanarUav::State;

// A random zone near the origin: a circle, a convex quadrilateral or an L, keep-out or fence.
Zone RandomZone(std::mt19937& rng, bool inclusion) {
  std::uniform_real_distribution<double> at(-5.0, 5.0), size(0.5, 3.0), margin(0.0, 0.5);
  Zone zone;
  zone.inclusion = inclusion;
  zone.margin_m = margin(rng);
  const Vec c(at(rng), at(rng));
  const double s = size(rng);
  switch (rng() % 3) {
    case 0:
      zone.center_m = c;
      zone.radius_m = inclusion ? 3.0 * s : s;
      break;
    case 1:
      zone.shape = Zone::Shape::kPolygon;
      zone.vertices_m = {c + Vec(-s, -s), c + Vec(2 * s, -s), c + Vec(s, s), c + Vec(-s, 2 * s)};
      break;
    default:
      zone.shape = Zone::Shape::kPolygon;
      zone.vertices_m = {c,
                         c + Vec(2 * s, 0),
                         c + Vec(2 * s, s),
                         c + Vec(s, s),
                         c + Vec(s, 2 * s),
                         c + Vec(0, 2 * s)};
      break;
  }
  if (inclusion && zone.shape == Zone::Shape::kPolygon) {
    for (Vec& v : zone.vertices_m) v = c + 4.0 * (v - c);  // a fence large enough to hold paths
  }
  return zone;
}

State At(const Vec& p) { return State(p.x(), p.y(), 0.3); }

TEST(ZoneBoundsTest, NoPointOfABoxIsAboveTheConstraintsBoundOverIt) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> at(-12.0, 12.0), side(0.01, 6.0), unit(0.0, 1.0);
  int below_zero = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Zone> zones = {RandomZone(rng, trial % 4 == 0)};
    if (trial % 4 == 0) zones.push_back(RandomZone(rng, true));  // two fences: PX4's union
    const std::vector<KeepZone<PlanarUav>> keeps = ZoneConstraints<PlanarUav>(zones);
    ASSERT_EQ(keeps.size(), 1u);
    KeepZone<PlanarUav> keep = keeps[0];
    keep.extra_m = 0.1 * unit(rng);
    const Vec lo(at(rng), at(rng));
    const Vec hi = lo + Vec(side(rng), side(rng));
    const double bound = keep.UpperBoundOverBox(lo, hi);
    below_zero += bound < 0.0;
    for (int k = 0; k < 200; ++k) {
      const Vec p = lo + Vec(unit(rng) * (hi.x() - lo.x()), unit(rng) * (hi.y() - lo.y()));
      const double c = keep.Evaluate(At(p), nullptr, nullptr);
      ASSERT_LE(c, bound + 1e-12) << "trial " << trial << " at " << p.transpose();
      ASSERT_LE(c, keep.UpperBound(At(p)) + 1e-12) << "trial " << trial;
      // The box bound is no smaller than the point bound anywhere in the box.
      ASSERT_LE(keep.UpperBound(At(p)), bound + 1e-12) << "trial " << trial;
    }
  }
  // Enough boxes far from their zones for the shortcut to have been tested at all.
  EXPECT_GT(below_zero, 50);
}

TEST(ZoneBoundsTest, OutsideAKeepOutZonesBoundingDiscItsConstraintIsInactive) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> at(-12.0, 12.0);
  int outside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<Zone> zones = {RandomZone(rng, false)};
    KeepZone<PlanarUav> keep = ZoneConstraints<PlanarUav>(zones)[0];
    keep.extra_m = 0.05;
    const Inequality<PlanarUav>::Disc disc = keep.BoundingDisc();
    ASSERT_GE(disc.radius_m, 0.0);
    for (int k = 0; k < 100; ++k) {
      const Vec p(at(rng), at(rng));
      if ((p - disc.center_m).norm() <= disc.radius_m) continue;
      ++outside;
      ASSERT_LT(keep.Evaluate(At(p), nullptr, nullptr), 0.0) << "trial " << trial;
      ASSERT_LT(keep.UpperBound(At(p)), 0.0) << "trial " << trial;
    }
  }
  EXPECT_GT(outside, 10000);
  // Fences have no such disc (inside is where they hold).
  const std::vector<Zone> fence = {RandomZone(rng, true)};
  EXPECT_LT(ZoneConstraints<PlanarUav>(fence)[0].BoundingDisc().radius_m, 0.0);
}

TEST(ZoneBoundsTest, ASegmentsPathTermsAtOnceAreTheirNodesAndInactiveOnlyWithoutDerivatives) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> at(-12.0, 12.0), step(-0.3, 0.3);
  int inactive = 0, active = 0, nonzero = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Zone> zones = {RandomZone(rng, false), RandomZone(rng, false)};
    if (trial % 3 == 0) zones.push_back(RandomZone(rng, true));
    std::vector<KeepZone<PlanarUav>> keeps = ZoneConstraints<PlanarUav>(zones);
    std::vector<const Inequality<PlanarUav>*> inequalities;
    for (const auto& keep : keeps) inequalities.push_back(&keep);
    constexpr int kSteps = 30;
    internal::PathTerms<PlanarUav> terms;
    terms.inequalities = &inequalities;
    terms.penalty = 20.0;
    terms.multipliers.assign(kSteps * inequalities.size(), 0.0);
    if (trial % 5 == 0) terms.multipliers[rng() % terms.multipliers.size()] = 0.5;
    terms.CacheBounds();
    std::vector<State> nodes;
    Vec p(at(rng), at(rng));
    for (int k = 0; k < kSteps; ++k) nodes.push_back(At(p += Vec(step(rng), step(rng))));
    // The segment at once against node by node: the same cost and derivatives, and where it
    // says inactive, no derivative at any node (a multiplier whose shifted term is zero still
    // has a cost, -mu^2 / 2 rho).
    std::vector<State> gradients(kSteps, State::Zero());
    std::vector<PlanarUav::StateMatrix> hessians(kSteps, PlanarUav::StateMatrix::Zero());
    bool live = true, any_derivative = false;
    const double segment_cost =
        terms.AddSegment(nodes.data(), kSteps, gradients.data(), hessians.data(), &live);
    (live ? active : inactive)++;
    double node_cost = 0.0;
    for (int k = 1; k <= kSteps; ++k) {
      State gradient = State::Zero();
      PlanarUav::StateMatrix hessian = PlanarUav::StateMatrix::Zero();
      const double cost = terms.Add(k, nodes[k - 1], &gradient, &hessian);
      node_cost += cost;
      ASSERT_NEAR((gradient - gradients[k - 1]).norm(), 0.0, 1e-12) << "trial " << trial;
      ASSERT_NEAR((hessian - hessians[k - 1]).norm(), 0.0, 1e-9) << "trial " << trial;
      if (!live) {
        ASSERT_TRUE(gradient.isZero(0.0) && hessian.isZero(0.0)) << "trial " << trial;
      } else {
        any_derivative = any_derivative || !gradient.isZero(0.0);
      }
    }
    ASSERT_NEAR(segment_cost, node_cost, 1e-12 * (1.0 + std::abs(node_cost))) << "trial " << trial;
    if (live) {
      ASSERT_TRUE(any_derivative) << "trial " << trial;  // active only where it counts
    }
    nonzero += node_cost != 0.0;
  }
  EXPECT_GT(inactive, 30);
  EXPECT_GT(active, 30);
  EXPECT_GT(nonzero, 10);  // segments that do cross their zones
}

TEST(ZoneBoundsTest, APolylineIsClearExactlyWhereEachPointAndChordIs) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> at(-10.0, 10.0), step(-1.5, 1.5), inflate(0.0, 0.4);
  int clear = 0, blocked = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::vector<Zone> zones;
    for (int z = 0; z < 3; ++z) zones.push_back(RandomZone(rng, false));
    if (trial % 3 == 0) zones.push_back(RandomZone(rng, true));
    if (trial % 6 == 0) zones.push_back(RandomZone(rng, true));
    std::vector<Vec> points = {Vec(at(rng), at(rng))};
    const int n = 1 + static_cast<int>(rng() % 40);
    for (int k = 1; k < n; ++k) points.push_back(points.back() + Vec(step(rng), step(rng)));
    const double inflate_m = inflate(rng);
    bool expected = true;
    for (size_t k = 0; k < points.size(); ++k) {
      expected = expected && PointClear(zones, points[k], inflate_m);
      if (k > 0) expected = expected && SegmentClear(zones, points[k - 1], points[k], inflate_m);
    }
    ASSERT_EQ(PolylineClear(zones, points, inflate_m), expected) << "trial " << trial;
    (expected ? clear : blocked)++;
  }
  EXPECT_GT(clear, 60);
  EXPECT_GT(blocked, 60);
}

// A keep-out zone: a segment is clear of it exactly where its clearance over the segment
// (ChordClearance, computed apart from SegmentClear) passes the margin and the inflation, less the
// tolerance; the box shortcuts most segments take here (a circle's box, a polygon's edges' boxes)
// must agree.
TEST(ZoneBoundsTest, ASegmentIsClearOfAKeepOutZoneExactlyWhereItsClearanceSaysSo) {
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> at(-12.0, 12.0), step(-3.0, 3.0), inflate(0.0, 0.4);
  int clear = 0, blocked = 0, near_miss = 0, polygons = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Zone zone = RandomZone(rng, false);
    const Vec a(at(rng), at(rng)), b = a + Vec(step(rng), step(rng));
    const double inflate_m = inflate(rng);
    const double need_m = std::max(zone.margin_m + inflate_m - kZoneTolerance_m, 0.0);
    const double clearance_m = ChordClearance(zone, a, b);
    if (std::abs(clearance_m - need_m) < 1e-9 || std::abs(clearance_m) < 1e-9) continue;
    const bool expected = clearance_m > 0.0 && clearance_m >= need_m;
    ASSERT_EQ(SegmentClear({zone}, a, b, inflate_m), expected) << "trial " << trial;
    (expected ? clear : blocked)++;
    near_miss += expected && clearance_m < need_m + 0.5;  // clear, within the zone's box
    polygons += zone.shape == Zone::Shape::kPolygon;
  }
  EXPECT_GT(clear, 5000);
  EXPECT_GT(blocked, 1000);
  EXPECT_GT(near_miss, 300);
  EXPECT_GT(polygons, 10000);
}

// The verdict on a path (JudgeZones) passes over chords whose box is farther from a keep-out zone
// than its least clearance so far: the same least clearance, time and place as every chord's.
TEST(ZoneBoundsTest, AVerdictHasTheLeastClearanceOfEveryChord) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> at(-12.0, 12.0), step(-0.4, 0.4);
  int far = 0, crossed = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Zone> zones;
    for (int z = 0; z < 4; ++z) zones.push_back(RandomZone(rng, false));
    Result<PlanarUav> result;
    Vec p(at(rng), at(rng));
    for (int k = 0; k < 120; ++k) {
      result.states.push_back(At(p += Vec(step(rng), step(rng))));
      result.times_s.push_back(0.1 * k);
    }
    const std::vector<ZoneVerdict> verdicts = JudgeZones(zones, result);
    ASSERT_EQ(verdicts.size(), zones.size());
    for (size_t z = 0; z < zones.size(); ++z) {
      double least = std::numeric_limits<double>::infinity(), when = 0.0;
      for (size_t i = 0; i < result.states.size(); ++i) {
        const size_t j = std::min(i + 1, result.states.size() - 1);
        const double c =
            ChordClearance(zones[z], result.states[i].head<2>(), result.states[j].head<2>());
        if (c < least) least = c, when = result.times_s[i];
      }
      ASSERT_EQ(verdicts[z].min_clearance_m, least) << "trial " << trial << " zone " << z;
      ASSERT_EQ(verdicts[z].closest_time_s, when) << "trial " << trial << " zone " << z;
      far += least > 2.0;
      crossed += least < 0.0;
    }
  }
  EXPECT_GT(far, 200);  // zones the shortcut passes over
  EXPECT_GT(crossed, 20);
}

}  // namespace
}  // namespace mspddp
