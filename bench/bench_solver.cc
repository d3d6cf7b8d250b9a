// Core solver benchmarks: scenario 2 (MSPDDP and MSDDP), scaling in the steps per segment and in
// the number of waypoints, and heap allocations on a warmed-up solver instance.
// Times are CPU time of the solving thread (Google Benchmark's default); the counters are:
//   iters            solver iterations per solve
//   per_iter         time per solver iteration (s)
//   per_step_iter    time per solver iteration per trajectory step (s)
//   allocs_per_solve heap allocations in one solve (warm instance, result storage reused)
//   allocs_per_iter  heap allocations between the first and the last accepted iteration,
//                    divided by the iterations in between
// The model3d/* rows solve scenario 2 planar and with altitudes (the Dubins airplane), in still
// air and in a 0.4 m/s crosswind, in the same run; the table at the end gives their medians and
// the 3D/planar ratios.
// The *_parallel rows run 1 and 2 threads at once and report solves/s over wall-clock time.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bench/alloc_counter.h"
#include "bench/missions.h"
#include "bench/zone_missions.h"
#include "core/airplane_mission.h"
#include "core/dubins_airplane.h"
#include "core/mission.h"
#include "core/parallel_help.h"
#include "core/solver.h"
#include "core/warm_start.h"
#include "core/zone_guess.h"

namespace mspddp::bench {
namespace {

Problem<PlanarUav> BuildOrDie(const Mission& mission) {
  auto problem = BuildProblem(mission);
  if (!problem.ok()) {
    std::fprintf(stderr, "bench_solver: %s\n", std::string(problem.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(problem);
}

Problem<DubinsAirplane> BuildAirplaneOrDie(const Mission& mission) {
  auto problem = BuildAirplaneProblem(mission);
  if (!problem.ok()) {
    std::fprintf(stderr, "bench_solver: %s\n", std::string(problem.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(problem);
}

template <class Model>
void SolveOrDie(Solver<Model>& solver, const Problem<Model>& problem, const SolveOptions& options,
                Result<Model>* result) {
  if (absl::Status status = solver.Solve(problem, options, result); !status.ok()) {
    std::fprintf(stderr, "bench_solver: %s\n", std::string(status.message()).c_str());
    std::exit(1);
  }
}

struct AllocationCount {
  double per_solve = 0.0;
  double per_iteration = 0.0;
};

// One more solve on the warm instance, with snapshots of the allocation count at every iteration.
template <class Model>
AllocationCount CountAllocations(Solver<Model>& solver, const Problem<Model>& problem,
                                 Result<Model>* result) {
  long long first = -1, last = -1;
  int first_iteration = 0, last_iteration = 0;
  SolveOptions options;
  options.on_iteration = [&](const IterationInfo& info) {
    const long long now = HeapAllocations();
    if (first < 0) {
      first = now;
      first_iteration = info.iteration;
    }
    last = now;
    last_iteration = info.iteration;
  };
  const long long before = HeapAllocations();
  SolveOrDie(solver, problem, options, result);
  AllocationCount count;
  count.per_solve = static_cast<double>(HeapAllocations() - before);
  if (last_iteration > first_iteration) {
    count.per_iteration = static_cast<double>(last - first) / (last_iteration - first_iteration);
  }
  return count;
}

template <class Model>
void BM_Solve(benchmark::State& state, const Problem<Model>& problem) {
  Solver<Model> solver;
  Result<Model> result;
  const SolveOptions options;
  SolveOrDie(solver, problem, options, &result);  // warm-up: sizes the workspace and the result
  for (auto _ : state) {
    SolveOrDie(solver, problem, options, &result);
    // Not DoNotOptimize(result.cost): with GCC its "+m,r" constraint corrupts doubles
    // (google/benchmark#903). The solve is an opaque library call; this keeps its stores.
    benchmark::ClobberMemory();
  }
  if (result.status != SolveStatus::kConverged) {
    state.SkipWithError(("not converged: " + result.message).c_str());
    return;
  }
  const AllocationCount allocations = CountAllocations(solver, problem, &result);
  const double iterations = result.iterations;
  using benchmark::Counter;
  state.counters["iters"] = iterations;
  state.counters["per_iter"] =
      Counter(iterations, Counter::kIsIterationInvariantRate | Counter::kInvert);
  state.counters["per_step_iter"] = Counter(iterations * problem.TotalSteps(),
                                            Counter::kIsIterationInvariantRate | Counter::kInvert);
  state.counters["cost"] = result.cost;
  state.counters["steps"] = problem.TotalSteps();
  state.counters["allocs_per_solve"] = allocations.per_solve;
  state.counters["allocs_per_iter"] = allocations.per_iteration;
}

// Solves on 1 and on 2 threads at once, each thread with its own instance, as the server's
// workers do: solves/s (items_per_second, summed over the threads, wall-clock time) is what the
// cores give a worker pool with nothing else running, the ceiling of the server's 2-worker
// against 1-worker throughput (docs/load.md).
void BM_SolveInParallel(benchmark::State& state, const Problem<PlanarUav>& problem) {
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  const SolveOptions options;
  SolveOrDie(solver, problem, options, &result);
  for (auto _ : state) {
    SolveOrDie(solver, problem, options, &result);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

// A whole mission as the server solves it (SolveMission: with the augmented Lagrangian around
// the solver where a target is hard or has an acceptance radius).
void BM_SolveMission(benchmark::State& state, const Mission& mission, const SolveOptions& options) {
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  const auto solve = [&] {
    if (absl::Status status = SolveMission(mission, options, &solver, &result); !status.ok()) {
      std::fprintf(stderr, "bench_solver: %s\n", std::string(status.message()).c_str());
      std::exit(1);
    }
  };
  solve();
  for (auto _ : state) {
    solve();
    benchmark::ClobberMemory();
  }
  if (result.status != SolveStatus::kConverged) {
    state.SkipWithError(("not converged: " + result.message).c_str());
    return;
  }
  state.counters["iters"] = result.iterations;
  state.counters["cost"] = result.cost;
  state.counters["max_defect"] = result.max_defect;
  if (mission.warm_start) {
    int kept = 0;
    for (const auto& segment : result.segments) kept += segment.kept;
    state.counters["kept"] = kept;
  }
}

// The first iterate around a mission's zones alone (core/zone_guess.h), the part of
// BM_SolveMission's time before the solver starts.
void BM_GuessAroundZones(benchmark::State& state, const Mission& mission) {
  for (auto _ : state) {
    absl::StatusOr<ZoneGuess> guess = GuessAroundZones(mission);
    if (!guess.ok()) {
      state.SkipWithError(std::string(guess.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(guess->durations_s.data());
  }
}

// The server's default formulation (continuous, every target hard) beside the paper's (pinned,
// penalised), on the same missions.
void RegisterFormulations(const std::string& name, Mission mission) {
  mission.shooting = ShootingMode::kPinnedAtWaypoints;
  benchmark::RegisterBenchmark((name + "/pinned").c_str(), BM_SolveMission, mission, SolveOptions())
      ->Unit(benchmark::kMicrosecond);
  mission.shooting = ShootingMode::kContinuous;
  benchmark::RegisterBenchmark((name + "/continuous_hard").c_str(), BM_SolveMission, mission,
                               SolveOptions())
      ->Unit(benchmark::kMicrosecond);
}

void Register(const std::string& name, const Mission& mission) {
  benchmark::RegisterBenchmark(name.c_str(), BM_Solve<PlanarUav>, BuildOrDie(mission))
      ->Unit(benchmark::kMicrosecond);
}

// Scenario 2 with altitudes: climbs of 20 m, 20 m and a 10 m descent at up to 2 m/s (the default
// third of the airspeed is too slow for 20 m in the paper's 5-38 s at 1 m/s).
Mission Scenario2WithAltitudes() {
  Mission mission = PaperScenario2(true);
  mission.start.z_m = 0.0;
  mission.waypoints[0].z_m = 20.0;
  mission.waypoints[1].z_m = 40.0;
  mission.goal.z_m = 30.0;
  mission.max_climb_rate_m_s = 2.0;
  mission.max_sink_rate_m_s = 2.0;
  return mission;
}

// Scenario 2 planar and in 3D, in still air and in a 0.4 m/s wind toward +y (north): 40 % of the
// paper's 1 m/s airspeed, as a fixed-wing's 4 m/s crosswind is of its 10-15 m/s. Besides:
// 3d_level, every pose at 10 m (the planar plan in 6 iterations: the 4-state model's cost per
// iteration), and 3d_climb_weight_1, the climbs with R_w = 1 instead of the default 0.01 (at 1 the
// climb cost dz^2 / (2 T) outweighs the rest and drives every duration to its 38 s bound, which
// takes 17 iterations; at 0.01 the durations stay near the planar ones).
void RegisterModels() {
  const Wind crosswind{0.0, 0.4};
  Mission planar = PaperScenario2(true), airplane = Scenario2WithAltitudes();
  Mission level = airplane, heavy_climb = airplane;
  for (Pose2D* pose : {&level.start, &level.waypoints[0], &level.waypoints[1], &level.goal}) {
    pose->z_m = 10.0;
  }
  heavy_climb.climb_weight = 1.0;
  const auto add = [](const char* name, auto function, auto problem) {
    benchmark::RegisterBenchmark(name, function, problem)->Unit(benchmark::kMicrosecond);
  };
  add("model3d/planar", BM_Solve<PlanarUav>, BuildOrDie(planar));
  add("model3d/3d", BM_Solve<DubinsAirplane>, BuildAirplaneOrDie(airplane));
  add("model3d/3d_level", BM_Solve<DubinsAirplane>, BuildAirplaneOrDie(level));
  add("model3d/3d_climb_weight_1", BM_Solve<DubinsAirplane>, BuildAirplaneOrDie(heavy_climb));
  planar.wind = crosswind;
  airplane.wind = crosswind;
  add("model3d/planar_crosswind", BM_Solve<PlanarUav>, BuildOrDie(planar));
  add("model3d/3d_crosswind", BM_Solve<DubinsAirplane>, BuildAirplaneOrDie(airplane));
}

// Missions with every target behind the vehicle (bench/missions.h), as the server solves them, and
// with the retries off (SolveOptions::retry_defect 0: no alternatives for the targets behind, no
// retries after a miss): what finding the cheaper turns (core/alternative_starts.h) costs.
void RegisterBehind() {
  SolveOptions no_retries;
  no_retries.retry_defect = 0.0;
  for (std::uint32_t seed : {35u, 47u}) {
    const Mission mission = bench::HardMission(bench::HardMissionKind::kBehind, seed, 50);
    const std::string name = "behind/seed" + std::to_string(seed);
    benchmark::RegisterBenchmark(name.c_str(), BM_SolveMission, mission, SolveOptions())
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((name + "_no_retries").c_str(), BM_SolveMission, mission,
                                 no_retries)
        ->Unit(benchmark::kMicrosecond);
  }
}

// Re-planning after an edit (issue 19): waypoint 50 of the 100-waypoint zigzag (pinned) moved by
// 2 m, solved cold and from the plan before the edit (core/warm_start.h), in the same run.
void RegisterReplans() {
  const Mission mission = ZigzagMission(100, true, 180);
  Solver<PlanarUav> solver;
  Result<PlanarUav> before;
  if (!SolveMission(mission, {}, &solver, &before).ok() ||
      before.status != SolveStatus::kConverged) {
    std::fprintf(stderr, "bench_solver: the zigzag before the edit did not converge\n");
    std::exit(1);
  }
  Mission edited = mission;
  edited.waypoints[50].y_m += 2.0;
  benchmark::RegisterBenchmark("replan/zigzag_100_move_one/cold", BM_SolveMission, edited,
                               SolveOptions())
      ->Unit(benchmark::kMicrosecond);
  edited.warm_start = PreviousPlanOf(mission, before);
  benchmark::RegisterBenchmark("replan/zigzag_100_move_one/warm", BM_SolveMission, edited,
                               SolveOptions())
      ->Unit(benchmark::kMicrosecond);
}

// One solve on one thread and on two (core/parallel_help.h: half of each iteration's segments
// on a helper thread), in the same run; wall-clock time, since the helper's CPU is not the
// caller's.
void RegisterSegmentParallel() {
  static HelperThread* const helper = new HelperThread();  // outlives every benchmark
  SolveOptions two_threads;
  two_threads.parallel_help = helper;
  for (int waypoints : {100, 1000}) {
    const std::string name = "segment_parallel/zigzag_" + std::to_string(waypoints);
    const Mission mission = ZigzagMission(waypoints, true, 180);
    benchmark::RegisterBenchmark((name + "/1_thread").c_str(), BM_SolveMission, mission,
                                 SolveOptions())
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((name + "/2_threads").c_str(), BM_SolveMission, mission,
                                 two_threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

void RegisterAll() {
  Register("scenario2/mspddp", PaperScenario2(true));
  RegisterReplans();
  RegisterBehind();
  RegisterModels();
  RegisterFormulations("formulation/scenario2", PaperScenario2(true));
  RegisterFormulations("formulation/zigzag_10", ZigzagMission(10, true, 180));
  RegisterFormulations("formulation/zigzag_100", ZigzagMission(100, true, 180));
  // Zones (issue 15): the whole SolveMission, first iterate around the zones included.
  benchmark::RegisterBenchmark("zones/scenario2_4zones", BM_SolveMission, Scenario2WithZones(),
                               SolveOptions())
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("zones/zigzag_100_fence_20discs", BM_SolveMission,
                               FencedZigzag(100, 20), SolveOptions())
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("zones/guess/scenario2_4zones", BM_GuessAroundZones,
                               Scenario2WithZones())
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("zones/guess/zigzag_100_fence_20discs", BM_GuessAroundZones,
                               FencedZigzag(100, 20))
      ->Unit(benchmark::kMillisecond);
  Register("scenario2/msddp", PaperScenario2(false));
  // The paper's start, 18 s for every segment (the default starts from each leg's biarc).
  Mission from_18s = PaperScenario2(true);
  from_18s.initial_segment_duration_s = kPaperSegmentDuration_s;
  Register("scenario2/mspddp_from_18s", from_18s);
  for (int steps : {180, 1800, 18000}) {
    Mission mission = PaperScenario2(true);
    mission.steps_per_segment = steps;
    Register("scenario2_steps/" + std::to_string(steps), mission);
  }
  // Scale (issue 19): per_step_iter over 3 to 10 000 waypoints (18 180 to 1.8 M steps), the
  // continuous mode for 1 000 alongside (formulation/zigzag_1000).
  for (int waypoints : {3, 10, 30, 100, 1000, 10000}) {
    Register("zigzag_waypoints/" + std::to_string(waypoints), ZigzagMission(waypoints, true, 180));
  }
  RegisterFormulations("formulation/zigzag_1000", ZigzagMission(1000, true, 180));
  RegisterSegmentParallel();
  for (const auto& [name, mission] :
       {std::pair{"scenario2_parallel/mspddp", PaperScenario2(true)},
        std::pair{"zigzag_parallel/100", ZigzagMission(100, true, 180)}}) {
    benchmark::RegisterBenchmark(name, BM_SolveInParallel, BuildOrDie(mission))
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime()
        ->Threads(1)
        ->Threads(2);
  }
}

// The console output as usual, plus, where model3d/* rows ran, their medians (or single runs) side
// by side with the 3D/planar ratios of the same run.
class ModelRatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const bool is_median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      const std::string& name = run.run_name.function_name;
      if ((!is_median && !single) || name.rfind("model3d/", 0) != 0 || run.error_occurred) continue;
      Row& row = rows_[name.substr(8)];
      row.cpu_us = run.GetAdjustedCPUTime();
      row.iterations = Counter(run, "iters");
      row.allocs_per_iter = Counter(run, "allocs_per_iter");
      row.allocs_per_solve = Counter(run, "allocs_per_solve");
      row.cost = Counter(run, "cost");
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    if (rows_.empty()) return;
    std::printf("\nScenario 2, planar and 3D, same run (CPU us per solve, medians if repeated):\n");
    std::printf("%-22s %10s %6s %10s %15s %16s %12s\n", "case", "cpu_us", "iters", "vs_planar",
                "allocs_per_iter", "allocs_per_solve", "cost");
    for (const char* name :
         {"planar", "3d", "3d_level", "3d_climb_weight_1", "planar_crosswind", "3d_crosswind"}) {
      if (!rows_.count(name)) continue;
      const Row& row = rows_[name];
      const std::string base =
          std::string(name).find("crosswind") != std::string::npos ? "planar_crosswind" : "planar";
      const double ratio = rows_.count(base) ? row.cpu_us / rows_[base].cpu_us : NAN;
      std::printf("%-22s %10.2f %6.0f %10.2f %15.1f %16.0f %12.8f\n", name, row.cpu_us,
                  row.iterations, ratio, row.allocs_per_iter, row.allocs_per_solve, row.cost);
    }
  }

 private:
  struct Row {
    double cpu_us = NAN, iterations = NAN, allocs_per_iter = NAN, allocs_per_solve = NAN,
           cost = NAN;
  };
  static double Counter(const Run& run, const char* key) {
    auto it = run.counters.find(key);
    return it == run.counters.end() ? NAN : it->second.value;
  }
  std::map<std::string, Row> rows_;
};

// The counter must see both kinds of allocation, or its zeros mean nothing.
bool AllocationCounterWorks() {
  const long long before = HeapAllocations();
  {
    auto* boxed = new std::vector<int>(16);
    Eigen::VectorXd dynamic = Eigen::VectorXd::Zero(16);
    benchmark::DoNotOptimize(boxed->data());
    benchmark::DoNotOptimize(dynamic.data());
    delete boxed;
  }
  return HeapAllocations() - before >= 3;
}

}  // namespace
}  // namespace mspddp::bench

int main(int argc, char** argv) {
  if (!mspddp::bench::AllocationCounterWorks()) {
    std::fprintf(stderr, "bench_solver: the heap allocation counter does not count\n");
    return 1;
  }
  // Before Initialize, which takes its flags out of argv. The ratio table is printed by a console
  // reporter, which would override a chosen format or colour: with either flag, the library's own
  // reporter and no table.
  bool own_output = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    own_output |= arg.rfind("--benchmark_format", 0) == 0 || arg.rfind("--benchmark_color", 0) == 0;
  }
  mspddp::bench::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  mspddp::bench::ModelRatioReporter reporter;
  if (own_output) {
    benchmark::RunSpecifiedBenchmarks();
  } else {
    benchmark::RunSpecifiedBenchmarks(&reporter);
  }
  benchmark::Shutdown();
  return 0;
}
