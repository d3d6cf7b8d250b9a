// Core's MSPDDP solver and the Ipopt peer on identical problems: the same cost function (core's
// result evaluated in the transcription) and the same optimum (cost to 1e-6 relative, durations to
// 1e-4 s). A mismatch is a bug in one of them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bench/ipopt_peer.h"
#include "bench/missions.h"
#include "core/mission.h"
#include "core/solver.h"

namespace mspddp::peer {
namespace {

using State = PlanarUav::State;

constexpr double kCostRelTolerance = 1e-6;
constexpr double kDurationTolerance_s = 1e-4;
constexpr double kDefectTolerance = 1e-5;

Problem<PlanarUav> Build(const Mission& mission) {
  auto problem = BuildProblem(mission);
  EXPECT_TRUE(problem.ok()) << problem.status();
  return *problem;
}

Result<PlanarUav> SolveCore(const Problem<PlanarUav>& problem) {
  Solver<PlanarUav> solver;
  auto result = solver.Solve(problem, SolveOptions());
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return {};
  EXPECT_EQ(result->status, SolveStatus::kConverged) << result->message;
  return *result;
}

IpoptPeerResult SolveIpopt(const Problem<PlanarUav>& problem) {
  IpoptPeerOptions options;
  options.tolerance = 1e-10;
  auto result = SolveWithIpopt(problem, options);
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return {};
  EXPECT_TRUE(result->solved) << result->status;
  EXPECT_LT(result->max_constraint_violation, 1e-9);
  return *result;
}

// Core's controls and durations as a point of the transcription, states rolled out by Euler (so
// the defects vanish), checked against core's own trajectory.
std::vector<double> CorePoint(const PlanarUavTranscription& nlp, const Problem<PlanarUav>& problem,
                              const Result<PlanarUav>& core) {
  std::vector<double> x(nlp.num_variables());
  size_t point = 0;
  for (int j = 0; j < nlp.num_segments(); ++j) {
    const Segment<PlanarUav>& segment = problem.segments[j];
    const double duration_s = core.segments[j].duration_s;
    x[nlp.DurationIndex(j)] = duration_s;
    // Pinned: each segment starts at its waypoint. Continuous: at core's own shooting state.
    State state = j == 0 ? problem.start : problem.segments[j - 1].target;
    if (problem.shooting == ShootingMode::kContinuous) state = core.states[point];
    for (int k = 0; k <= segment.steps; ++k) {
      for (int i = 0; i < 3; ++i) x[nlp.StateIndex(j, k) + i] = state[i];
      if (k == segment.steps) break;
      EXPECT_LT((core.states[point] - state).lpNorm<Eigen::Infinity>(), 1e-9)
          << "segment " << j << " step " << k;
      const PlanarUav::Control u = core.controls[point++];
      x[nlp.ControlIndex(j, k)] = u[0];
      state += duration_s / segment.steps * problem.model.Derivative(state, u);
    }
  }
  return x;
}

void ExpectSameCostFunction(const Problem<PlanarUav>& problem, const Result<PlanarUav>& core) {
  auto nlp = PlanarUavTranscription::Create(problem);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ASSERT_EQ(core.segments.size(), problem.segments.size());
  ASSERT_GE(core.states.size(), static_cast<size_t>(problem.TotalSteps()));
  const std::vector<double> x = CorePoint(*nlp, problem, core);
  EXPECT_NEAR(nlp->Objective(x.data()), core.cost, 1e-12 * (1 + core.cost));
  for (int j = 0; j < nlp->num_segments(); ++j) {
    EXPECT_LT((nlp->EndDefect(x.data(), j) - core.segments[j].end_defect).norm(), 1e-12) << j;
  }
}

void ExpectSameOptimum(const Problem<PlanarUav>& problem, const Result<PlanarUav>& core,
                       const IpoptPeerResult& ipopt) {
  ASSERT_EQ(core.segments.size(), problem.segments.size());
  ASSERT_EQ(ipopt.durations_s.size(), problem.segments.size());
  EXPECT_NEAR(core.cost, ipopt.cost, kCostRelTolerance * ipopt.cost)
      << "core " << core.cost << " vs Ipopt " << ipopt.cost;
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    EXPECT_NEAR(core.segments[j].duration_s, ipopt.durations_s[j], kDurationTolerance_s)
        << "segment " << j;
    EXPECT_LT((core.segments[j].end_defect - ipopt.end_defects[j]).lpNorm<Eigen::Infinity>(),
              kDefectTolerance)
        << "segment " << j;
  }
}

void Compare(const Mission& mission) {
  const Problem<PlanarUav> problem = Build(mission);
  const Result<PlanarUav> core = SolveCore(problem);
  const IpoptPeerResult ipopt = SolveIpopt(problem);
  ExpectSameCostFunction(problem, core);
  ExpectSameOptimum(problem, core, ipopt);
}

// Both start from the same first iterate: core stopped before its first step returns it.
TEST(PeerAgreement, SameInitialPoint) {
  for (InitialGuess guess : {InitialGuess::kPath, InitialGuess::kSteadyTurn, InitialGuess::kZero}) {
    Problem<PlanarUav> problem = Build(PaperScenario2(true));
    problem.initial_guess = guess;
    SolveOptions options;
    options.max_iterations = 0;
    Solver<PlanarUav> solver;
    auto core = solver.Solve(problem, options);
    ASSERT_TRUE(core.ok()) << core.status();
    auto nlp = PlanarUavTranscription::Create(problem);
    ASSERT_TRUE(nlp.ok()) << nlp.status();
    std::vector<double> x(nlp->num_variables());
    nlp->InitialPoint(x.data());
    ASSERT_GE(core->controls.size(), static_cast<size_t>(problem.TotalSteps()));
    size_t point = 0;
    for (int j = 0; j < nlp->num_segments(); ++j) {
      EXPECT_EQ(x[nlp->DurationIndex(j)], core->segments[j].duration_s);
      for (int k = 0; k < problem.segments[j].steps; ++k, ++point) {
        EXPECT_NEAR(x[nlp->ControlIndex(j, k)], core->controls[point][0], 1e-15);
        for (int i = 0; i < 3; ++i) {
          EXPECT_NEAR(x[nlp->StateIndex(j, k) + i], core->states[point][i], 1e-12);
        }
      }
    }
    EXPECT_NEAR(nlp->Objective(x.data()), core->cost, 1e-12 * core->cost);
  }
}

TEST(PeerAgreement, Scenario2Mspddp) {
  const Problem<PlanarUav> problem = Build(PaperScenario2(true));
  const Result<PlanarUav> core = SolveCore(problem);
  const IpoptPeerResult ipopt = SolveIpopt(problem);
  ExpectSameCostFunction(problem, core);
  ExpectSameOptimum(problem, core, ipopt);
  // Both against REPRODUCTION.md's reference optimum.
  EXPECT_NEAR(ipopt.cost, 0.228679, 1e-6);
  const double reference_s[] = {15.5032, 16.6342, 16.6590};
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(ipopt.durations_s[j], reference_s[j], 1e-4) << j;
}

TEST(PeerAgreement, Scenario2Msddp) {
  const Problem<PlanarUav> problem = Build(PaperScenario2(false));
  const Result<PlanarUav> core = SolveCore(problem);
  const IpoptPeerResult ipopt = SolveIpopt(problem);
  ExpectSameCostFunction(problem, core);
  ExpectSameOptimum(problem, core, ipopt);
  EXPECT_NEAR(ipopt.cost, 0.460047, 1e-6);
  for (double duration_s : ipopt.durations_s) EXPECT_EQ(duration_s, 18.0);
}

// The paper's zero initial controls: both must still find the same optimum.
TEST(PeerAgreement, Scenario2MspddpFromZeroControls) {
  Problem<PlanarUav> problem = Build(PaperScenario2(true));
  problem.initial_guess = InitialGuess::kZero;
  const Result<PlanarUav> core = SolveCore(problem);
  const IpoptPeerResult ipopt = SolveIpopt(problem);
  ExpectSameOptimum(problem, core, ipopt);
}

// The continuous shooting mode: gaps closed, waypoints penalised at the segment ends.
TEST(PeerAgreement, Scenario2MspddpContinuous) {
  Mission mission = PaperScenario2(true);
  mission.shooting = ShootingMode::kContinuous;
  Compare(mission);
}

TEST(PeerAgreement, Scenario2MsddpContinuous) {
  Mission mission = PaperScenario2(false);
  mission.shooting = ShootingMode::kContinuous;
  Compare(mission);
}

// A 10-waypoint survey flown as one continuous path: all eleven segments coupled in one block.
// With full DDP there (before DynamicsCurvature::kAuto chose Gauss-Newton for this mode) it
// stopped at the 200-iteration limit with cost 1038.
TEST(PeerAgreement, Zigzag10Continuous) {
  Mission mission = bench::ZigzagMission(10, true, 180);
  mission.shooting = ShootingMode::kContinuous;
  Compare(mission);
}

class PeerScenario1 : public ::testing::TestWithParam<int> {};

TEST_P(PeerScenario1, Agrees) { Compare(PaperScenario1(GetParam())); }

INSTANTIATE_TEST_SUITE_P(Cases, PeerScenario1, ::testing::Range(1, 7));

// A larger mission, with a state weight so that the optional running term is compared too.
TEST(PeerAgreement, ZigzagWithStateWeight) {
  Problem<PlanarUav> problem = Build(bench::ZigzagMission(3, true, 60));
  problem.state_weight = State(1e-3, 1e-3, 1e-2);
  const Result<PlanarUav> core = SolveCore(problem);
  const IpoptPeerResult ipopt = SolveIpopt(problem);
  ExpectSameCostFunction(problem, core);
  ExpectSameOptimum(problem, core, ipopt);
}

// The benchmarks' 10-waypoint survey, as bench_peer runs it.
TEST(PeerAgreement, Zigzag10Waypoints) { Compare(bench::ZigzagMission(10, true, 180)); }

}  // namespace
}  // namespace mspddp::peer
