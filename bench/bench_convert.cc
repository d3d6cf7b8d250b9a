// The service's per-call work besides the solve, on scenario 2's result: building the PlanResult
// message (server/convert.cc), serialising it (the server's write), parsing it (the client's
// read) and destroying it, with the messages on the heap and on a protobuf arena.

#include <benchmark/benchmark.h>
#include <google/protobuf/arena.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/mission.h"
#include "core/solver.h"
#include "server/convert.h"

namespace mspddp::bench {
namespace {

namespace pb = ::mspddp::planner::v1;

const Mission& Scenario2Mission() {
  static const Mission mission = PaperScenario2(true);
  return mission;
}

const Result<PlanarUav>& Scenario2Result() {
  static const Result<PlanarUav> result = [] {
    Solver<PlanarUav> solver;
    Result<PlanarUav> solved;
    if (!SolveMission(Scenario2Mission(), SolveOptions{}, &solver, &solved).ok()) std::abort();
    return solved;
  }();
  return result;
}

void BM_BuildResultHeap(benchmark::State& state) {
  for (auto _ : state) {
    pb::PlanEvent event;
    server::ToPlanResult(Scenario2Mission(), Scenario2Result(), {}, event.mutable_result());
    benchmark::DoNotOptimize(event);
  }
}
BENCHMARK(BM_BuildResultHeap);

void BM_BuildResultArena(benchmark::State& state) {
  for (auto _ : state) {
    google::protobuf::Arena arena;
    auto* event = google::protobuf::Arena::CreateMessage<pb::PlanEvent>(&arena);
    server::ToPlanResult(Scenario2Mission(), Scenario2Result(), {}, event->mutable_result());
    benchmark::DoNotOptimize(event);
  }
}
BENCHMARK(BM_BuildResultArena);

void BM_SerializeResult(benchmark::State& state) {
  pb::PlanEvent event;
  server::ToPlanResult(Scenario2Mission(), Scenario2Result(), {}, event.mutable_result());
  std::string wire;
  for (auto _ : state) {
    wire.clear();
    event.SerializeToString(&wire);
    benchmark::DoNotOptimize(wire);
  }
  state.counters["bytes"] = static_cast<double>(wire.size());
}
BENCHMARK(BM_SerializeResult);

void BM_ParseResultHeap(benchmark::State& state) {
  pb::PlanEvent event;
  server::ToPlanResult(Scenario2Mission(), Scenario2Result(), {}, event.mutable_result());
  const std::string wire = event.SerializeAsString();
  for (auto _ : state) {
    pb::PlanEvent parsed;
    if (!parsed.ParseFromString(wire)) std::abort();
    benchmark::DoNotOptimize(parsed);
  }
}
BENCHMARK(BM_ParseResultHeap);

}  // namespace
}  // namespace mspddp::bench

BENCHMARK_MAIN();
