// Core's solve of a zone mission as SolveMission does it (core/zone_solve.h: the zones as KeepZone
// path inequalities at every node by augmented Lagrangian, then the chord check tightening a zone
// by its shortfall and solving again) and the Ipopt peer with the same, finally tightened,
// inequalities as NLP rows at every node, on zone missions (circles, a convex polygon, a
// non-convex polygon, a bay in a non-convex polygon, an inclusion fence, a fence with a circle
// inside), from the same first iterate (core's, SolveMission's: around the zones,
// core/zone_guess.h): the same optimum (cost to 1e-6 relative, durations to 1e-4 s), every node
// clear in both, every zone active with the same total multiplier (2%).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "bench/ipopt_peer.h"
#include "bench/missions.h"
#include "core/angles.h"
#include "core/augmented_lagrangian.h"
#include "core/mission.h"
#include "core/solver.h"
#include "core/zone.h"
#include "core/zone_constraint.h"
#include "core/zone_guess.h"
#include "core/zone_solve.h"
#include "core/zone_verdict.h"

namespace mspddp::peer {
namespace {

using State = PlanarUav::State;
using Vec = Eigen::Vector2d;

constexpr double kCostRelTolerance = 1e-6;
constexpr double kDurationTolerance_s = 1e-4;
constexpr double kDefectTolerance = 1e-4;
constexpr int kSteps = 50;

Zone Circle(const Vec& center_m, double radius_m, double margin_m = 0.0) {
  Zone zone;
  zone.shape = Zone::Shape::kCircle;
  zone.center_m = center_m;
  zone.radius_m = radius_m;
  zone.margin_m = margin_m;
  return zone;
}

Zone Polygon(std::vector<Vec> vertices_m, bool inclusion = false, double margin_m = 0.0) {
  Zone zone;
  zone.shape = Zone::Shape::kPolygon;
  zone.vertices_m = std::move(vertices_m);
  zone.inclusion = inclusion;
  zone.margin_m = margin_m;
  return zone;
}

// The server's formulation (continuous shooting, every target hard), a time weight.
Mission Base(const Pose2D& start, std::vector<Pose2D> waypoints, const Pose2D& goal) {
  Mission mission;
  mission.start = start;
  mission.waypoints = std::move(waypoints);
  mission.goal = goal;
  mission.shooting = ShootingMode::kContinuous;
  mission.steps_per_segment = kSteps;
  mission.time_weight = 0.1;
  return mission;
}

struct ZoneCase {
  const char* name;
  Mission (*make)();
};

void PrintTo(const ZoneCase& c, std::ostream* os) { *os << c.name; }

// Issue 15's closed-form geometry: the tangents' headings, one circle across the chord.
Mission OneCircle() {
  const double heading_deg = RadToDeg(std::asin(3.0 / 8.0));
  Mission mission = Base({-8.0, 0.0, heading_deg}, {}, {8.0, 0.0, -heading_deg});
  mission.zones = {Circle(Vec(0.0, 0.0), 3.0)};
  return mission;
}

// Two legs, a circle across each (off the line: the first passed below, the second above), the
// waypoint's heading free, margins.
Mission TwoCircles() {
  Mission mission = Base({0.0, 0.0, 0.0}, {{14.0, 1.0, 0.0}}, {28.0, 0.0, 0.0});
  mission.waypoint_specs.resize(1);
  mission.waypoint_specs[0].heading_free = true;
  mission.zones = {Circle(Vec(7.0, 0.9), 2.0, 0.3), Circle(Vec(21.0, -0.3), 2.0, 0.3)};
  return mission;
}

// A convex pentagon (clockwise) across the leg.
Mission ConvexPolygon() {
  Mission mission = Base({0.0, 0.0, 0.0}, {}, {20.0, 0.0, 0.0});
  mission.zones = {
      Polygon({{8.0, 2.5}, {12.5, 2.0}, {13.0, -1.0}, {10.0, -2.0}, {7.5, -0.5}}, false, 0.2)};
  return mission;
}

// A chevron (non-convex: its notch, a reflex vertex, opens upwards) across the leg, passed under
// its tip; and a second leg turning up past its right arm.
Mission NonConvexPolygon() {
  Mission mission = Base({0.0, 0.0, 0.0}, {{20.0, 0.0, 0.0}}, {24.0, 12.0, 90.0});
  mission.zones = {
      Polygon({{6.0, 3.0}, {10.5, -1.5}, {15.0, 3.0}, {15.0, 5.0}, {10.5, 1.0}, {6.0, 5.0}})};
  return mission;
}

// Into a bay and out: a U-shaped zone (non-convex, counter-clockwise) open to the left, a
// waypoint inside the bay, the goal back outside: the turn inside the 8.2 m bay meets its walls,
// near its back corners (reflex vertices, where the signed distance is only piecewise smooth).
// The first iterate is the zone guess's: BuildProblem's biarc turns through the walls, and from it
// neither solver finds a feasible point (neither changes the side of a wall); in a 6 m bay the
// guess finds no clear path (GuessAroundZones: NotFound).
Mission IntoABay() {
  Mission mission = Base({0.0, 0.0, 0.0}, {{9.0, 0.0, 0.0}}, {0.0, 1.0, 180.0});
  mission.zones = {Polygon({{6.0, -8.0},
                            {17.0, -8.0},
                            {17.0, 8.0},
                            {6.0, 8.0},
                            {6.0, 4.1},
                            {14.0, 4.1},
                            {14.0, -4.1},
                            {6.0, -4.1}},
                           false, 0.2)};
  return mission;
}

// A U-turn whose unconstrained turn swings out beyond the fence's side (x = 2.5 m): the inclusion
// fence (counter-clockwise) squeezes it.
Mission InclusionFence() {
  Mission mission = Base({0.0, 0.0, 0.0}, {}, {0.0, 6.0, 180.0});
  mission.zones = {Polygon({{-4.0, -2.0}, {2.5, -2.0}, {2.5, 8.0}, {-4.0, 8.0}}, true, 0.1)};
  return mission;
}

// A survey-like loop inside a pentagon fence whose right side squeezes the U-turn between the
// waypoints, an exclusion circle on the first leg.
Mission FenceAndCircle() {
  Mission mission =
      Base({0.0, 0.0, 0.0}, {{12.0, 0.0, 0.0}, {12.0, 8.0, 180.0}}, {0.0, 8.0, 180.0});
  mission.zones = {
      Polygon({{-3.0, -3.0}, {14.0, -3.0}, {15.0, 4.0}, {14.0, 11.0}, {-3.0, 11.0}}, true, 0.2),
      Circle(Vec(6.0, 0.4), 1.5, 0.2)};
  return mission;
}

// The largest zone constraint (each of them, whichever segments it was given to) over every node
// k = 1..N of every segment of a plan's states.
double MaxZoneConstraint(const std::vector<KeepZone<PlanarUav>>& keeps,
                         const std::vector<std::vector<State>>& nodes) {
  double worst = -1e300;
  for (const std::vector<State>& segment : nodes) {
    for (const State& x : segment) {
      for (const KeepZone<PlanarUav>& keep : keeps) {
        worst = std::max(worst, keep.Evaluate(x, nullptr, nullptr));
      }
    }
  }
  return worst;
}

// SolveMission's zone solve (SolveWithZones), whose final tightenings go to the KeepZones that
// `ends`' constraints point to, for the peer to solve the same problem. Also returns the last
// solve's multipliers and how many tightenings there were. The caller checks that the cost is
// SolveMission's, bit for bit.
void SolveAsSolveMission(const Problem<PlanarUav>& problem, bench::MissionEndConstraints* ends,
                         Result<PlanarUav>* result, EndMultipliers<PlanarUav>* multipliers,
                         int* tightenings) {
  Solver<PlanarUav> solver;
  ZoneSolveReport report;
  ASSERT_TRUE(SolveWithZones(&solver, problem, ends->constraints, *ends->zones, SolveOptions(),
                             AugmentedLagrangianOptions{}, result, &report)
                  .ok());
  ASSERT_EQ(report.extra_m.size(), ends->zone_constraints.size());
  for (size_t i = 0; i < report.extra_m.size(); ++i) {
    ends->zone_constraints[i].extra_m = report.extra_m[i];
  }
  *multipliers = report.multipliers;
  *tightenings = report.tightenings;
}

// Which of ends.zone_constraints segment j's path inequality r is (a segment has those it reaches).
size_t ZoneIndex(const bench::MissionEndConstraints& ends, size_t j, size_t r) {
  return static_cast<const KeepZone<PlanarUav>*>(ends.constraints.along[j][r]) -
         ends.zone_constraints.data();
}

class PeerZoneAgreement : public ::testing::TestWithParam<ZoneCase> {};

TEST_P(PeerZoneAgreement, SameOptimum) {
  const Mission mission = GetParam().make();
  absl::StatusOr<Problem<PlanarUav>> built = BuildProblem(mission);
  ASSERT_TRUE(built.ok()) << built.status();
  // Core's first iterate, SolveMission's: around the zones. The peer starts there too (from
  // problem.initial_controls and the durations, PeerStart::kCoreFirstIterate).
  Result<PlanarUav> unused;
  ASSERT_TRUE(StartAroundZones(mission, &*built, &unused).ok());
  const Problem<PlanarUav>& problem = *built;
  bench::MissionEndConstraints ends = bench::EndConstraintsOf(mission, problem);
  ASSERT_EQ(ends.constraints.along.size(), problem.segments.size());

  // Core: SolveMission's solve (its augmented Lagrangian's options as core/mission.cc's AlFor
  // gives them for a mission at 1 m/s and a time weight of 0.1: the defaults).
  Result<PlanarUav> core;
  EndMultipliers<PlanarUav> core_multipliers;
  int tightenings = 0;
  SolveAsSolveMission(problem, &ends, &core, &core_multipliers, &tightenings);
  if (HasFatalFailure()) return;
  ASSERT_EQ(core.status, SolveStatus::kConverged) << core.message;
  ASSERT_TRUE(core.message.empty()) << core.message;
  // The same solve as SolveMission's: the same plan.
  Solver<PlanarUav> solver;
  Result<PlanarUav> mission_result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions(), &solver, &mission_result).ok());
  EXPECT_EQ(mission_result.cost, core.cost);
  ASSERT_EQ(mission_result.segments.size(), core.segments.size());
  for (size_t j = 0; j < core.segments.size(); ++j) {
    EXPECT_EQ(mission_result.segments[j].duration_s, core.segments[j].duration_s) << j;
  }
  std::string extra;
  for (const KeepZone<PlanarUav>& keep : ends.zone_constraints) {
    extra += absl::StrFormat(" %.2g", keep.extra_m);
  }

  IpoptPeerOptions options;
  options.tolerance = 1e-10;
  const absl::StatusOr<IpoptPeerResult> ipopt = SolveWithIpopt(problem, ends.constraints, options);
  ASSERT_TRUE(ipopt.ok()) << ipopt.status();
  ASSERT_TRUE(ipopt->solved) << ipopt->status;
  EXPECT_LT(ipopt->max_constraint_violation, 2e-8);

  // Both keep every zone at every node (to the AL's tolerance, to Ipopt's bound relaxation).
  auto nlp = PlanarUavTranscription::Create(problem, ends.constraints);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  std::vector<std::vector<State>> core_nodes(problem.segments.size());
  std::vector<std::vector<State>> ipopt_nodes(problem.segments.size());
  for (int j = 0, point = 0; j < nlp->num_segments(); point += problem.segments[j++].steps) {
    const int steps = problem.segments[j].steps;
    for (int k = 1; k <= steps; ++k) {
      core_nodes[j].push_back(k < steps ? core.states[point + k] : core.segments[j].end_state);
      const double* s = ipopt->solution.data() + nlp->StateIndex(j, k);
      ipopt_nodes[j].push_back(State(s[0], s[1], s[2]));
    }
  }
  const double core_worst = MaxZoneConstraint(ends.zone_constraints, core_nodes);
  const double ipopt_worst = MaxZoneConstraint(ends.zone_constraints, ipopt_nodes);
  EXPECT_LE(core_worst, 1e-6);
  EXPECT_LE(ipopt_worst, 2e-8);
  // A zone is active: the mission tests the constraints, not only the targets.
  EXPECT_GT(ipopt_worst, -1e-6) << "no zone is active at Ipopt's optimum";

  EXPECT_NEAR(core.cost, ipopt->cost, kCostRelTolerance * ipopt->cost)
      << "core " << core.cost << " vs Ipopt " << ipopt->cost;
  std::string durations;
  double largest_mu_core = 0.0, largest_mu_ipopt = 0.0;
  // Per zone constraint: its largest value over the nodes at Ipopt's optimum, and the sums of its
  // multipliers over the nodes (core's and Ipopt's: per node they may split differently between
  // neighbouring nodes of an active stretch, their sum is the zone's force on the path).
  const size_t zones = ends.zone_constraints.size();
  std::vector<double> zone_worst(zones, -1e300), sum_core(zones, 0.0), sum_ipopt(zones, 0.0);
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    EXPECT_NEAR(core.segments[j].duration_s, ipopt->durations_s[j], kDurationTolerance_s) << j;
    EXPECT_LT((core.segments[j].end_defect - ipopt->end_defects[j]).lpNorm<Eigen::Infinity>(),
              kDefectTolerance)
        << j;
    durations += absl::StrFormat(" %.5f/%.5f", core.segments[j].duration_s, ipopt->durations_s[j]);
    ASSERT_EQ(core_multipliers.along[j].size(), ipopt->end_multipliers.along[j].size()) << j;
    for (size_t r = 0; r < ipopt->end_multipliers.along[j].size(); ++r) {
      largest_mu_core = std::max(largest_mu_core, core_multipliers.along[j][r]);
      largest_mu_ipopt = std::max(largest_mu_ipopt, ipopt->end_multipliers.along[j][r]);
      // Inequality r % n of the segment's n: which of the zone constraints it is.
      const size_t i = ZoneIndex(ends, j, r % ends.constraints.along[j].size());
      sum_core[i] += core_multipliers.along[j][r];
      sum_ipopt[i] += ipopt->end_multipliers.along[j][r];
    }
    for (const State& x : ipopt_nodes[j]) {
      for (size_t r = 0; r < ends.constraints.along[j].size(); ++r) {
        const size_t i = ZoneIndex(ends, j, r);
        zone_worst[i] =
            std::max(zone_worst[i], ends.constraints.along[j][r]->Evaluate(x, nullptr, nullptr));
      }
    }
  }
  std::string per_zone;
  for (size_t i = 0; i < zones; ++i) {
    // Every zone of these missions bears on the optimum: active somewhere, pushing.
    EXPECT_GT(zone_worst[i], -1e-6) << "zone constraint " << i << " is nowhere active";
    EXPECT_GT(sum_ipopt[i], 1e-3) << "zone constraint " << i;
    EXPECT_NEAR(sum_core[i], sum_ipopt[i], 0.02 * sum_ipopt[i] + 1e-3) << "zone constraint " << i;
    per_zone += absl::StrFormat(" %.5g/%.5g", sum_core[i], sum_ipopt[i]);
  }
  std::printf("  sum of mu per zone core/Ipopt:%s\n", per_zone.c_str());
  std::printf(
      "| %s | %.9f | %.9f | %.2e | durations core/Ipopt:%s | max mu %.4g/%.4g | "
      "worst c %.1e/%.1e | %d tightenings, extra_m%s |\n",
      GetParam().name, core.cost, ipopt->cost, (core.cost - ipopt->cost) / ipopt->cost,
      durations.c_str(), largest_mu_core, largest_mu_ipopt, core_worst, ipopt_worst, tightenings,
      extra.c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Zones, PeerZoneAgreement,
    ::testing::Values(ZoneCase{"OneCircle", OneCircle}, ZoneCase{"TwoCircles", TwoCircles},
                      ZoneCase{"ConvexPolygon", ConvexPolygon},
                      ZoneCase{"NonConvexPolygon", NonConvexPolygon},
                      ZoneCase{"IntoABay", IntoABay}, ZoneCase{"InclusionFence", InclusionFence},
                      ZoneCase{"FenceAndCircle", FenceAndCircle}),
    [](const ::testing::TestParamInfo<ZoneCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace mspddp::peer
