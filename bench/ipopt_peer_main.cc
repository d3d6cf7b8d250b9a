// Solves a mission with the Ipopt peer and prints the optimum, for comparison with core's solver.
//   ipopt_peer [--scenario2 | --scenario1 CASE | --zigzag WAYPOINTS | --hard KIND SEED]
//              [--fixed] [--continuous] [--steps N] [--tol TOL] [--derivative-test]
//              [--print-level L] [--straight-line] [--core] [--trace] [--wind EAST NORTH]
//              [--altitudes]
// --hard: bench::HardMission (KIND 0 sharp turns, 1 behind, 2 random walk), solved as the server
// does (continuous, hard targets: the mission's end constraints). --straight-line: Ipopt starts
// from a straight line through the waypoints instead of core's first iterate. --core: also solve
// with core's SolveMission and print its cost and durations, and core's solve without the
// constraints (the penalties alone: the first inner solve, where the multi-start decides), with
// --trace its iterations. --wind: a constant wind, m/s. --altitudes (with --scenario2): the
// Dubins airplane on scenario 2 climbing 0, 20, 40, 30 m at up to 2 m/s either way, its end
// constraints MakeMissionConstraints's (no zones); --core then solves with SolveAirplaneMission.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/ipopt_peer.h"
#include "bench/missions.h"
#include "core/airplane_mission.h"
#include "core/angles.h"
#include "core/mission.h"
#include "core/mission_constraints.h"
#include "core/solver.h"

namespace {

int Usage(const char* message) {
  std::fprintf(stderr,
               "ipopt_peer: %s\nusage: ipopt_peer [--scenario2 | --scenario1 CASE | --zigzag "
               "WAYPOINTS | --hard KIND SEED] [--fixed] [--continuous] [--steps N] [--tol TOL] "
               "[--derivative-test] [--print-level L] [--straight-line] [--core] [--trace] "
               "[--wind EAST NORTH] [--altitudes]\n",
               message);
  return 2;
}

// The airplane's run: core's SolveAirplaneMission (with --core) and Ipopt under the mission's end
// constraints.
int RunAirplane(const mspddp::Mission& mission, const mspddp::peer::IpoptPeerOptions& options,
                bool core) {
  auto problem = mspddp::BuildAirplaneProblem(mission);
  if (!problem.ok()) return Usage(std::string(problem.status().message()).c_str());
  mspddp::MissionConstraints<mspddp::DubinsAirplane> ends;
  mspddp::MakeMissionConstraints(mission, *problem, &ends);
  if (core) {
    mspddp::Solver<mspddp::DubinsAirplane> solver;
    mspddp::Result<mspddp::DubinsAirplane> plan;
    if (auto status = mspddp::SolveAirplaneMission(mission, {}, &solver, &plan); !status.ok()) {
      return Usage(std::string(status.message()).c_str());
    }
    std::printf("core: %s, %d iterations, %.3f ms, cost %.9f, max defect %.2e %s\n",
                mspddp::SolveStatusName(plan.status), plan.iterations, plan.solve_time_ms,
                plan.cost, plan.max_defect, plan.message.c_str());
    for (size_t j = 0; j < plan.segments.size(); ++j) {
      std::printf("core segment %zu: duration %.6f s, end z %.4f m\n", j,
                  plan.segments[j].duration_s, plan.segments[j].end_state[3]);
    }
  }
  auto result = mspddp::peer::SolveWithIpopt(*problem, ends.constraints, options);
  if (!result.ok()) {
    std::fprintf(stderr, "ipopt_peer: %s\n", std::string(result.status().message()).c_str());
    return 1;
  }
  std::printf("status %s, %d iterations, %.3f ms\ncost %.9f, max constraint violation %.2e\n",
              result->status.c_str(), result->iterations, result->solve_time_ms, result->cost,
              result->max_constraint_violation);
  for (size_t j = 0; j < result->durations_s.size(); ++j) {
    const auto& e = result->end_defects[j];
    std::printf("segment %zu: duration %.6f s, end defect (%.3e m, %.3e m, %.3e rad, %.3e m)\n", j,
                result->durations_s[j], e[0], e[1], e[2], e[3]);
  }
  return result->solved ? 0 : 1;
}

bool ParseInt(const char* text, int* value) {
  char* end = nullptr;
  const long parsed = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || parsed < 0 || parsed > 1000000) return false;
  *value = static_cast<int>(parsed);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  enum class Kind { kScenario2, kScenario1, kZigzag, kHard } kind = Kind::kScenario2;
  int number = 0;
  int seed = 0;
  bool core = false;
  bool trace = false;
  bool steps_given = false;
  bool fixed = false;
  bool continuous = false;
  bool altitudes = false;
  mspddp::Wind wind;
  int steps = 180;
  mspddp::peer::IpoptPeerOptions options;
  options.tolerance = 1e-10;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--scenario2") {
      kind = Kind::kScenario2;
    } else if (arg == "--scenario1" && has_value) {
      kind = Kind::kScenario1;
      if (!ParseInt(argv[++i], &number) || number < 1 || number > 6) {
        return Usage("--scenario1 takes a case 1..6");
      }
    } else if (arg == "--zigzag" && has_value) {
      kind = Kind::kZigzag;
      if (!ParseInt(argv[++i], &number)) return Usage("--zigzag takes a waypoint count");
    } else if (arg == "--hard" && i + 2 < argc) {
      kind = Kind::kHard;
      if (!ParseInt(argv[++i], &number) || number > 2 || !ParseInt(argv[++i], &seed)) {
        return Usage("--hard takes a kind 0..2 and a seed");
      }
    } else if (arg == "--straight-line") {
      options.start = mspddp::peer::PeerStart::kStraightLine;
    } else if (arg == "--core") {
      core = true;
    } else if (arg == "--trace") {
      core = trace = true;
    } else if (arg == "--continuous") {
      continuous = true;
    } else if (arg == "--altitudes") {
      altitudes = true;
    } else if (arg == "--wind" && i + 2 < argc) {
      wind.east_m_s = std::strtod(argv[++i], nullptr);
      wind.north_m_s = std::strtod(argv[++i], nullptr);
    } else if (arg == "--fixed") {
      fixed = true;
    } else if (arg == "--steps" && has_value) {
      if (!ParseInt(argv[++i], &steps) || steps < 1) return Usage("--steps takes a count >= 1");
      steps_given = true;
    } else if (arg == "--tol" && has_value) {
      options.tolerance = std::strtod(argv[++i], nullptr);
    } else if (arg == "--derivative-test") {
      options.derivative_test = "second-order";
      options.print_level = 4;
    } else if (arg == "--print-level" && has_value) {
      if (!ParseInt(argv[++i], &options.print_level)) return Usage("bad --print-level");
    } else {
      return Usage(("unknown or incomplete argument " + arg).c_str());
    }
  }
  mspddp::Mission mission;
  switch (kind) {
    case Kind::kScenario2:
      mission = mspddp::PaperScenario2(!fixed);
      break;
    case Kind::kScenario1:
      mission = mspddp::PaperScenario1(number);
      break;
    case Kind::kZigzag:
      mission = mspddp::bench::ZigzagMission(number, !fixed, steps);
      break;
    case Kind::kHard:
      mission = mspddp::bench::HardMission(static_cast<mspddp::bench::HardMissionKind>(number),
                                           static_cast<std::uint32_t>(seed), 50);
      if (!steps_given) steps = 50;
      break;
  }
  mission.free_durations = !fixed;
  mission.steps_per_segment = steps;
  if (continuous) mission.shooting = mspddp::ShootingMode::kContinuous;
  mission.wind = wind;
  if (altitudes) {
    if (kind != Kind::kScenario2) return Usage("--altitudes is for --scenario2");
    mission.start.z_m = 0;
    mission.waypoints[0].z_m = 20;
    mission.waypoints[1].z_m = 40;
    mission.goal.z_m = 30;
    mission.max_climb_rate_m_s = 2;
    mission.max_sink_rate_m_s = 2;
    return RunAirplane(mission, options, core);
  }
  auto problem = mspddp::BuildProblem(mission);
  if (!problem.ok()) return Usage(std::string(problem.status().message()).c_str());
  const mspddp::bench::MissionEndConstraints ends =
      mspddp::bench::EndConstraintsOf(mission, *problem);
  if (kind == Kind::kHard) {
    std::printf("start (0, 0, 0)\n");
    for (const mspddp::Pose2D& p : mission.waypoints) {
      std::printf("waypoint (%.3f, %.3f, %.1f)\n", p.x_m, p.y_m, p.heading_deg);
    }
    std::printf("goal (%.3f, %.3f, %.1f)\n", mission.goal.x_m, mission.goal.y_m,
                mission.goal.heading_deg);
  }
  if (core) {
    mspddp::Solver<mspddp::PlanarUav> solver;
    mspddp::Result<mspddp::PlanarUav> plan;
    if (auto status = mspddp::SolveMission(mission, {}, &solver, &plan); !status.ok()) {
      return Usage(std::string(status.message()).c_str());
    }
    std::printf("core: %s, %d iterations, cost %.9f, max defect %.2e %s\n",
                mspddp::SolveStatusName(plan.status), plan.iterations, plan.cost, plan.max_defect,
                plan.message.c_str());
    // The first inner solve's problem alone (the penalties, no outer iterations): where the
    // multi-start decides whether to retry.
    mspddp::Result<mspddp::PlanarUav> soft;
    mspddp::SolveOptions soft_options;
    if (trace) {
      soft_options.on_iteration = [](const mspddp::IterationInfo& info) {
        std::printf(
            "  iteration %d: merit %.6g, cost %.6g, max defect %.3e, step %.3g, reg %.1e,"
            " durations",
            info.iteration, info.merit, info.cost, info.max_defect, info.step_size,
            info.regularization);
        for (double d : info.durations_s) std::printf(" %.3f", d);
        std::printf("\n");
      };
    }
    if (auto status = solver.Solve(*problem, soft_options, &soft); !status.ok()) return 1;
    std::printf("core without constraints (penalties W): cost %.9f, max defect %.3e\n", soft.cost,
                soft.max_defect);
    for (size_t j = 0, point = 0; j < soft.segments.size(); ++j) {
      const double turned = soft.segments[j].end_state[2] - soft.states[point][2];
      point += problem->segments[j].steps;
      std::printf("  segment %zu: duration %.6f s, turned %.1f deg, end defect %.3e\n", j,
                  soft.segments[j].duration_s, mspddp::RadToDeg(turned),
                  soft.segments[j].end_defect.lpNorm<Eigen::Infinity>());
    }
    size_t point = 0;
    for (size_t j = 0; j < plan.segments.size(); ++j) {
      // The heading turned through along the segment (unwrapped: a loop shows as +-360 deg more).
      const size_t end = point + problem->segments[j].steps;
      const double turned = plan.segments[j].end_state[2] - plan.states[point][2];
      point = end;
      std::printf("core segment %zu: duration %.6f s (started %.6f s), turned %.1f deg\n", j,
                  plan.segments[j].duration_s, plan.segments[j].initial_duration_s,
                  mspddp::RadToDeg(turned));
    }
  }
  auto result = mspddp::peer::SolveWithIpopt(*problem, ends.constraints, options);
  if (!result.ok()) {
    std::fprintf(stderr, "ipopt_peer: %s\n", std::string(result.status().message()).c_str());
    return 1;
  }
  std::printf("status %s, %d iterations, %.3f ms\ncost %.9f, max Euler defect %.2e\n",
              result->status.c_str(), result->iterations, result->solve_time_ms, result->cost,
              result->max_constraint_violation);
  for (size_t j = 0; j < result->durations_s.size(); ++j) {
    const auto& e = result->end_defects[j];
    const int steps_j = problem->segments[j].steps;
    const auto nlp = mspddp::peer::PlanarUavTranscription::Create(*problem, ends.constraints);
    const double* x = result->solution.data();
    const double turned = x[nlp->StateIndex(static_cast<int>(j), steps_j) + 2] -
                          x[nlp->StateIndex(static_cast<int>(j), 0) + 2];
    std::printf(
        "segment %zu: duration %.6f s, end defect (%.3e m, %.3e m, %.3e rad), turned %.1f deg\n", j,
        result->durations_s[j], e[0], e[1], e[2], mspddp::RadToDeg(turned));
  }
  return result->solved ? 0 : 1;
}
