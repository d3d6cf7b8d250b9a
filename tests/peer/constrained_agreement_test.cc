// Core's augmented Lagrangian (core/augmented_lagrangian.h, as SolveMission uses it) and the Ipopt
// peer with the same constraints as NLP constraints, on scenario 2 flown continuously with free
// headings, an acceptance radius and a time weight, soft and hard: the same optimum (cost to 1e-6
// relative, durations to 1e-4 s) and the same multipliers (Ipopt's, exact at its optimum, against
// core's outer-loop estimates).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "bench/ipopt_peer.h"
#include "bench/missions.h"
#include "core/augmented_lagrangian.h"
#include "core/mission.h"
#include "core/solver.h"

namespace mspddp::peer {
namespace {

using State = PlanarUav::State;

constexpr double kCostRelTolerance = 1e-6;
constexpr double kDurationTolerance_s = 1e-4;
constexpr double kDefectTolerance = 1e-4;
// Core's multipliers are its outer loop's last update, mu + rho c with |c| <= 1e-6 (the AL
// tolerance) and rho up to 1e8 in principle: they agree with Ipopt's to a few percent.
constexpr double kMultiplierRelTolerance = 0.02;
constexpr double kMultiplierAbsTolerance = 1e-3;
constexpr double kRadius_m = 1.5;

struct Variant {
  const char* name;
  bool free_headings;
  bool radius;  // kRadius_m at waypoint 1
  double time_weight;
  bool hard;
};

// gtest prints a parameter by its name (not its bytes, padding included).
void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }

Mission MakeMission(const Variant& v) {
  Mission mission = PaperScenario2(true);
  mission.shooting = ShootingMode::kContinuous;
  mission.time_weight = v.time_weight;
  mission.hard_waypoints = v.hard;
  mission.waypoint_specs.resize(2);
  for (TargetSpec& spec : mission.waypoint_specs) {
    spec.heading_free = v.free_headings;
    spec.hard = v.hard;
  }
  if (v.radius) mission.waypoint_specs[0].acceptance_radius_m = kRadius_m;
  mission.goal_spec.hard = v.hard;
  return mission;
}

class PeerConstrainedAgreement : public ::testing::TestWithParam<Variant> {};

TEST_P(PeerConstrainedAgreement, SameOptimumAndMultipliers) {
  const Variant& v = GetParam();
  const Mission mission = MakeMission(v);
  const Problem<PlanarUav> problem = BuildProblem(mission).value();
  const bench::MissionEndConstraints ends = bench::EndConstraintsOf(mission, problem);

  Solver<PlanarUav> solver;
  Result<PlanarUav> core;
  EndMultipliers<PlanarUav> core_multipliers;
  ASSERT_TRUE(SolveWithEndConstraints(&solver, problem, ends.constraints, SolveOptions(),
                                      AugmentedLagrangianOptions{}, &core, &core_multipliers)
                  .ok());
  ASSERT_EQ(core.status, SolveStatus::kConverged) << core.message;
  // The constraints mirror SolveMission's: the same solve, the same plan.
  Result<PlanarUav> mission_result;
  ASSERT_TRUE(SolveMission(mission, SolveOptions(), &solver, &mission_result).ok());
  EXPECT_EQ(mission_result.cost, core.cost);

  IpoptPeerOptions options;
  options.tolerance = 1e-10;
  const absl::StatusOr<IpoptPeerResult> ipopt = SolveWithIpopt(problem, ends.constraints, options);
  ASSERT_TRUE(ipopt.ok()) << ipopt.status();
  ASSERT_TRUE(ipopt->solved) << ipopt->status;
  // Ipopt relaxes every bound by bound_relax_factor (1e-8) before solving: an active inequality
  // ends up to 1e-8 beyond its bound of 0.
  EXPECT_LT(ipopt->max_constraint_violation, 2e-8);

  EXPECT_NEAR(core.cost, ipopt->cost, kCostRelTolerance * ipopt->cost)
      << "core " << core.cost << " vs Ipopt " << ipopt->cost;
  std::string multipliers;
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    EXPECT_NEAR(core.segments[j].duration_s, ipopt->durations_s[j], kDurationTolerance_s) << j;
    EXPECT_LT((core.segments[j].end_defect - ipopt->end_defects[j]).lpNorm<Eigen::Infinity>(),
              kDefectTolerance)
        << j;
    const State& core_lambda = core_multipliers.equal[j];
    const State& ipopt_lambda = ipopt->end_multipliers.equal[j];
    for (int i = 0; i < 3; ++i) {
      if (ends.constraints.equal[j][i] == 0.0) {
        EXPECT_EQ(ipopt_lambda[i], 0.0);
        continue;
      }
      EXPECT_NEAR(core_lambda[i], ipopt_lambda[i],
                  kMultiplierRelTolerance * std::abs(ipopt_lambda[i]) + kMultiplierAbsTolerance)
          << "segment " << j << " component " << i;
      multipliers +=
          absl::StrFormat(" l%d%c %.5g/%.5g", j, "xyh"[i], core_lambda[i], ipopt_lambda[i]);
    }
    ASSERT_EQ(ipopt->end_multipliers.within[j].size(), ends.constraints.within[j].size());
    for (size_t r = 0; r < ends.constraints.within[j].size(); ++r) {
      const double core_mu = core_multipliers.within[j][r];
      const double ipopt_mu = ipopt->end_multipliers.within[j][r];
      // An active radius: the end on the circle, a positive multiplier in both.
      const double distance_m =
          (core.segments[j].end_state.head<2>() - problem.segments[j].target.head<2>()).norm();
      EXPECT_NEAR(distance_m, kRadius_m, 1e-5) << "the radius is not active";
      EXPECT_GT(core_mu, 0.0);
      EXPECT_GT(ipopt_mu, 0.0);
      EXPECT_NEAR(core_mu, ipopt_mu, kMultiplierRelTolerance * ipopt_mu + kMultiplierAbsTolerance);
      multipliers += absl::StrFormat(" mu%d %.5g/%.5g", j, core_mu, ipopt_mu);
    }
  }
  std::printf("| %s | %.9f | %.9f | %.2e | core/Ipopt:%s |\n", v.name, core.cost, ipopt->cost,
              (core.cost - ipopt->cost) / ipopt->cost, multipliers.c_str());
}

INSTANTIATE_TEST_SUITE_P(Scenario2Continuous, PeerConstrainedAgreement,
                         ::testing::Values(Variant{"FreeHeadingsHard", true, false, 0.0, true},
                                           Variant{"FreeHeadingsSoft", true, false, 0.0, false},
                                           Variant{"RadiusHard", false, true, 0.0, true},
                                           Variant{"RadiusSoft", false, true, 0.0, false},
                                           Variant{"TimeWeightHard", false, false, 0.05, true},
                                           Variant{"TimeWeightSoft", false, false, 0.05, false},
                                           Variant{"AllHard", true, true, 0.05, true},
                                           Variant{"AllSoft", true, true, 0.05, false}),
                         [](const ::testing::TestParamInfo<Variant>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace mspddp::peer
