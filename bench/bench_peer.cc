// Core's MSPDDP solver against the Ipopt peer on the same problems, side by side. Each solver and
// case is a Google Benchmark repeated in the same run (5 repetitions unless
// --benchmark_repetitions says otherwise); the table at the end gives the medians and the ratio.
// Times are per solve: CPU time of the solving thread, and wall time. Ipopt's includes its setup
// (options, TNLP adapter), as a user calling it per plan would pay.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "bench/ipopt_peer.h"
#include "bench/missions.h"
#include "bench/zone_missions.h"
#include "core/airplane_mission.h"
#include "core/mission.h"
#include "core/solver.h"

namespace mspddp::bench {
namespace {

Problem<PlanarUav> BuildOrDie(const Mission& mission) {
  auto problem = BuildProblem(mission);
  if (!problem.ok()) {
    std::fprintf(stderr, "bench_peer: %s\n", std::string(problem.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(problem);
}

template <class Model>
void BM_Core(benchmark::State& state, const Problem<Model>& problem) {
  Solver<Model> solver;
  Result<Model> result;
  const SolveOptions options;
  absl::Status status = solver.Solve(problem, options, &result);  // warm-up
  for (auto _ : state) {
    status.Update(solver.Solve(problem, options, &result));
    // Not DoNotOptimize(result.cost): with GCC its "+m,r" constraint corrupts doubles
    // (google/benchmark#903). The solve is an opaque library call; this keeps its stores.
    benchmark::ClobberMemory();
  }
  if (!status.ok() || result.status != SolveStatus::kConverged) {
    state.SkipWithError(("core: " + std::string(status.message()) + result.message).c_str());
    return;
  }
  state.counters["cost"] = result.cost;
  state.counters["iters"] = result.iterations;
}

template <class Model>
void BM_Ipopt(benchmark::State& state, const Problem<Model>& problem) {
  peer::IpoptPeerOptions options;
  options.tolerance = 1e-10;  // tight enough for costs to agree to 1e-6 relative
  absl::StatusOr<peer::IpoptPeerResultOf<Model>> result;
  for (auto _ : state) {
    result = peer::SolveWithIpopt(problem, options);
    benchmark::ClobberMemory();
  }
  if (!result.ok() || !result->solved) {
    state.SkipWithError(
        ("ipopt: " + (result.ok() ? result->status : std::string(result.status().message())))
            .c_str());
    return;
  }
  state.counters["cost"] = result->cost;
  state.counters["iters"] = result->iterations;
}

// Zone missions: core's whole SolveMission (first iterate around the zones, augmented
// Lagrangian, chord tightening) against Ipopt on the same transcription with the zones as hard
// path constraints, from the same first iterate (StartAroundZones).
void BM_CoreMission(benchmark::State& state, const Mission& mission) {
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  absl::Status status = SolveMission(mission, {}, &solver, &result);  // warm-up
  for (auto _ : state) {
    status.Update(SolveMission(mission, {}, &solver, &result));
    benchmark::ClobberMemory();
  }
  if (!status.ok() || result.status != SolveStatus::kConverged) {
    state.SkipWithError(("core: " + std::string(status.message()) + result.message).c_str());
    return;
  }
  state.counters["cost"] = result.cost;
  state.counters["iters"] = result.iterations;
}

void BM_IpoptMission(benchmark::State& state, const Mission& mission) {
  Problem<PlanarUav> problem = BuildOrDie(mission);
  Result<PlanarUav> unused;
  if (!StartAroundZones(mission, &problem, &unused).ok()) {
    state.SkipWithError("no first iterate around the zones");
    return;
  }
  const MissionEndConstraints ends = EndConstraintsOf(mission, problem);
  peer::IpoptPeerOptions options;
  options.tolerance = 1e-10;
  absl::StatusOr<peer::IpoptPeerResult> result;
  for (auto _ : state) {
    result = peer::SolveWithIpopt(problem, ends.constraints, options);
    benchmark::ClobberMemory();
  }
  if (!result.ok() || !result->solved) {
    state.SkipWithError(
        ("ipopt: " + (result.ok() ? result->status : std::string(result.status().message())))
            .c_str());
    return;
  }
  state.counters["cost"] = result->cost;
  state.counters["iters"] = result->iterations;
}

struct Median {
  double cpu_ms = NAN;
  double real_ms = NAN;
  double cost = NAN;
  double iterations = NAN;
};

// The console output as usual, plus the side-by-side table of medians at the end.
class SideBySideReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const bool is_median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      if (!is_median && !single) continue;
      const std::string& name = run.run_name.function_name;  // "core/<case>" or "ipopt/<case>"
      const size_t slash = name.find('/');
      Median& median = medians_[name.substr(slash + 1)][name.substr(0, slash)];
      median.cpu_ms = run.GetAdjustedCPUTime();
      median.real_ms = run.GetAdjustedRealTime();
      median.cost = Counter(run, "cost");
      median.iterations = Counter(run, "iters");
      if (order_.empty() || order_.back() != name.substr(slash + 1)) {
        order_.push_back(name.substr(slash + 1));
      }
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf(
        "\nMedians per solve (ms), core MSPDDP vs Ipopt %s (MUMPS), same run:\n"
        "%-22s %10s %10s %10s %10s %9s %9s %12s %12s %9s %6s %6s\n",
        "3.11", "case", "core_cpu", "core_wall", "ipopt_cpu", "ipopt_wall", "ratio_cpu",
        "ratio_wall", "core_cost", "ipopt_cost", "rel_diff", "it_c", "it_i");
    for (const std::string& name : order_) {
      const Median& core = medians_[name]["core"];
      const Median& ipopt = medians_[name]["ipopt"];
      std::printf("%-22s %10.3f %10.3f %10.1f %10.1f %9.0f %9.0f %12.8f %12.8f %9.1e %6.0f %6.0f\n",
                  name.c_str(), core.cpu_ms, core.real_ms, ipopt.cpu_ms, ipopt.real_ms,
                  ipopt.cpu_ms / core.cpu_ms, ipopt.real_ms / core.real_ms, core.cost, ipopt.cost,
                  std::abs(core.cost - ipopt.cost) / std::abs(ipopt.cost), core.iterations,
                  ipopt.iterations);
    }
  }

 private:
  static double Counter(const Run& run, const char* key) {
    auto it = run.counters.find(key);
    return it == run.counters.end() ? NAN : it->second.value;
  }

  std::map<std::string, std::map<std::string, Median>> medians_;
  std::vector<std::string> order_;
};

template <class Model>
void RegisterProblem(const std::string& name, const Problem<Model>& problem) {
  benchmark::RegisterBenchmark(("core/" + name).c_str(), BM_Core<Model>, problem)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(("ipopt/" + name).c_str(), BM_Ipopt<Model>, problem)
      ->Unit(benchmark::kMillisecond);
}

void RegisterCase(const std::string& name, const Mission& mission) {
  RegisterProblem(name, BuildOrDie(mission));
}

// A mission with altitudes, flown by the Dubins airplane.
void RegisterAirplaneCase(const std::string& name, const Mission& mission) {
  auto problem = BuildAirplaneProblem(mission);
  if (!problem.ok()) {
    std::fprintf(stderr, "bench_peer: %s\n", std::string(problem.status().message()).c_str());
    std::exit(1);
  }
  RegisterProblem(name, *problem);
}

// Scenario 2 climbing from 0 m through 20 and 40 m to 30 m at up to 2 m/s either way.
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

// A 0.4 m/s crosswind from the south: 40 % of the paper's 1 m/s airspeed (a fixed-wing's 4 m/s
// could not be flown against at 1 m/s).
Mission InCrosswind(Mission m) {
  m.wind = {0.0, 0.4};
  return m;
}

void RegisterAll() {
  RegisterCase("scenario2_mspddp", PaperScenario2(true));
  RegisterCase("scenario2_msddp", PaperScenario2(false));
  // The paper's start, 18 s for every segment (the default starts from each leg's biarc).
  Mission from_18s = PaperScenario2(true);
  from_18s.initial_segment_duration_s = kPaperSegmentDuration_s;
  RegisterCase("scenario2_mspddp_from_18s", from_18s);
  RegisterCase("scenario1_case1", PaperScenario1(1));
  RegisterCase("zigzag_10_waypoints", ZigzagMission(10, true, 180));
  RegisterCase("zigzag_30_waypoints", ZigzagMission(30, true, 180));
  RegisterAirplaneCase("scenario2_3d", Scenario2WithAltitudes());
  RegisterCase("scenario2_crosswind", InCrosswind(PaperScenario2(true)));
  RegisterAirplaneCase("scenario2_3d_crosswind", InCrosswind(Scenario2WithAltitudes()));
  benchmark::RegisterBenchmark("core/scenario2_4zones", BM_CoreMission, Scenario2WithZones())
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ipopt/scenario2_4zones", BM_IpoptMission, Scenario2WithZones())
      ->Unit(benchmark::kMillisecond);
}

}  // namespace
}  // namespace mspddp::bench

int main(int argc, char** argv) {
  // Default to repetitions with medians only, unless the command line chooses.
  std::vector<char*> args(argv, argv + argc);
  bool repetitions_given = false;
  for (int i = 1; i < argc; ++i) {
    repetitions_given |= std::string(argv[i]).rfind("--benchmark_repetitions", 0) == 0;
  }
  static char kRepetitions[] = "--benchmark_repetitions=5";
  static char kAggregatesOnly[] = "--benchmark_report_aggregates_only=true";
  if (!repetitions_given) {
    args.push_back(kRepetitions);
    args.push_back(kAggregatesOnly);
  }
  int count = static_cast<int>(args.size());
  mspddp::bench::RegisterAll();
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  mspddp::bench::SideBySideReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
