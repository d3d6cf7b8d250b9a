// The shortest path around zones (core/zone_path.h) against closed forms: the straight segment,
// tangent-arc-tangent around a circle (within the polygonisation's bound), a square's corners,
// an L-shaped fence's reflex corner, both windings, and the errors.
#include "core/zone_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/zone.h"

namespace mspddp {
namespace {

using Eigen::Vector2d;

Zone Circle(Vector2d center, double radius_m, double margin_m = 0.0) {
  Zone z;
  z.center_m = center;
  z.radius_m = radius_m;
  z.margin_m = margin_m;
  z.name = "circle";
  return z;
}

Zone Polygon(std::vector<Vector2d> vertices, bool inclusion, double margin_m, std::string name) {
  Zone z;
  z.shape = Zone::Shape::kPolygon;
  z.vertices_m = std::move(vertices);
  z.inclusion = inclusion;
  z.margin_m = margin_m;
  z.name = std::move(name);
  return z;
}

Zone Box(double x0, double y0, double x1, double y1, bool inclusion, double margin_m,
         std::string name) {
  return Polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, inclusion, margin_m, std::move(name));
}

// Around a disk of radius r centred between points 2d apart on the line through its centre.
double AroundCircle_m(double d, double r) {
  return 2.0 * std::sqrt(d * d - r * r) + r * (std::numbers::pi - 2.0 * std::acos(r / d));
}

TEST(ZonePath, NoZonesIsTheStraightSegment) {
  const auto path = ShortestPathAround({}, Vector2d(-3, 1), Vector2d(5, 2), 1.0);
  ASSERT_TRUE(path.ok()) << path.status();
  ASSERT_EQ(path->size(), 2u);
  EXPECT_EQ((*path)[0], Vector2d(-3, 1));
  EXPECT_EQ((*path)[1], Vector2d(5, 2));
}

// The polygon contains the inflated disk and lies inside the disk of radius R / cos(pi / n):
// the path is at least the exact one around R and at most the one around the larger radius.
TEST(ZonePath, CircleOnTheLineWithinThePolygonisationBound) {
  for (const auto& [radius_m, margin_m, inflate_m] :
       {std::tuple{3.0, 0.0, 0.0}, std::tuple{3.0, 0.5, 1.0}, std::tuple{1.0, 0.0, 2.0}}) {
    const auto path = ShortestPathAround({Circle(Vector2d::Zero(), radius_m, margin_m)},
                                         Vector2d(-8, 0), Vector2d(8, 0), inflate_m);
    ASSERT_TRUE(path.ok()) << path.status();
    const double r = radius_m + margin_m + inflate_m;
    const double length_m = PolylineLength(*path);
    EXPECT_GE(length_m, AroundCircle_m(8.0, r) - 1e-6);
    EXPECT_LE(length_m, AroundCircle_m(8.0, r / std::cos(std::numbers::pi / kCircleSides)) + 1e-6);
    EXPECT_LT(length_m / AroundCircle_m(8.0, r) - 1.0, 2e-3);
    for (const Vector2d& p : *path) EXPECT_GE(p.norm(), r);
  }
}

TEST(ZonePath, SquareObstacleBendsAtItsMitredCorners) {
  for (double offset_m : {0.0, 0.5}) {
    const auto path = ShortestPathAround({Box(-1, -1, 1, 1, false, 0.25 * offset_m, "square")},
                                         Vector2d(-3, 0), Vector2d(3, 0.0), 0.75 * offset_m);
    ASSERT_TRUE(path.ok()) << path.status();
    ASSERT_EQ(path->size(), 4u);
    const double c = 1.0 + offset_m;
    EXPECT_NEAR(std::abs((*path)[1].y()), c, 1e-6);
    EXPECT_NEAR((*path)[1].x(), -c, 1e-6);
    EXPECT_NEAR((*path)[2].x(), c, 1e-6);
    EXPECT_NEAR(PolylineLength(*path), 2.0 * std::hypot(3.0 - c, c) + 2.0 * c, 1e-6);
  }
}

// The L's reflex corner (2, 2), shrunk by the margin: the bend at (2 - m, 2 - m).
const std::vector<Vector2d> kL = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};

TEST(ZonePath, LShapedFenceBendsAtTheReflexCornerEitherWinding) {
  const double m = 0.25;
  const Vector2d from(3.5, 1.0), to(1.0, 3.5), corner(2 - m, 2 - m);
  const double exact_m = (corner - from).norm() + (to - corner).norm();
  for (bool reverse : {false, true}) {
    std::vector<Vector2d> v = kL;
    if (reverse) std::reverse(v.begin(), v.end());
    const auto path = ShortestPathAround({Polygon(v, true, m, "L")}, from, to, 0.0);
    ASSERT_TRUE(path.ok()) << path.status();
    ASSERT_EQ(path->size(), 3u);
    EXPECT_LT(((*path)[1] - corner).norm(), 1e-6);
    EXPECT_NEAR(PolylineLength(*path), exact_m, 1e-6);
  }
}

// The same L as the union of two overlapping rectangular fences: the bend where their shrunk
// boundaries cross.
TEST(ZonePath, OverlappingFencesBendWhereTheyCross) {
  const double m = 0.25;
  const Vector2d from(3.5, 1.0), to(1.0, 3.5), corner(2 - m, 2 - m);
  const auto path = ShortestPathAround(
      {Box(0, 0, 4, 2, true, m, "a"), Box(0, 0, 2, 4, true, m, "b")}, from, to, 0.0);
  ASSERT_TRUE(path.ok()) << path.status();
  ASSERT_EQ(path->size(), 3u);
  EXPECT_LT(((*path)[1] - corner).norm(), 1e-6);
}

// A non-convex exclusion zone (a U open upwards), either winding: the same path.
TEST(ZonePath, NonConvexObstacleEitherWinding) {
  std::vector<Vector2d> u = {{-2, -1}, {2, -1}, {2, 2}, {1, 2}, {1, 0}, {-1, 0}, {-1, 2}, {-2, 2}};
  const auto ccw =
      ShortestPathAround({Polygon(u, false, 0.1, "U")}, Vector2d(-4, 0.7), Vector2d(4, 0.7), 0.2);
  std::reverse(u.begin(), u.end());
  const auto cw =
      ShortestPathAround({Polygon(u, false, 0.1, "U")}, Vector2d(-4, 0.7), Vector2d(4, 0.7), 0.2);
  ASSERT_TRUE(ccw.ok()) << ccw.status();
  ASSERT_TRUE(cw.ok()) << cw.status();
  ASSERT_EQ(ccw->size(), cw->size());
  for (size_t k = 0; k < ccw->size(); ++k) EXPECT_LT(((*ccw)[k] - (*cw)[k]).norm(), 1e-9);
  EXPECT_NEAR(PolylineLength(*ccw), 2.0 * std::hypot(1.7, 1.6) + 4.6, 1e-6);
}

TEST(ZonePath, BlockedLegNamesTheZone) {
  // A wall across the fence.
  const auto wall = ShortestPathAround(
      {Box(-10, -10, 10, 10, true, 0.0, "fence"), Box(-1, -11, 1, 11, false, 0.0, "wall")},
      Vector2d(-5, 0), Vector2d(5, 0), 0.0);
  ASSERT_EQ(wall.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(wall.status().message().find("cut off by zones[1] 'wall'"), std::string::npos)
      << wall.status();
  // A pocket whose mouth (1 m wide) closes when inflated by 0.6 m.
  const std::vector<Vector2d> cup = {{-2, -2},    {2, -2},     {2, 2},      {0.5, 2},
                                     {0.5, 1.5},  {1.5, 1.5},  {1.5, -1.5}, {-1.5, -1.5},
                                     {-1.5, 1.5}, {-0.5, 1.5}, {-0.5, 2},   {-2, 2}};
  const Zone pocket = Polygon(cup, false, 0.0, "cup");
  EXPECT_TRUE(ShortestPathAround({pocket}, Vector2d(0, 4), Vector2d(0, 0), 0.2).ok());
  const auto closed = ShortestPathAround({pocket}, Vector2d(0, 4), Vector2d(0, 0), 0.6);
  ASSERT_EQ(closed.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(closed.status().message().find("cut off by zones[0] 'cup'"), std::string::npos)
      << closed.status();
}

TEST(ZonePath, EndpointInsideSaysWhich) {
  const auto inside =
      ShortestPathAround({Circle(Vector2d::Zero(), 2.0)}, Vector2d(-5, 0), Vector2d(2.5, 0), 1.0);
  ASSERT_EQ(inside.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(inside.status().message().find("to (2.5, 0) is inside zones[0] 'circle'"),
            std::string::npos)
      << inside.status();
  const auto outside = ShortestPathAround({Box(0, 0, 4, 4, true, 0.5, "fence")}, Vector2d(0.2, 1),
                                          Vector2d(2, 2), 0.0);
  ASSERT_EQ(outside.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(outside.status().message().find("from (0.2, 1) is outside every inclusion zone"),
            std::string::npos)
      << outside.status();
}

TEST(ZonePath, AlternativePassesTheOtherSide) {
  const auto paths =
      PathAlternatives({Circle(Vector2d::Zero(), 3.0)}, Vector2d(-8, 0), Vector2d(8, 0), 0.0, 3);
  ASSERT_TRUE(paths.ok()) << paths.status();
  ASSERT_GE(paths->size(), 2u);
  const double side0 = (*paths)[0][1].y(), side1 = (*paths)[1][1].y();
  EXPECT_LT(side0 * side1, 0.0);
  EXPECT_NEAR(PolylineLength((*paths)[0]), PolylineLength((*paths)[1]), 1e-6);
}

// Random zones: every path found keeps every zone by its inflated margin at points sampled
// every centimetre of every chord and by the exact chord clearance (core/zone.cc's, not the
// planner's chord test).
TEST(ZonePath, RandomPathsStayClear) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> coord(-20.0, 20.0), size(1.0, 5.0), unit(0.0, 1.0);
  int found = 0;
  for (int seed = 0; seed < 100; ++seed) {
    std::vector<Zone> zones;
    const int count = 1 + static_cast<int>(unit(rng) * 4.0);
    for (int i = 0; i < count; ++i) {
      const Vector2d c(coord(rng), coord(rng));
      if (unit(rng) < 0.5) {
        zones.push_back(Circle(c, size(rng), 0.5 * unit(rng)));
      } else {
        std::vector<Vector2d> v;  // star-shaped: non-convex in general
        const int n = 3 + static_cast<int>(unit(rng) * 5.0);
        for (int k = 0; k < n; ++k) {
          const double angle = 2.0 * std::numbers::pi * (k + 0.8 * unit(rng)) / n;
          v.push_back(c + size(rng) * Vector2d(std::cos(angle), std::sin(angle)));
        }
        zones.push_back(Polygon(v, false, 0.5 * unit(rng), "poly"));
      }
    }
    const double inflate_m = unit(rng);
    const auto path =
        ShortestPathAround(zones, Vector2d(-25, coord(rng)), Vector2d(25, coord(rng)), inflate_m);
    if (!path.ok()) {
      EXPECT_EQ(path.status().code(), absl::StatusCode::kNotFound) << path.status();
      continue;
    }
    ++found;
    for (size_t k = 1; k < path->size(); ++k) {
      const Vector2d a = (*path)[k - 1], b = (*path)[k];
      for (const Zone& z : zones) {
        ASSERT_GE(ChordClearance(z, a, b), z.margin_m + inflate_m - 1e-6) << seed;
      }
      const int samples = 1 + static_cast<int>((b - a).norm() / 0.01);
      for (int s = 0; s <= samples; ++s) {
        const Vector2d p = a + (b - a) * s / samples;
        for (const Zone& z : zones) {
          ASSERT_GE(SignedDistance(z, p), z.margin_m + inflate_m - 1e-6) << seed;
        }
      }
    }
  }
  EXPECT_GT(found, 80);
}

TEST(ZonePath, MalformedZonesAreInvalidArguments) {
  Zone bow_tie = Polygon({{0, 0}, {2, 2}, {2, 0}, {0, 2}}, false, 0.0, "bow tie");
  Zone flat = Circle(Vector2d(5, 5), 0.0);
  Zone nan = Circle(Vector2d(5, std::nan("")), 1.0);
  Zone negative = Circle(Vector2d(5, 5), 1.0, -0.5);
  for (const Zone& zone : {bow_tie, flat, nan, negative}) {
    const auto path = ShortestPathAround({Circle(Vector2d(50, 50), 1.0), zone}, Vector2d(-3, 0),
                                         Vector2d(3, 0), 0.0);
    EXPECT_EQ(path.status().code(), absl::StatusCode::kInvalidArgument) << zone.name;
    EXPECT_NE(path.status().message().find("zones[1]"), std::string::npos) << path.status();
  }
}

}  // namespace
}  // namespace mspddp
