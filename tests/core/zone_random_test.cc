// Random zone missions (bounded: 200 seeds, 20 under ASan): each is refused by field, cut off
// (INFEASIBLE before any solve), or planned; a planned path the verdict calls kept keeps every
// margin at every point of every chord by an independent dense sampling, and most missions are
// planned and kept (a planner that gave up on all of them would fail here).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "core/mission.h"
#include "core/mission_constraints.h"
#include "core/zone_solve.h"
#include "core/zone_verdict.h"

namespace mspddp {
namespace {

#ifdef MSPDDP_SANITIZED
constexpr int kSeeds = 200 / MSPDDP_SANITIZED;
#else
constexpr int kSeeds = 200;
#endif

using Vec = Eigen::Vector2d;

Mission RandomMission(std::mt19937* rng) {
  std::uniform_real_distribution<double> coord(5.0, 35.0), size(1.5, 4.0), unit(0.0, 1.0);
  Mission mission;
  mission.shooting = ShootingMode::kContinuous;  // the server's default: every target hard
  mission.steps_per_segment = 60;
  mission.leg_duration_bounds = true;
  mission.start = {0.0, 0.0, 360.0 * unit(*rng)};
  mission.waypoints = {{coord(*rng), coord(*rng), 360.0 * unit(*rng)}};
  mission.goal = {40.0, 40.0, 360.0 * unit(*rng)};
  const int count = 1 + static_cast<int>(unit(*rng) * 4.0);
  for (int i = 0; i < count; ++i) {
    Zone zone;
    const Vec c(coord(*rng), coord(*rng));
    zone.margin_m = 0.3 * unit(*rng);
    if (unit(*rng) < 0.5) {
      zone.center_m = c;
      zone.radius_m = size(*rng);
    } else {
      zone.shape = Zone::Shape::kPolygon;
      const int n = 3 + static_cast<int>(unit(*rng) * 5.0);
      for (int k = 0; k < n; ++k) {
        const double angle = 2.0 * std::numbers::pi * (k + 0.8 * unit(*rng)) / n;
        zone.vertices_m.push_back(c + size(*rng) * Vec(std::cos(angle), std::sin(angle)));
      }
    }
    mission.zones.push_back(zone);
  }
  if (unit(*rng) < 0.5) {  // a fence 2-8 m beyond the mission's corners
    const double b = 2.0 + 6.0 * unit(*rng);
    Zone fence;
    fence.shape = Zone::Shape::kPolygon;
    fence.inclusion = true;
    fence.margin_m = 0.5;
    fence.vertices_m = {{-b, -b}, {40.0 + b, -b}, {40.0 + b, 40.0 + b}, {-b, 40.0 + b}};
    mission.zones.push_back(fence);
  }
  return mission;
}

// The least MissionClearance over the flown polyline, 20 samples a chord.
double DenseClearance(const Mission& mission, const Result<PlanarUav>& result) {
  double least = 1e300;
  for (size_t i = 0; i + 1 < result.states.size(); ++i) {
    const Vec a = result.states[i].head<2>(), b = result.states[i + 1].head<2>();
    for (int s = 0; s <= 20; ++s) {
      least = std::min(least, MissionClearance(mission.zones, a + (b - a) * (s / 20.0)));
    }
  }
  return least;
}

TEST(ZoneRandomTest, EveryPlanKeepsItsZonesOrSaysItDoesNot) {
  std::mt19937 rng(15);
  int refused = 0, cut_off = 0, kept = 0, breached = 0;
  Solver<PlanarUav> solver;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Mission mission = RandomMission(&rng);
    Result<PlanarUav> result;
    const absl::Status status = SolveMission(mission, {}, &solver, &result);
    if (!status.ok()) {  // a point inside a zone
      EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << seed << status;
      EXPECT_NE(status.message().find("zones["), std::string::npos) << seed << status;
      ++refused;
      continue;
    }
    if (result.status == SolveStatus::kInfeasible) {
      EXPECT_NE(result.message.find("leg "), std::string::npos) << seed << result.message;
      EXPECT_TRUE(result.states.empty());
      ++cut_off;
      continue;
    }
    const std::vector<ZoneVerdict> verdicts = JudgeZones(mission.zones, result);
    ASSERT_EQ(verdicts.size(), mission.zones.size());
    const bool all_kept = !FirstBreach(mission.zones, verdicts).has_value();
    if (all_kept) {
      EXPECT_GE(DenseClearance(mission, result), -kZoneSlack_m) << seed;
      ++kept;
    } else {
      ++breached;  // reported INFEASIBLE by the service (server_zones_test)
    }
  }
  std::printf("%d missions: %d refused, %d cut off, %d planned and kept, %d not kept\n", kSeeds,
              refused, cut_off, kept, breached);
  const int planned = kept + breached;
  EXPECT_GT(planned, kSeeds / 3);
  EXPECT_GE(kept, 9 * planned / 10);
  // At most about 2% not kept (1 of 183 at 200 seeds): the zone rounds re-solving from the last
  // round's multipliers left 5 of 183 not kept, and this bound is what would have said so.
  EXPECT_LE(breached, 1 + planned / 50);
}

// A tightened round solved from the last round's multipliers can break down where one from zero
// does not: in missions 103 and 136 of the series above the line search found no decrease and
// the solve failed with the zones missed by metres. SolveWithZones then solves that round again
// from zero: each of the two restarts at least once, converges, keeps every zone, and is
// SolveMission's plan.
TEST(ZoneRandomTest, ARoundThatBreaksDownFromTheLastMultipliersIsSolvedAgainFromZero) {
  std::mt19937 rng(15);
  std::vector<Mission> missions;
  for (int seed = 0; seed <= 136; ++seed) missions.push_back(RandomMission(&rng));
  for (int seed : {103, 136}) {
    const Mission& mission = missions[seed];
    absl::StatusOr<Problem<PlanarUav>> problem = BuildProblem(mission);
    ASSERT_TRUE(problem.ok()) << seed << problem.status();
    MissionConstraints<PlanarUav> ends;
    MakeMissionConstraints(mission, *problem, &ends);
    Result<PlanarUav> result;
    ASSERT_TRUE(StartAroundZones(mission, &*problem, &result).ok()) << seed;
    Solver<PlanarUav> solver;
    ZoneSolveReport report;
    ASSERT_TRUE(SolveWithZones(&solver, *problem, ends.constraints, mission.zones, {},
                               MissionAlOptions(mission), &result, &report)
                    .ok());
    EXPECT_GE(report.tightenings, 1) << seed;
    EXPECT_GE(report.restarts, 1) << seed;
    EXPECT_EQ(result.status, SolveStatus::kConverged) << seed << result.message;
    EXPECT_FALSE(FirstBreach(mission.zones, JudgeZones(mission.zones, result)).has_value()) << seed;
    Result<PlanarUav> planned;
    ASSERT_TRUE(SolveMission(mission, {}, &solver, &planned).ok());
    EXPECT_EQ(planned.cost, result.cost) << seed;
    EXPECT_EQ(planned.iterations, result.iterations) << seed;
  }
}

}  // namespace
}  // namespace mspddp
