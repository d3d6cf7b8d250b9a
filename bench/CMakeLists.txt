# Benchmarks (Google Benchmark) and the Ipopt peer solver; see docs/performance.md and
# scripts/bench.sh. The Ipopt parts are built only when pkg-config finds Ipopt (the top
# CMakeLists.txt looks it up).

# Reproducible missions for the scaling benchmarks, the Ipopt peer and tests/core: always defined.
add_library(mspddp_bench_missions missions.cc zone_missions.cc)
target_link_libraries(mspddp_bench_missions PUBLIC mspddp_core)
if(NOT MSPDDP_BUILD_BENCH)
  return()
endif()

if(IPOPT_FOUND)
  message(STATUS "Ipopt ${IPOPT_VERSION} found: building the Ipopt peer")
  add_library(mspddp_ipopt_peer ipopt_peer.cc)
  # Imported include directories are SYSTEM, so Ipopt's own warnings do not trip -Werror.
  target_link_libraries(mspddp_ipopt_peer PUBLIC mspddp_core PRIVATE PkgConfig::IPOPT)
  add_executable(ipopt_peer ipopt_peer_main.cc)
  target_link_libraries(ipopt_peer PRIVATE mspddp_ipopt_peer mspddp_bench_missions)
else()
  message(STATUS "Ipopt not found: the Ipopt peer, bench_peer and tests/peer are not built")
endif()

if(benchmark_FOUND)
  add_executable(bench_solver bench_solver.cc alloc_counter.cc)
  target_link_libraries(bench_solver PRIVATE mspddp_core mspddp_bench_missions
                        benchmark::benchmark)
  if(IPOPT_FOUND)
    add_executable(bench_peer bench_peer.cc)
    target_link_libraries(bench_peer PRIVATE mspddp_ipopt_peer mspddp_bench_missions
                          benchmark::benchmark)
  endif()
else()
  message(STATUS "Google Benchmark not found: bench_solver and bench_peer are not built")
endif()

# bench_load: gRPC load generator for mspddp-server (wire contract only, like client/); see
# docs/load.md and scripts/load.sh.
if(TARGET mspddp_proto)
  add_executable(bench_load load.cc)
  target_link_libraries(bench_load PRIVATE mspddp_proto absl::flags absl::flags_parse
                        absl::flags_usage absl::status absl::statusor absl::strings
                        absl::str_format nlohmann_json::nlohmann_json)
else()
  message(STATUS "gRPC service not built (MSPDDP_BUILD_SERVICE=OFF): bench_load is not built")
endif()

# bench_convert: the service's per-call message work (build, serialise, parse) besides the solve.
if(benchmark_FOUND AND TARGET mspddp_service)
  add_executable(bench_convert bench_convert.cc)
  target_link_libraries(bench_convert PRIVATE mspddp_service benchmark::benchmark)
endif()
