// Issue 14's robustness check: on a seeded set of hard missions (legs of 5-9 m with turns up to
// +-100 deg, waypoints behind the vehicle, random walks of 15-30 waypoints; bench/missions.h) in
// the server's default formulation (continuous shooting, every target hard), core's plan from its
// default start must cost no more than Ipopt's optimum from Ipopt's own straight-line start, on
// every mission where Ipopt converges. Both must meet every target. The missions where Ipopt fails
// are counted and printed, not held against core. One mission side by side, with core's
// penalty-only first solve and its iterations: ipopt_peer --hard KIND SEED --straight-line --trace
// (KIND 0 turns, 1 behind, 2 walk; the seed as printed).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "bench/ipopt_peer.h"
#include "bench/missions.h"
#include "core/angles.h"
#include "core/mission.h"
#include "core/solver.h"

namespace mspddp::peer {
namespace {

constexpr int kMissions = 78;  // 26 of each kind
constexpr int kSteps = 50;     // per segment: Ipopt stays fast on 31 segments
// Core's cost may exceed Ipopt's only by rounding and the augmented Lagrangian's 1e-6 tolerance.
constexpr double kCostRelSlack = 1e-6;
constexpr double kCostAbsSlack = 1e-6;
// Every target hard: core's augmented Lagrangian meets them to 1e-6; allow rounding.
constexpr double kMetTolerance = 1e-5;

const char* KindName(bench::HardMissionKind kind) {
  switch (kind) {
    case bench::HardMissionKind::kSharpTurns:
      return "turns";
    case bench::HardMissionKind::kBehind:
      return "behind";
    case bench::HardMissionKind::kRandomWalk:
      return "walk";
  }
  return "?";
}

// Core's own cost of Ipopt's plan: its controls, shooting states and durations as core's first
// iterate, evaluated without an iteration. An independent check that Ipopt's cheaper plan is one
// core's cost function prices alike.
double CoreCostOf(const Problem<PlanarUav>& problem, const PlanarUavTranscription& nlp,
                  const IpoptPeerResult& ipopt, Solver<PlanarUav>* solver) {
  Problem<PlanarUav> replay = problem;
  const double* x = ipopt.solution.data();
  replay.initial_starts.clear();
  for (int j = 0; j < nlp.num_segments(); ++j) {
    replay.segments[j].initial_duration_s = ipopt.durations_s[j];
    const double* s = x + nlp.StateIndex(j, 0);
    replay.initial_starts.emplace_back(s[0], s[1], s[2]);
    for (int k = 0; k < problem.segments[j].steps; ++k) {
      replay.initial_controls.emplace_back(x[nlp.ControlIndex(j, k)]);
    }
  }
  SolveOptions evaluate;
  evaluate.max_iterations = 0;
  Result<PlanarUav> result;
  EXPECT_TRUE(solver->Solve(replay, evaluate, &result).ok());
  return result.cost;
}

// The heading each solver turned through on each segment (unwrapped: a loop shows as 360 deg more)
// and its duration, where the two differ: what tells a wrong-way loop from another optimum.
void PrintDifferences(const Problem<PlanarUav>& problem, const PlanarUavTranscription& nlp,
                      const Result<PlanarUav>& core, const IpoptPeerResult& ipopt) {
  size_t point = 0;
  for (int j = 0; j < nlp.num_segments(); ++j) {
    const double core_turn = core.segments[j].end_state[2] - core.states[point][2];
    point += problem.segments[j].steps;
    const double* x = ipopt.solution.data();
    const double ipopt_turn =
        x[nlp.StateIndex(j, problem.segments[j].steps) + 2] - x[nlp.StateIndex(j, 0) + 2];
    if (std::abs(core.segments[j].duration_s - ipopt.durations_s[j]) < 1e-2 &&
        std::abs(core_turn - ipopt_turn) < 0.1) {
      continue;
    }
    std::printf(
        "|   | segment %d | core %.3f s, turned %.1f deg | Ipopt %.3f s, turned %.1f deg |\n", j,
        core.segments[j].duration_s, core_turn * 180.0 / std::numbers::pi, ipopt.durations_s[j],
        ipopt_turn * 180.0 / std::numbers::pi);
  }
}

// Core's plan from its default start against Ipopt's from its straight line, on the seeded
// missions of the given kinds.
void CompareWithIpopt(const std::vector<bench::HardMissionKind>& kinds) {
  Solver<PlanarUav> solver;
  IpoptPeerOptions options;
  options.start = PeerStart::kStraightLine;
  options.max_iterations = 1000;
  int ipopt_failed = 0, core_lost = 0, core_cheaper = 0;
  std::string failed_seeds, lost_seeds, unmet_seeds;
  std::printf(
      "| seed | kind | waypoints | core cost | Ipopt cost | (core - Ipopt) / Ipopt |"
      " Ipopt status |\n");
  for (int i = 0; i < kMissions; ++i) {
    const auto kind = static_cast<bench::HardMissionKind>(i % 3);
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) continue;
    const std::uint32_t seed = static_cast<std::uint32_t>(i + 1);
    const Mission mission = bench::HardMission(kind, seed, kSteps);
    SCOPED_TRACE(testing::Message() << "seed " << seed << " (" << KindName(kind) << ")");
    Result<PlanarUav> core;
    ASSERT_TRUE(SolveMission(mission, SolveOptions(), &solver, &core).ok());
    const bool core_met = core.status == SolveStatus::kConverged && core.max_defect < kMetTolerance;
    if (!core_met) absl::StrAppend(&unmet_seeds, " ", seed);

    const Problem<PlanarUav> problem = BuildProblem(mission).value();
    const bench::MissionEndConstraints ends = bench::EndConstraintsOf(mission, problem);
    const absl::StatusOr<IpoptPeerResult> ipopt =
        SolveWithIpopt(problem, ends.constraints, options);
    ASSERT_TRUE(ipopt.ok()) << ipopt.status();
    const double relative = (core.cost - ipopt->cost) / ipopt->cost;
    std::printf("| %u | %s | %zu | %.6f | %.6f | %+.2e | %s |\n", seed, KindName(kind),
                mission.waypoints.size(), core.cost, ipopt->cost, relative, ipopt->status.c_str());
    if (!ipopt->solved || !(ipopt->max_constraint_violation < 1e-6)) {
      // Both may be right that no plan meets it (Ipopt: Infeasible_Problem_Detected); where
      // Ipopt finds a plan, core must meet the mission too (below).
      ++ipopt_failed;
      absl::StrAppend(&failed_seeds, " ", seed);
      continue;
    }
    EXPECT_TRUE(core_met) << SolveStatusName(core.status) << ", max defect " << core.max_defect
                          << ": " << core.message;
    const bool lost = core.cost > ipopt->cost * (1 + kCostRelSlack) + kCostAbsSlack;
    core_lost += lost;
    core_cheaper += core.cost < ipopt->cost * (1 - 1e-4);
    EXPECT_FALSE(lost) << "core " << core.cost << " vs Ipopt " << ipopt->cost;
    if (lost) {
      absl::StrAppend(&lost_seeds, " ", seed);
      const PlanarUavTranscription nlp =
          PlanarUavTranscription::Create(problem, ends.constraints).value();
      const double replayed = CoreCostOf(problem, nlp, *ipopt, &solver);
      // To Ipopt's bound relaxation (a duration up to 4e-7 s past its 38 s bound, clamped here).
      EXPECT_NEAR(replayed, ipopt->cost, 1e-7 * (1 + ipopt->cost)) << "core's cost of Ipopt's plan";
      PrintDifferences(problem, nlp, core, *ipopt);
    }
  }
  std::printf("%d missions: Ipopt failed on %d; core costlier on %d, cheaper (by > 1e-4) on %d\n",
              kMissions, ipopt_failed, core_lost, core_cheaper);
  std::printf("Ipopt failed: seeds%s\ncore costlier: seeds%s\ncore unmet: seeds%s\n",
              failed_seeds.c_str(), lost_seeds.c_str(), unmet_seeds.c_str());
  // Ipopt failing everywhere would leave nothing compared.
  EXPECT_LT(ipopt_failed, kMissions / 6);
}

TEST(PeerHardMissions, DefaultStartCostsNoMoreThanIpoptOnSharpTurnsAndRandomWalks) {
  CompareWithIpopt({bench::HardMissionKind::kSharpTurns, bench::HardMissionKind::kRandomWalk});
}

// Where a target is behind the vehicle each segment has a tight and a wide local optimum, and one
// each way round; before core/alternative_starts.h core lost to Ipopt on 13 of these 26 (seed 35:
// 2.494 against 1.996, a tight turn where Ipopt's is wide at the 38 s bound).
TEST(PeerHardMissions, DefaultStartCostsNoMoreThanIpoptBehindTheVehicle) {
  CompareWithIpopt({bench::HardMissionKind::kBehind});
}

// The root of the wrong-way loops on seed 58 (and others): in the continuous mode the first
// iterate starts segment j at target j-1 with its heading in (-pi, pi], while segment j-1's rolled
// out end heading is unwrapped (here 237.5 deg against -122.5 deg). The gap is measured wrapped
// (0.08 rad), yet the first accepted step sends the cost from 0.97 to 1108 (end defect 9.97 m) and
// the solve ends in a loop at the 38 s bound (0.943; core's retries see no miss). The same first
// iterate with the shooting headings unwrapped by 2 pi (Problem::initial_starts) converges in 3
// iterations to 0.597, Ipopt's optimum. Both solves start from the same point modulo 2 pi, so
// they must end alike: a core bug (the heading deviation fed back unwrapped, presumably).
TEST(PeerHardMissions, ShootingHeadingsEqualModulo2PiGiveTheSameOptimum) {
  const Mission mission = bench::HardMission(bench::HardMissionKind::kSharpTurns, 58, kSteps);
  const Problem<PlanarUav> problem = BuildProblem(mission).value();
  Solver<PlanarUav> solver;
  SolveOptions first_only;
  first_only.max_iterations = 0;
  Result<PlanarUav> first, as_is, unwrapped;
  ASSERT_TRUE(solver.Solve(problem, first_only, &first).ok());
  Problem<PlanarUav> shifted = problem;
  shifted.initial_starts.assign(problem.segments.size(), problem.start);
  bool any_shift = false;
  for (size_t j = 1; j < problem.segments.size(); ++j) {
    PlanarUav::State s = problem.segments[j - 1].target;
    const double end_heading = first.segments[j - 1].end_state[2];
    const double unwrapped_heading = end_heading + WrapAngle(s[2] - end_heading);
    any_shift |= std::abs(unwrapped_heading - s[2]) > 1.0;  // by 2 pi
    s[2] = unwrapped_heading;
    shifted.initial_starts[j] = s;
  }
  ASSERT_TRUE(any_shift) << "the mission no longer has a shooting heading 2 pi off";
  ASSERT_TRUE(solver.Solve(problem, SolveOptions(), &as_is).ok());
  ASSERT_TRUE(solver.Solve(shifted, SolveOptions(), &unwrapped).ok());
  ASSERT_EQ(as_is.status, SolveStatus::kConverged);
  ASSERT_EQ(unwrapped.status, SolveStatus::kConverged);
  EXPECT_NEAR(as_is.cost, unwrapped.cost, 1e-6 * unwrapped.cost)
      << "from the default start " << as_is.cost << " (last segment "
      << as_is.segments.back().duration_s << " s), from the unwrapped one " << unwrapped.cost
      << " (" << unwrapped.segments.back().duration_s << " s)";
}

}  // namespace
}  // namespace mspddp::peer
