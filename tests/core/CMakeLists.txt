foreach(name model model_hooks airplane_model lq paper solver edge_cases augmented_lagrangian biarc
             backward_pass validation verdict zone zone_solve zone_path zone_guess zone_random
             alternative_starts iteration_budget zone_bounds warm_start parallel_solve)
  add_executable(core_${name}_test ${name}_test.cc)
  target_link_libraries(core_${name}_test PRIVATE mspddp_core GTest::gtest_main)
  gtest_discover_tests(core_${name}_test TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)
endforeach()
# The zigzag surveys of the benchmarks (bench/missions.cc): bench/ defines that library even
# when the benchmarks are not built.
target_link_libraries(core_solver_test PRIVATE mspddp_bench_missions)
target_link_libraries(core_alternative_starts_test PRIVATE mspddp_bench_missions)
target_link_libraries(core_iteration_budget_test PRIVATE mspddp_bench_missions)
target_link_libraries(core_warm_start_test PRIVATE mspddp_bench_missions)
target_link_libraries(core_parallel_solve_test PRIVATE mspddp_bench_missions)

# Dubins paths and minimum time (wind_test: in wind) against OMPL's Dubins state space. Only
# libompl itself: the Boost libraries its config appends (serialization, ...) have no -dev package
# among libompl-dev's dependencies, and the Dubins space needs none of them.
list(GET OMPL_LIBRARIES 0 ompl_library)
foreach(name dubins min_time wind)
  add_executable(core_${name}_test ${name}_test.cc)
  target_include_directories(core_${name}_test SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(core_${name}_test PRIVATE mspddp_core ${ompl_library} GTest::gtest_main)
  gtest_discover_tests(core_${name}_test TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)
endforeach()
