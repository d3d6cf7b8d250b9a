// core/dubins.h against OMPL's DubinsStateSpace (an independent implementation), and against its
// own definition: flying its pieces ends at the target pose.
#include "core/dubins.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>

#include <cmath>
#include <random>

#include "core/angles.h"

namespace mspddp {
namespace {

double OmplLength(double x0, double y0, double h0, double x1, double y1, double h1, double r) {
  auto space = std::make_shared<ompl::base::DubinsStateSpace>(r);
  ompl::base::ScopedState<ompl::base::DubinsStateSpace> a(space), b(space);
  a->setXY(x0, y0);
  a->setYaw(h0);
  b->setXY(x1, y1);
  b->setYaw(h1);
  return space->distance(a.get(), b.get());
}

// The pose reached by flying `path` from (x, y, heading), each piece exactly.
void Fly(const DubinsPath& path, double* x, double* y, double* heading) {
  for (int i = 0; i < 3; ++i) {
    const double s = path.length_m[i];
    if (path.turn[i] == 0) {
      *x += s * std::cos(*heading);
      *y += s * std::sin(*heading);
      continue;
    }
    const double k = path.turn[i] / path.radius_m;
    const double next = *heading + k * s;
    *x += (std::sin(next) - std::sin(*heading)) / k;
    *y += (std::cos(*heading) - std::cos(next)) / k;
    *heading = next;
  }
}

TEST(DubinsTest, AgreesWithOmplAndEndsAtTheTarget) {
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> position(-12.0, 12.0), heading(-M_PI, M_PI),
      radius(0.5, 4.0);
  for (int i = 0; i < 2000; ++i) {
    const double x0 = position(rng), y0 = position(rng), h0 = heading(rng);
    const double x1 = i % 10 == 0 ? x0 : position(rng), y1 = i % 10 == 0 ? y0 : position(rng);
    const double h1 = heading(rng), r = radius(rng);
    const std::optional<DubinsPath> path = ShortestDubinsPath(x0, y0, h0, x1, y1, h1, r);
    ASSERT_TRUE(path.has_value()) << i;
    EXPECT_NEAR(path->total_m(), OmplLength(x0, y0, h0, x1, y1, h1, r), 1e-7) << i;
    double x = x0, y = y0, h = h0;
    Fly(*path, &x, &y, &h);
    EXPECT_NEAR(x, x1, 1e-7) << i;
    EXPECT_NEAR(y, y1, 1e-7) << i;
    EXPECT_NEAR(WrapAngle(h - h1), 0.0, 1e-7) << i;
  }
}

TEST(DubinsTest, RefusesNonFiniteInputAndANonPositiveRadius) {
  EXPECT_FALSE(ShortestDubinsPath(0, 0, 0, NAN, 0, 0, 1).has_value());
  EXPECT_FALSE(ShortestDubinsPath(0, 0, 0, 1, 0, 0, 0).has_value());
}

}  // namespace
}  // namespace mspddp
