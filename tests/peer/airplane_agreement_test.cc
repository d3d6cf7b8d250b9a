// Core's solver and the Ipopt peer on the Dubins airplane (altitudes, climb rate) and in wind:
// the same cost function (core's result evaluated in the transcription, whose dynamics are its
// own, not the model's) and the same optimum (cost to 1e-6 relative, durations to 1e-4 s, as
// tests/peer/agreement_test.cc), from core's first iterate and from Ipopt's own straight line.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "bench/ipopt_peer.h"
#include "core/airplane_mission.h"
#include "core/augmented_lagrangian.h"
#include "core/mission.h"
#include "core/mission_constraints.h"
#include "core/solver.h"

namespace mspddp::peer {
namespace {

constexpr double kCostRelTolerance = 1e-6;
constexpr double kDurationTolerance_s = 1e-4;
constexpr double kDefectTolerance = 1e-5;
// With Ipopt's bound relaxation off (IpoptPeerOptions::bound_relax_factor 0) and no constraints:
// the 3D optima put every duration on its 38 s bound, where the relaxed problem's cost is ~1e-8
// relative lower; on the bounds both agree to ~2e-12.
constexpr double kOnBoundsCostRelTolerance = 1e-10;
// Under hard targets as tests/peer/constrained_agreement_test.cc: core's augmented Lagrangian
// meets them to its 1e-6 tolerance.
constexpr double kHardDefectTolerance = 1e-4;

// Scenario 2 climbing from 0 m through 20 and 40 m to 30 m, at up to 2 m/s either way.
Mission Scenario2WithAltitudes() {
  Mission m = PaperScenario2(true);
  m.start.z_m = 0;
  m.waypoints[0].z_m = 20;
  m.waypoints[1].z_m = 40;
  m.goal.z_m = 30;
  m.max_climb_rate_m_s = 2;
  m.max_sink_rate_m_s = 2;
  return m;
}

// A crosswind from the south: 0.4 m/s, 40 % of the paper's 1 m/s airspeed (a 4 m/s wind, typical
// for a 15 m/s fixed-wing, could not be flown against at 1 m/s).
Mission InCrosswind(Mission m) {
  m.wind = {0.0, 0.4};
  return m;
}

Problem<PlanarUav> PlanarProblem(const Mission& mission) {
  auto problem = BuildProblem(mission);
  EXPECT_TRUE(problem.ok()) << problem.status();
  return *problem;
}

Problem<DubinsAirplane> AirplaneProblem(const Mission& mission) {
  auto problem = BuildAirplaneProblem(mission);
  EXPECT_TRUE(problem.ok()) << problem.status();
  return *problem;
}

template <class Model>
Result<Model> SolveCore(const Problem<Model>& problem) {
  Solver<Model> solver;
  auto result = solver.Solve(problem, SolveOptions());
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return {};
  EXPECT_EQ(result->status, SolveStatus::kConverged) << result->message;
  return *result;
}

template <class Model>
IpoptPeerResultOf<Model> SolveIpopt(
    const Problem<Model>& problem, const EndConstraints<Model>& constraints, PeerStart start,
    double bound_relax_factor = IpoptPeerOptions().bound_relax_factor) {
  IpoptPeerOptions options;
  options.tolerance = 1e-10;
  options.start = start;
  options.bound_relax_factor = bound_relax_factor;
  auto result = SolveWithIpopt(problem, constraints, options);
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return {};
  EXPECT_TRUE(result->solved) << result->status;
  // Ipopt relaxes its bounds by bound_relax_factor (1e-8): a climb rate at its limit may end
  // that far beyond it, the constraints within it.
  EXPECT_LT(result->max_constraint_violation, 1e-9);
  return *result;
}

// The model's dynamics written out for the test (core's Derivative is what is checked here, and
// the transcription has its own).
template <class Model>
typename Model::State Rate(const Model& model, const typename Model::State& x,
                           const typename Model::Control& u) {
  typename Model::State f;
  f[0] = model.speed_m_s * std::cos(x[2]) + model.wind_x_m_s;
  f[1] = model.speed_m_s * std::sin(x[2]) + model.wind_y_m_s;
  f[2] = u[0] / model.speed_m_s;
  if constexpr (Model::kStateDim == 4) f[3] = u[1];
  return f;
}

// Core's controls and durations as a point of the transcription, states rolled out by Euler (so
// the defects vanish), checked against core's own trajectory; then the transcription's cost and
// end defects there against core's.
template <class Model>
void ExpectSameCostFunction(const Problem<Model>& problem, const Result<Model>& core,
                            const EndConstraints<Model>& constraints = {}) {
  using State = typename Model::State;
  auto nlp = Transcription<Model>::Create(problem, constraints);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  ASSERT_EQ(core.segments.size(), problem.segments.size());
  ASSERT_GE(core.states.size(), static_cast<size_t>(problem.TotalSteps()));
  std::vector<double> x(nlp->num_variables());
  size_t point = 0;
  for (int j = 0; j < nlp->num_segments(); ++j) {
    const Segment<Model>& segment = problem.segments[j];
    const double duration_s = core.segments[j].duration_s;
    x[nlp->DurationIndex(j)] = duration_s;
    State state = j == 0 ? problem.start : problem.segments[j - 1].target;
    if (problem.shooting == ShootingMode::kContinuous) state = core.states[point];
    for (int k = 0; k <= segment.steps; ++k) {
      for (int i = 0; i < Model::kStateDim; ++i) x[nlp->StateIndex(j, k) + i] = state[i];
      if (k == segment.steps) break;
      ASSERT_LT((core.states[point] - state).template lpNorm<Eigen::Infinity>(), 1e-9)
          << "segment " << j << " step " << k;
      const typename Model::Control u = core.controls[point++];
      for (int c = 0; c < Model::kControlDim; ++c) x[nlp->ControlIndex(j, k) + c] = u[c];
      state += duration_s / segment.steps * Rate(problem.model, state, u);
    }
  }
  EXPECT_NEAR(nlp->Objective(x.data()), core.cost, 1e-12 * (1 + core.cost));
  for (int j = 0; j < nlp->num_segments(); ++j) {
    EXPECT_LT((nlp->EndDefect(x.data(), j) - core.segments[j].end_defect).norm(), 1e-12) << j;
  }
}

template <class Model>
void ExpectSameOptimum(const Problem<Model>& problem, const Result<Model>& core,
                       const IpoptPeerResultOf<Model>& ipopt, double defect_tolerance,
                       const char* name) {
  ASSERT_EQ(core.segments.size(), problem.segments.size());
  ASSERT_EQ(ipopt.durations_s.size(), problem.segments.size());
  EXPECT_NEAR(core.cost, ipopt.cost, kCostRelTolerance * ipopt.cost)
      << "core " << core.cost << " vs Ipopt " << ipopt.cost;
  std::string durations;
  double max_duration_difference_s = 0.0;
  for (size_t j = 0; j < problem.segments.size(); ++j) {
    EXPECT_NEAR(core.segments[j].duration_s, ipopt.durations_s[j], kDurationTolerance_s)
        << "segment " << j;
    max_duration_difference_s = std::max(
        max_duration_difference_s, std::abs(core.segments[j].duration_s - ipopt.durations_s[j]));
    EXPECT_LT(
        (core.segments[j].end_defect - ipopt.end_defects[j]).template lpNorm<Eigen::Infinity>(),
        defect_tolerance)
        << "segment " << j;
    absl::StrAppendFormat(&durations, " %.6f", ipopt.durations_s[j]);
  }
  // The measured agreement, for the record (docs/performance.md's peer section).
  std::printf("| %s | core %.10f | Ipopt %.10f | %.2e | %.1e s | durations%s | iters %d / %d |\n",
              name, core.cost, ipopt.cost, (core.cost - ipopt.cost) / ipopt.cost,
              max_duration_difference_s, durations.c_str(), core.iterations, ipopt.iterations);
}

// Unconstrained: core's Solver and Ipopt, from core's first iterate and from the straight line.
template <class Model>
void Compare(const Problem<Model>& problem, const std::string& name) {
  const Result<Model> core = SolveCore(problem);
  ExpectSameCostFunction(problem, core);
  for (PeerStart start : {PeerStart::kCoreFirstIterate, PeerStart::kStraightLine}) {
    const IpoptPeerResultOf<Model> ipopt = SolveIpopt(problem, EndConstraints<Model>{}, start);
    const std::string label =
        name + (start == PeerStart::kStraightLine ? " (Ipopt from the line)" : "");
    ExpectSameOptimum(problem, core, ipopt, kDefectTolerance, label.c_str());
  }
  // On the bounds themselves (Ipopt's relaxation off): where durations end at their bounds, the
  // ~1e-8 of the relaxed problem's cost goes.
  const IpoptPeerResultOf<Model> exact =
      SolveIpopt(problem, EndConstraints<Model>{}, PeerStart::kCoreFirstIterate, 0.0);
  ExpectSameOptimum(problem, core, exact, kDefectTolerance,
                    (name + " (Ipopt on the bounds)").c_str());
  EXPECT_NEAR(core.cost, exact.cost, kOnBoundsCostRelTolerance * exact.cost);
}

// Both start from the same first iterate, in 3D and in wind: core stopped before its first step
// returns it.
TEST(PeerAirplaneAgreement, SameInitialPoint) {
  const Problem<DubinsAirplane> problem = AirplaneProblem(InCrosswind(Scenario2WithAltitudes()));
  SolveOptions options;
  options.max_iterations = 0;
  Solver<DubinsAirplane> solver;
  auto core = solver.Solve(problem, options);
  ASSERT_TRUE(core.ok()) << core.status();
  auto nlp = AirplaneTranscription::Create(problem);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  std::vector<double> x(nlp->num_variables());
  nlp->InitialPoint(x.data());
  ASSERT_GE(core->controls.size(), static_cast<size_t>(problem.TotalSteps()));
  size_t point = 0;
  for (int j = 0; j < nlp->num_segments(); ++j) {
    EXPECT_EQ(x[nlp->DurationIndex(j)], core->segments[j].duration_s);
    for (int k = 0; k < problem.segments[j].steps; ++k, ++point) {
      for (int c = 0; c < 2; ++c) {
        EXPECT_NEAR(x[nlp->ControlIndex(j, k) + c], core->controls[point][c], 1e-15);
      }
      for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(x[nlp->StateIndex(j, k) + i], core->states[point][i], 1e-12);
      }
    }
  }
  EXPECT_NEAR(nlp->Objective(x.data()), core->cost, 1e-12 * core->cost);
}

// (a) Scenario 2 with altitudes 0, 20, 40, 30 m.
TEST(PeerAirplaneAgreement, Scenario2WithAltitudes) {
  Compare(AirplaneProblem(Scenario2WithAltitudes()), "scenario2_3d");
}

// (b) Planar scenario 2 in the crosswind.
TEST(PeerAirplaneAgreement, Scenario2PlanarInCrosswind) {
  Compare(PlanarProblem(InCrosswind(PaperScenario2(true))), "scenario2_crosswind");
}

// (c) The 3D scenario in the crosswind.
TEST(PeerAirplaneAgreement, Scenario2WithAltitudesInCrosswind) {
  Compare(AirplaneProblem(InCrosswind(Scenario2WithAltitudes())), "scenario2_3d_crosswind");
}

// At a single altitude the airplane flies the planar model's path: the same optimum as the
// planar problem, z and w staying 0.
TEST(PeerAirplaneAgreement, LevelFlightIsThePlanarOptimum) {
  Mission level = InCrosswind(Scenario2WithAltitudes());
  level.start.z_m = level.waypoints[0].z_m = level.waypoints[1].z_m = level.goal.z_m = 10;
  const Problem<DubinsAirplane> problem = AirplaneProblem(level);
  const AirplanePeerResult airplane =
      SolveIpopt(problem, EndConstraints<DubinsAirplane>{}, PeerStart::kCoreFirstIterate);
  const IpoptPeerResult planar =
      SolveIpopt(PlanarProblem(InCrosswind(PaperScenario2(true))), EndConstraints<PlanarUav>{},
                 PeerStart::kCoreFirstIterate);
  EXPECT_NEAR(airplane.cost, planar.cost, 1e-9 * planar.cost);
  ASSERT_EQ(airplane.durations_s.size(), planar.durations_s.size());
  for (size_t j = 0; j < planar.durations_s.size(); ++j) {
    EXPECT_NEAR(airplane.durations_s[j], planar.durations_s[j], 1e-6) << j;
    EXPECT_NEAR(airplane.end_defects[j][3], 0.0, 1e-9) << j;
  }
}

// (d) The 3D scenario in the crosswind flown continuously with every target hard: core's
// augmented Lagrangian on SolveMission's end constraints against Ipopt with them as NLP
// constraints.
TEST(PeerAirplaneAgreement, Scenario2WithAltitudesInCrosswindContinuousHard) {
  Mission mission = InCrosswind(Scenario2WithAltitudes());
  mission.shooting = ShootingMode::kContinuous;
  mission.hard_waypoints = true;
  mission.goal_spec.hard = true;
  const Problem<DubinsAirplane> problem = AirplaneProblem(mission);
  MissionConstraints<DubinsAirplane> ends;
  MakeMissionConstraints(mission, problem, &ends);
  ASSERT_TRUE(ends.any);
  for (const auto& mask : ends.constraints.equal) {
    EXPECT_EQ(mask, DubinsAirplane::State::Ones());  // x, y, heading and z all hard
  }
  Solver<DubinsAirplane> solver;
  Result<DubinsAirplane> core;
  EndMultipliers<DubinsAirplane> core_multipliers;
  ASSERT_TRUE(SolveWithEndConstraints(&solver, problem, ends.constraints, SolveOptions(),
                                      MissionAlOptions(mission), &core, &core_multipliers)
                  .ok());
  ASSERT_EQ(core.status, SolveStatus::kConverged) << core.message;
  ExpectSameCostFunction(problem, core, ends.constraints);
  std::printf("core: %d inner iterations, largest end defect %.1e\n", core.iterations,
              core.max_defect);
  for (PeerStart start : {PeerStart::kCoreFirstIterate, PeerStart::kStraightLine}) {
    const AirplanePeerResult ipopt = SolveIpopt(problem, ends.constraints, start);
    ExpectSameOptimum(problem, core, ipopt, kHardDefectTolerance,
                      start == PeerStart::kStraightLine
                          ? "scenario2_3d_crosswind_continuous_hard (Ipopt from the line)"
                          : "scenario2_3d_crosswind_continuous_hard");
    for (const auto& defect : ipopt.end_defects) {
      EXPECT_LT(defect.lpNorm<Eigen::Infinity>(), 1e-9);
    }
  }
  const AirplanePeerResult exact =
      SolveIpopt(problem, ends.constraints, PeerStart::kCoreFirstIterate, 0.0);
  ExpectSameOptimum(problem, core, exact, kHardDefectTolerance,
                    "scenario2_3d_crosswind_continuous_hard (Ipopt on the bounds)");
}

}  // namespace
}  // namespace mspddp::peer
