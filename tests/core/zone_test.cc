// Zone geometry: signed distances against closed forms and finite differences, chord clearances
// against dense sampling, polygon simplicity.

#include "core/zone.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mspddp {
namespace {

using Vec = Eigen::Vector2d;

Zone Circle(Vec center, double radius_m, bool inclusion = false) {
  Zone zone;
  zone.center_m = center;
  zone.radius_m = radius_m;
  zone.inclusion = inclusion;
  return zone;
}

Zone Polygon(std::vector<Vec> vertices, bool inclusion = false) {
  Zone zone;
  zone.shape = Zone::Shape::kPolygon;
  zone.vertices_m = std::move(vertices);
  zone.inclusion = inclusion;
  return zone;
}

// An L: the unit square [0, 2]^2 without [1, 2]^2 (counter-clockwise).
std::vector<Vec> LShape() { return {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}; }

TEST(ZoneTest, CircleSignedDistanceIsTheDistanceToTheRim) {
  const Zone zone = Circle({1.0, 2.0}, 3.0);
  Vec gradient;
  EXPECT_DOUBLE_EQ(SignedDistance(zone, {5.0, 5.0}, &gradient), 2.0);
  EXPECT_NEAR(gradient.x(), 0.8, 1e-15);
  EXPECT_NEAR(gradient.y(), 0.6, 1e-15);
  EXPECT_DOUBLE_EQ(SignedDistance(zone, {1.0, 3.0}), -2.0);
  EXPECT_TRUE(Inside(zone, {1.0, 4.9}));
  EXPECT_FALSE(Inside(zone, {1.0, 5.1}));
}

TEST(ZoneTest, PolygonSignedDistanceInBothWindingsAndAtTheReflexCorner) {
  std::vector<Vec> reversed = LShape();
  std::reverse(reversed.begin(), reversed.end());
  for (const auto& vertices : {LShape(), reversed}) {
    const Zone zone = Polygon(vertices);
    EXPECT_DOUBLE_EQ(SignedDistance(zone, {0.5, 0.5}), -0.5);  // inside, nearest the sides
    EXPECT_DOUBLE_EQ(SignedDistance(zone, {1.5, 1.5}), 0.5);   // in the notch: to the corner
    EXPECT_NEAR(SignedDistance(zone, {3.0, 3.0}), std::sqrt(5.0), 1e-15);  // to (2, 1) and (1, 2)
    EXPECT_DOUBLE_EQ(SignedDistance(zone, {-1.0, 1.0}), 1.0);
    EXPECT_DOUBLE_EQ(SignedDistance(zone, {1.2, 1.0}), 0.0);  // on the boundary
  }
}

TEST(ZoneTest, GradientsMatchFiniteDifferences) {
  const std::vector<Zone> zones = {Circle({0.3, -0.2}, 1.1), Circle({0.3, -0.2}, 1.1, true),
                                   Polygon(LShape()), Polygon(LShape(), true)};
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-1.5, 3.5);
  constexpr double h = 1e-6;
  int checked = 0;
  for (const Zone& zone : zones) {
    for (int trial = 0; trial < 200; ++trial) {
      const Vec p(coordinate(random), coordinate(random));
      Vec gradient;
      const double c = Clearance(zone, p, &gradient);
      if (std::abs(c) < 1e-3) continue;  // the boundary's kink
      const Vec dx(h, 0), dy(0, h);
      const Vec numeric((Clearance(zone, p + dx) - Clearance(zone, p - dx)) / (2 * h),
                        (Clearance(zone, p + dy) - Clearance(zone, p - dy)) / (2 * h));
      // Medial axes (equidistant from two edges) are kinks too: skip where they disagree by a
      // sign flip of one component only near such a point.
      if ((numeric - gradient).norm() > 1e-5) {
        const Vec q1 = p + 1e-4 * gradient, q2 = p - 1e-4 * gradient;
        EXPECT_NEAR(Clearance(zone, q1) - Clearance(zone, q2), 2e-4, 1e-9) << p.transpose();
        continue;
      }
      EXPECT_NEAR(gradient.norm(), 1.0, 1e-12);
      Eigen::Matrix2d hessian;
      Clearance(zone, p, nullptr, &hessian);
      Vec gx, gmx, gy, gmy;
      Clearance(zone, p + dx, &gx);
      Clearance(zone, p - dx, &gmx);
      Clearance(zone, p + dy, &gy);
      Clearance(zone, p - dy, &gmy);
      Eigen::Matrix2d numeric_hessian;
      numeric_hessian << (gx - gmx) / (2 * h), (gy - gmy) / (2 * h);
      EXPECT_LT((numeric_hessian - hessian).norm(), 1e-4) << p.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 700);
}

TEST(ZoneTest, ChordClearanceIsTheLeastAlongTheChord) {
  const std::vector<Zone> zones = {Circle({0.0, 0.0}, 1.0), Circle({0.0, 0.0}, 3.0, true),
                                   Polygon(LShape()), Polygon(LShape(), true)};
  std::mt19937 random(11);
  std::uniform_real_distribution<double> coordinate(-2.5, 3.5);
  for (const Zone& zone : zones) {
    for (int trial = 0; trial < 300; ++trial) {
      const Vec a(coordinate(random), coordinate(random)),
          b(coordinate(random), coordinate(random));
      double sampled = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= 4000; ++i)
        sampled = std::min(sampled, Clearance(zone, a + (b - a) * (i / 4000.0)));
      const double chord = ChordClearance(zone, a, b);
      if (sampled > 0.0) {
        EXPECT_NEAR(chord, sampled, 1e-3 * (b - a).norm() + 1e-12);
        EXPECT_LE(chord, sampled + 1e-12);
      } else {
        EXPECT_LE(chord, 0.0);
      }
    }
  }
  // A chord cutting the L's notch corner from one arm's tip region to the other's, both ends
  // outside: the nodes' clearance says nothing of the corner between them.
  const Zone l = Polygon(LShape());
  EXPECT_LT(ChordClearance(l, {2.5, 0.2}, {0.2, 2.5}), 0.0);
  EXPECT_GT(Clearance(l, {2.5, 0.2}), 0.0);
  EXPECT_GT(Clearance(l, {0.2, 2.5}), 0.0);
  EXPECT_GT(Clearance(l, {1.35, 1.35}), 0.0);  // the chord's midpoint is outside too
}

TEST(ZoneTest, SimplePolygons) {
  EXPECT_TRUE(IsSimplePolygon(LShape()));
  EXPECT_TRUE(IsSimplePolygon({{0, 0}, {1, 0}, {0, 1}}));
  EXPECT_FALSE(IsSimplePolygon({{0, 0}, {1, 0}}));                  // too few
  EXPECT_FALSE(IsSimplePolygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}}));  // a bow tie
  EXPECT_FALSE(IsSimplePolygon({{0, 0}, {1, 0}, {2, 0}}));          // no area
  EXPECT_FALSE(IsSimplePolygon({{0, 0}, {2, 0}, {1, 0}, {1, 1}}));  // folds back on an edge
  EXPECT_FALSE(IsSimplePolygon({{0, 0}, {1, 0}, {1, 0}, {0, 1}}));  // repeated vertex
}

TEST(ZoneTest, MissionClearanceFollowsPx4sRule) {
  Zone fence_a = Polygon({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, true);
  Zone fence_b = Circle({15.0, 5.0}, 4.0, true);
  Zone hole = Circle({5.0, 5.0}, 1.0);
  hole.margin_m = 0.5;
  const std::vector<Zone> zones = {fence_a, fence_b, hole};
  EXPECT_DOUBLE_EQ(MissionClearance(zones, {5.0, 7.0}), 0.5);      // 2 from the hole's rim - 0.5
  EXPECT_DOUBLE_EQ(MissionClearance(zones, {1.0, 1.0}), 1.0);      // the fence's side
  EXPECT_DOUBLE_EQ(MissionClearance(zones, {15.0, 5.0}), 4.0);     // inside the second fence only
  EXPECT_LT(MissionClearance(zones, {12.0, 9.5}), 0.0);            // in neither fence
  EXPECT_DOUBLE_EQ(MissionClearance({hole}, {100.0, 5.0}), 93.5);  // no fence: only the hole
}

}  // namespace
}  // namespace mspddp
