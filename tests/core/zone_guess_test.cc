// The first iterate around zones (core/zone_guess.h): the solver's own Euler rollout of the
// returned controls over the returned durations keeps every zone's margin at every node
// (MissionClearance) and along every chord (ChordClearance: core/zone.cc, not the planner's), ends
// within kGuessEndTolerance_m of each target, and respects |u| <= a_max; blocked legs are named.
#include "core/zone_guess.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include "core/angles.h"
#include "core/zone.h"
#include "core/zone_solve.h"
#include "core/zone_verdict.h"

namespace mspddp {
namespace {

using Eigen::Vector2d;

// PX4's rule along the chord ab by core/zone.cc's exact chord clearance: every exclusion zone
// kept by its margin, and one fence that holds the whole chord (these missions have at most one).
bool ChordKeeps(const std::vector<Zone>& zones, const Vector2d& a, const Vector2d& b) {
  bool fenced = false, in_fence = false;
  for (const Zone& z : zones) {
    const double clearance_m = ChordClearance(z, a, b) - z.margin_m;
    if (!z.inclusion && clearance_m < -1e-9) return false;
    fenced = fenced || z.inclusion;
    in_fence = in_fence || (z.inclusion && clearance_m >= -1e-9);
  }
  return !fenced || in_fence;
}

Zone Circle(Vector2d center, double radius_m, double margin_m, std::string name) {
  Zone z;
  z.center_m = center;
  z.radius_m = radius_m;
  z.margin_m = margin_m;
  z.name = std::move(name);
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

// The Euler rollout's final heading: psi' = u / V, summed exactly.
double RolloutHeading(const PlanarUav::State& from, double speed_m_s, double duration_s,
                      const std::vector<double>& controls) {
  double heading_rad = from[2];
  for (double u : controls) heading_rad += u / speed_m_s * duration_s / controls.size();
  return heading_rad;
}

// Checks the guess as the solver would fly it. Each target's heading (unless free) is met within
// kGuessHeadingTolerance_rad, or the legs that miss it are counted in *heading_misses.
void ExpectClearGuess(const Mission& mission, const std::vector<Zone>& zones,
                      const ZoneGuess& guess, int* heading_misses = nullptr) {
  const auto problem = BuildProblem(mission);
  ASSERT_TRUE(problem.ok());
  ASSERT_EQ(guess.durations_s.size(), problem->segments.size());
  ASSERT_EQ(guess.controls.size(), static_cast<size_t>(problem->TotalSteps()));
  const double max_accel = DegToRad(mission.max_lateral_accel_deg_s2);
  size_t offset = 0;
  for (size_t j = 0; j < problem->segments.size(); ++j) {
    const auto& segment = problem->segments[j];
    std::vector<double> controls;
    for (int k = 0; k < segment.steps; ++k) controls.push_back(guess.controls[offset + k][0]);
    offset += segment.steps;
    for (double u : controls) ASSERT_LE(std::abs(u), max_accel + 1e-12);
    ASSERT_GT(guess.durations_s[j], 0.0);
    const auto from = j == 0 ? problem->start : problem->segments[j - 1].target;
    const std::vector<Vector2d> p =
        RolloutPositions(from, mission.speed_m_s, guess.durations_s[j], controls);
    const double radius_m = mission.speed_m_s * mission.speed_m_s / max_accel;
    EXPECT_LE((p.back() - segment.target.head<2>()).norm(), kGuessEndTolerance_m + 0.01 * radius_m)
        << "leg " << j;
    const double heading_error_rad =
        std::abs(WrapAngle(RolloutHeading(from, mission.speed_m_s, guess.durations_s[j], controls) -
                           segment.target[2]));
    if (!SpecOf(mission, j).heading_free && heading_error_rad > kGuessHeadingTolerance_rad) {
      if (heading_misses == nullptr) {
        ADD_FAILURE() << "leg " << j << " arrives " << RadToDeg(heading_error_rad) << " deg off";
      } else {
        ++*heading_misses;
      }
    }
    for (size_t k = 0; k < p.size(); ++k) {
      ASSERT_GE(MissionClearance(zones, p[k]), -1e-9) << "leg " << j << " node " << k;
      if (k > 0) {
        ASSERT_TRUE(ChordKeeps(zones, p[k - 1], p[k])) << "leg " << j << " chord " << k;
      }
    }
  }
}

// The issue's closed form: the tangents from (-8, 0) to a 3 m circle at the origin leave at
// 22.024 deg; the guess passes over the circle, as the optimum does, and arrives at (8, 0).
TEST(ZoneGuess, IssueCircleBetweenStartAndGoal) {
  Mission mission;
  mission.start = {-8.0, 0.0, 22.024};
  mission.goal = {8.0, 0.0, -22.024};
  const std::vector<Zone> zones = {Circle(Vector2d::Zero(), 3.0, 0.0, "disk")};
  mission.zones = zones;
  const auto guess = GuessAroundZones(mission);  // the mission's own zones
  ASSERT_TRUE(guess.ok()) << guess.status();
  ExpectClearGuess(mission, zones, *guess);
  EXPECT_GT(guess->durations_s[0], 17.1388);  // the optimum's, around the bare circle
  std::vector<double> controls;
  for (const auto& u : guess->controls) controls.push_back(u[0]);
  const std::vector<Vector2d> p =
      RolloutPositions(BuildProblem(mission)->start, 1.0, guess->durations_s[0], controls);
  EXPECT_GT(p[p.size() / 2].y(), 3.0);  // over the top, as the headings ask
  // The next alternative passes below: a different homotopy class, still clear.
  const auto below = GuessAroundZones(mission, zones, {1});
  ASSERT_TRUE(below.ok()) << below.status();
  ExpectClearGuess(mission, zones, *below);
  controls.clear();
  for (const auto& u : below->controls) controls.push_back(u[0]);
  const std::vector<Vector2d> q =
      RolloutPositions(BuildProblem(mission)->start, 1.0, below->durations_s[0], controls);
  EXPECT_LT(q[q.size() / 2].y(), -3.0);
  EXPECT_LT(guess->durations_s[0], 40.0);
}

TEST(ZoneGuess, PaperScenario2WithZones) {
  Mission mission = PaperScenario2(true);
  const std::vector<Zone> zones = {
      Circle(Vector2d(4.5, 5.0), 1.5, 0.3, "c0"), Circle(Vector2d(16.0, 16.0), 1.5, 0.3, "c1"),
      Polygon({{24, 22}, {27, 23}, {26, 26}}, false, 0.3, "tri"),
      Polygon({{-5, -5}, {35, -5}, {35, 40}, {-5, 40}}, true, 0.5, "fence")};
  const auto guess = GuessAroundZones(mission, zones);
  ASSERT_TRUE(guess.ok()) << guess.status();
  ExpectClearGuess(mission, zones, *guess);
}

TEST(ZoneGuess, HeadingFreeWaypointInsideAnLShapedFence) {
  Mission mission;
  mission.start = {35.0, 5.0, 180.0};
  mission.waypoints = {{5.0, 5.0, 0.0}};
  TargetSpec free;
  free.heading_free = true;
  mission.waypoint_specs = {free};
  mission.goal = {5.0, 35.0, 90.0};
  mission.speed_m_s = 2.0;
  const std::vector<Zone> zones = {
      Polygon({{0, 0}, {40, 0}, {40, 10}, {10, 10}, {10, 40}, {0, 40}}, true, 1.0, "L")};
  const auto guess = GuessAroundZones(mission, zones);
  ASSERT_TRUE(guess.ok()) << guess.status();
  ExpectClearGuess(mission, zones, *guess);
}

TEST(ZoneGuess, BlockedLegIsNamed) {
  Mission mission = PaperScenario2(true);
  const std::vector<Zone> zones = {
      Polygon({{-5, -5}, {35, -5}, {35, 40}, {-5, 40}}, true, 0.0, "fence"),
      Polygon({{-6, 25}, {36, 25}, {36, 27}, {-6, 27}}, false, 0.0, "wall")};
  const auto guess = GuessAroundZones(mission, zones);
  ASSERT_EQ(guess.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(guess.status().message().find("leg 2 (waypoints[1] -> goal)"), std::string::npos)
      << guess.status();
  EXPECT_NE(guess.status().message().find("cut off by zones[1] 'wall'"), std::string::npos)
      << guess.status();
}

// 50 seeded missions with 1-4 random circles and star-shaped polygons, every other one inside a
// square fence: a clear guess or NotFound, never a guess through a zone (or out of the fence).
TEST(ZoneGuess, RandomMissionsAreClearOrNotFound) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> coord(5.0, 35.0), size(1.5, 4.0), unit(0.0, 1.0);
  int clear = 0, heading_misses = 0;
  for (int seed = 0; seed < 50; ++seed) {
    Mission mission;
    mission.start = {0.0, 0.0, 360.0 * unit(rng)};
    mission.waypoints = {{coord(rng), coord(rng), 360.0 * unit(rng)}};
    mission.goal = {40.0, 40.0, 360.0 * unit(rng)};
    std::vector<Zone> zones;
    const int count = 1 + static_cast<int>(unit(rng) * 4.0);
    for (int i = 0; i < count; ++i) {
      const Vector2d c(coord(rng), coord(rng));
      if (unit(rng) < 0.5) {
        zones.push_back(Circle(c, size(rng), 0.3 * unit(rng), "c"));
        continue;
      }
      std::vector<Vector2d> v;
      const int n = 3 + static_cast<int>(unit(rng) * 5.0);
      for (int k = 0; k < n; ++k) {
        const double angle = 2.0 * std::numbers::pi * (k + 0.8 * unit(rng)) / n;
        v.push_back(c + size(rng) * Vector2d(std::cos(angle), std::sin(angle)));
      }
      zones.push_back(Polygon(v, false, 0.3 * unit(rng), "p"));
    }
    if (seed % 2 == 1) {  // a fence about the mission, 1-6 m beyond the farthest point
      const double beyond_m = 1.0 + 5.0 * unit(rng);
      zones.push_back(Polygon({{-beyond_m, -beyond_m},
                               {40.0 + beyond_m, -beyond_m},
                               {40.0 + beyond_m, 40.0 + beyond_m},
                               {-beyond_m, 40.0 + beyond_m}},
                              true, 0.5, "fence"));
    }
    const auto guess = GuessAroundZones(mission, zones);
    if (!guess.ok()) {
      EXPECT_EQ(guess.status().code(), absl::StatusCode::kNotFound) << seed << guess.status();
      std::printf("seed %d: %s\n", seed, std::string(guess.status().message()).c_str());
      continue;
    }
    ++clear;
    ExpectClearGuess(mission, zones, *guess, &heading_misses);
  }
  std::printf(
      "%d of 50 random missions have a clear guess, %d of their legs arrive more than %g "
      "deg off the target's heading\n",
      clear, heading_misses, RadToDeg(kGuessHeadingTolerance_rad));
  EXPECT_GE(clear, 40);
  EXPECT_LE(heading_misses, clear / 5);
}

// A lawnmower survey (100 waypoints) inside a fence with 20 circles and polygons between the
// lanes' ends: every leg clear; prints the guess's time.
TEST(ZoneGuess, SurveyWithTwentyZones) {
  Mission mission;
  mission.speed_m_s = 5.0;
  mission.steps_per_segment = 60;
  mission.max_lateral_accel_deg_s2 = 60.0;  // turn radius 23.9 m
  mission.start = {0.0, -20.0, 90.0};
  for (int lane = 0; lane < 50; ++lane) {
    const double x_m = 60.0 * lane, heading_deg = lane % 2 == 0 ? 90.0 : 270.0;
    mission.waypoints.push_back({x_m, lane % 2 == 0 ? 0.0 : 300.0, heading_deg});
    mission.waypoints.push_back({x_m, lane % 2 == 0 ? 300.0 : 0.0, heading_deg});
  }
  mission.goal = {3000.0, 150.0, 0.0};
  std::vector<Zone> zones = {
      Polygon({{-100, -100}, {3100, -100}, {3100, 400}, {-100, 400}}, true, 5.0, "fence")};
  for (int i = 0; i < 20; ++i) {
    const Vector2d c(30.0 + 150.0 * i, i % 2 == 0 ? 150.0 : 100.0);
    if (i % 2 == 0) {
      zones.push_back(Circle(c, 12.0, 2.0, "c"));
    } else {
      zones.push_back(Polygon({c + Vector2d(-10, -10), c + Vector2d(10, -10), c + Vector2d(0, 15)},
                              false, 2.0, "tri"));
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const auto guess = GuessAroundZones(mission, zones);
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(guess.ok()) << guess.status();
  std::printf("101 legs around 20 zones: %.1f ms\n", elapsed_ms);
  ExpectClearGuess(mission, zones, *guess);
}

// No zones, the target straight ahead: the flight time is the distance over the speed and the
// controls are zero.
TEST(ZoneGuess, StraightLegIsStraight) {
  const auto guess =
      GuessLeg({}, PlanarUav::State(0, 0, 0), Vector2d(20, 0), 0.0, 2.0, DegToRad(30.0), 100);
  ASSERT_TRUE(guess.ok()) << guess.status();
  EXPECT_NEAR(guess->duration_s, 10.0, 1e-6);
  ASSERT_EQ(guess->controls.size(), 100u);
  for (double u : guess->controls) EXPECT_NEAR(u, 0.0, 1e-9);
}

// The Dubins arrival's points end at the target, a turn radius / 8 apart at most.
TEST(ZoneGuess, DubinsPointsEndAtTheTarget) {
  const double radius_m = 2.0;
  const std::vector<Vector2d> points =
      DubinsPoints(Vector2d(0, 0), 0.0, Vector2d(1, 3), std::numbers::pi, radius_m);
  ASSERT_FALSE(points.empty());
  EXPECT_LT((points.back() - Vector2d(1, 3)).norm(), 1e-9);
  Vector2d previous(0, 0);
  for (const Vector2d& p : points) {
    EXPECT_LE((p - previous).norm(), radius_m / 8.0 + 1e-9);
    previous = p;
  }
}

// The solve with zones (core/zone_solve.h) from this guess: the issue's closed form past the
// disc (17.1388 s), and with level headings at both ends, where the shortest path at the turn
// limit (the default first iterate with a time weight) runs straight through the disc: from it,
// SolveMission ends at the 38 s duration bound (measured 2026-12-16); from this guess, 17.1777 s.
TEST(ZoneGuess, SolveFromTheGuessKeepsTheDisc) {
  const double exact_s = 2.0 * std::sqrt(55.0) + 3.0 * (std::numbers::pi - 2.0 * std::acos(0.375));
#ifdef MSPDDP_SANITIZED
  const std::vector<double> headings_deg = {RadToDeg(std::asin(0.375))};  // the slow one: not here
#else
  const std::vector<double> headings_deg = {RadToDeg(std::asin(0.375)), 0.0};
#endif
  for (double heading_deg : headings_deg) {
    Mission mission;
    mission.start = {-8.0, 0.0, heading_deg};
    mission.goal = {8.0, 0.0, -heading_deg};
    mission.zones = {Circle(Vector2d::Zero(), 3.0, 0.0, "disc")};
    mission.shooting = ShootingMode::kContinuous;
    mission.time_weight = 10.0;
    mission.control_weight = 0.1;
    mission.steps_per_segment = 400;
    const auto guess = GuessAroundZones(mission);
    ASSERT_TRUE(guess.ok()) << guess.status();
    auto problem = BuildProblem(mission);
    ASSERT_TRUE(problem.ok());
    problem->initial_controls = guess->controls;
    Segment<PlanarUav>& segment = problem->segments[0];
    segment.initial_duration_s =
        std::clamp(guess->durations_s[0], segment.min_duration_s, segment.max_duration_s);
    EndConstraints<PlanarUav> constraints;
    constraints.equal = {PlanarUav::State::Ones()};
    constraints.within.resize(1);
    AugmentedLagrangianOptions al;
    al.initial_penalty = 20.0 * mission.time_weight / mission.speed_m_s;
    Solver<PlanarUav> solver;
    Result<PlanarUav> result;
    SolveOptions options;
    options.max_iterations = 1000;
    ASSERT_TRUE(
        SolveWithZones(&solver, *problem, constraints, mission.zones, options, al, &result).ok());
    EXPECT_EQ(result.status, SolveStatus::kConverged) << result.message;

    const std::vector<ZoneVerdict> verdicts = JudgeZones(mission.zones, result);
    ASSERT_EQ(verdicts.size(), 1u);
    EXPECT_TRUE(verdicts[0].kept) << verdicts[0].min_clearance_m;
    EXPECT_GE(result.segments[0].duration_s, exact_s - 1e-4);
    if (heading_deg != 0.0) {
      EXPECT_NEAR(result.segments[0].duration_s, exact_s, 2e-4);
    }
    std::printf("headings +-%.3f deg: %.6f s from the guess's %.3f s\n", heading_deg,
                result.segments[0].duration_s, guess->durations_s[0]);
  }
}

}  // namespace
}  // namespace mspddp
