// Core solver benchmarks: scenario 2 (MSPDDP and MSDDP), scaling in the steps per segment and in
// the number of waypoints, and heap allocations on a warmed-up solver instance.
// Times are CPU time of the solving thread (Google Benchmark's default); the counters are:
//   iters            solver iterations per solve
//   per_iter         time per solver iteration (s)
//   per_step_iter    time per solver iteration per trajectory step (s)
//   allocs_per_solve heap allocations in one solve (warm instance, result storage reused)
//   allocs_per_iter  heap allocations between the first and the last accepted iteration,
//                    divided by the iterations in between
// The *_parallel rows run 1 and 2 threads at once and report solves/s over wall-clock time.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "bench/alloc_counter.h"
#include "bench/missions.h"
#include "bench/zone_missions.h"
#include "core/mission.h"
#include "core/solver.h"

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

void SolveOrDie(Solver<PlanarUav>& solver, const Problem<PlanarUav>& problem,
                const SolveOptions& options, Result<PlanarUav>* result) {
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
AllocationCount CountAllocations(Solver<PlanarUav>& solver, const Problem<PlanarUav>& problem,
                                 Result<PlanarUav>* result) {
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

void BM_Solve(benchmark::State& state, const Problem<PlanarUav>& problem) {
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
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
void BM_SolveMission(benchmark::State& state, const Mission& mission) {
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  const SolveOptions options;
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
}

// The server's default formulation (continuous, every target hard) beside the paper's (pinned,
// penalised), on the same missions.
void RegisterFormulations(const std::string& name, Mission mission) {
  mission.shooting = ShootingMode::kPinnedAtWaypoints;
  benchmark::RegisterBenchmark((name + "/pinned").c_str(), BM_SolveMission, mission)
      ->Unit(benchmark::kMicrosecond);
  mission.shooting = ShootingMode::kContinuous;
  benchmark::RegisterBenchmark((name + "/continuous_hard").c_str(), BM_SolveMission, mission)
      ->Unit(benchmark::kMicrosecond);
}

void Register(const std::string& name, const Mission& mission) {
  benchmark::RegisterBenchmark(name.c_str(), BM_Solve, BuildOrDie(mission))
      ->Unit(benchmark::kMicrosecond);
}

void RegisterAll() {
  Register("scenario2/mspddp", PaperScenario2(true));
  RegisterFormulations("formulation/scenario2", PaperScenario2(true));
  RegisterFormulations("formulation/zigzag_10", ZigzagMission(10, true, 180));
  RegisterFormulations("formulation/zigzag_100", ZigzagMission(100, true, 180));
  // Zones (issue 15): the whole SolveMission, first iterate around the zones included.
  benchmark::RegisterBenchmark("zones/scenario2_4zones", BM_SolveMission, Scenario2WithZones())
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("zones/zigzag_100_fence_20discs", BM_SolveMission,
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
  for (int waypoints : {3, 10, 30, 100}) {
    Register("zigzag_waypoints/" + std::to_string(waypoints), ZigzagMission(waypoints, true, 180));
  }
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
  mspddp::bench::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
