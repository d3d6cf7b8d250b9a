// Solves a mission with the Ipopt peer and prints the optimum, for comparison with core's solver.
//   ipopt_peer [--scenario2 | --scenario1 CASE | --zigzag WAYPOINTS] [--fixed] [--continuous]
//   [--steps N]
//              [--tol TOL] [--derivative-test] [--print-level L]

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/ipopt_peer.h"
#include "bench/missions.h"
#include "core/angles.h"
#include "core/mission.h"

namespace {

int Usage(const char* message) {
  std::fprintf(stderr,
               "ipopt_peer: %s\nusage: ipopt_peer [--scenario2 | --scenario1 CASE | --zigzag "
               "WAYPOINTS] [--fixed] [--continuous] [--steps N] [--tol TOL] [--derivative-test] "
               "[--print-level L]\n",
               message);
  return 2;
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
  enum class Kind { kScenario2, kScenario1, kZigzag } kind = Kind::kScenario2;
  int number = 0;
  bool fixed = false;
  bool continuous = false;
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
    } else if (arg == "--continuous") {
      continuous = true;
    } else if (arg == "--fixed") {
      fixed = true;
    } else if (arg == "--steps" && has_value) {
      if (!ParseInt(argv[++i], &steps) || steps < 1) return Usage("--steps takes a count >= 1");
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
  }
  mission.free_durations = !fixed;
  mission.steps_per_segment = steps;
  if (continuous) mission.shooting = mspddp::ShootingMode::kContinuous;
  auto problem = mspddp::BuildProblem(mission);
  if (!problem.ok()) return Usage(std::string(problem.status().message()).c_str());
  auto result = mspddp::peer::SolveWithIpopt(*problem, options);
  if (!result.ok()) {
    std::fprintf(stderr, "ipopt_peer: %s\n", std::string(result.status().message()).c_str());
    return 1;
  }
  std::printf("status %s, %d iterations, %.3f ms\ncost %.9f, max Euler defect %.2e\n",
              result->status.c_str(), result->iterations, result->solve_time_ms, result->cost,
              result->max_constraint_violation);
  for (size_t j = 0; j < result->durations_s.size(); ++j) {
    const auto& e = result->end_defects[j];
    std::printf("segment %zu: duration %.6f s, end defect (%.3e m, %.3e m, %.3e rad)\n", j,
                result->durations_s[j], e[0], e[1], e[2]);
  }
  return result->solved ? 0 : 1;
}
