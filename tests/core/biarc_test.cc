// The biarc (core/biarc.h) against its definition: flying its two arcs in closed form ends at the
// target's position and heading.
#include "core/biarc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/angles.h"

namespace mspddp {
namespace {

struct Pose {
  double x_m, y_m, heading_rad;
};

// Flies an arc of the given length and turn from `pose`, in closed form.
Pose FlyArc(Pose pose, double length_m, double turn_rad) {
  if (turn_rad == 0.0) {
    return {pose.x_m + length_m * std::cos(pose.heading_rad),
            pose.y_m + length_m * std::sin(pose.heading_rad), pose.heading_rad};
  }
  const double radius_m = length_m / turn_rad;  // signed: positive to the left
  const double end_rad = pose.heading_rad + turn_rad;
  return {pose.x_m + radius_m * (std::sin(end_rad) - std::sin(pose.heading_rad)),
          pose.y_m - radius_m * (std::cos(end_rad) - std::cos(pose.heading_rad)), end_rad};
}

Pose FlyBiarc(const Pose& from, const Biarc& biarc) {
  return FlyArc(FlyArc(from, biarc.length1_m, biarc.turn1_rad), biarc.length2_m, biarc.turn2_rad);
}

TEST(BiarcTest, MeetsTheTargetPoseOverRandomPairs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> position_m(-30.0, 30.0);
  std::uniform_real_distribution<double> heading_rad(-std::numbers::pi, std::numbers::pi);
  int fitted = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Pose from{position_m(rng), position_m(rng), heading_rad(rng)};
    const Pose to{position_m(rng), position_m(rng), heading_rad(rng)};
    const std::optional<Biarc> biarc =
        FitBiarc(from.x_m, from.y_m, from.heading_rad, to.x_m, to.y_m, to.heading_rad);
    if (!biarc) continue;  // an arc would be a near-infinite circle: the callers fall back
    ++fitted;
    const Pose end = FlyBiarc(from, *biarc);
    const double chord_m = std::hypot(to.x_m - from.x_m, to.y_m - from.y_m);
    EXPECT_NEAR(end.x_m, to.x_m, 1e-9 * (1.0 + chord_m)) << "trial " << trial;
    EXPECT_NEAR(end.y_m, to.y_m, 1e-9 * (1.0 + chord_m)) << "trial " << trial;
    EXPECT_NEAR(WrapAngle(end.heading_rad - to.heading_rad), 0.0, 1e-9) << "trial " << trial;
    EXPECT_GE(biarc->length_m(), chord_m * (1.0 - 1e-12)) << "trial " << trial;
  }
  EXPECT_GE(fitted, 1990);
}

TEST(BiarcTest, StraightAheadIsAStraightLine) {
  const std::optional<Biarc> biarc =
      FitBiarc(1.0, 2.0, 0.5, 1.0 + 10 * std::cos(0.5), 2.0 + 10 * std::sin(0.5), 0.5);
  ASSERT_TRUE(biarc.has_value());
  EXPECT_NEAR(biarc->length_m(), 10.0, 1e-12);
  EXPECT_NEAR(biarc->turn1_rad, 0.0, 1e-12);
  EXPECT_NEAR(biarc->turn2_rad, 0.0, 1e-12);
  EXPECT_NEAR(biarc->CurvatureAt(3.0), 0.0, 1e-12);
}

// A quarter circle of radius 10 is met by two arcs of that same circle.
TEST(BiarcTest, ACircularArcIsFoundAsTwoArcsOfThatCircle) {
  const std::optional<Biarc> biarc =
      FitBiarc(10.0, 0.0, std::numbers::pi / 2, 0.0, 10.0, std::numbers::pi);
  ASSERT_TRUE(biarc.has_value());
  EXPECT_NEAR(biarc->length_m(), 10.0 * std::numbers::pi / 2, 1e-9);
  EXPECT_NEAR(biarc->CurvatureAt(1.0), 0.1, 1e-9);
  EXPECT_NEAR(biarc->CurvatureAt(14.0), 0.1, 1e-9);
}

TEST(BiarcTest, NoneWhereItCannotExist) {
  EXPECT_FALSE(FitBiarc(0.0, 0.0, 0.0, 0.0, 0.0, 1.0).has_value()) << "same position";
  EXPECT_FALSE(FitBiarc(0.0, 0.0, 0.0, -10.0, 0.0, 0.0).has_value()) << "straight behind";
}

// Almost straight behind: no near-infinite circle (the callers fall back to a steady turn).
TEST(BiarcTest, NearlyBehindIsRefused) {
  EXPECT_FALSE(FitBiarc(0.0, 0.0, 0.0, -10.0, 1e-9, 0.0).has_value());
}

}  // namespace
}  // namespace mspddp
