foreach(name model model_hooks lq paper solver edge_cases hard_targets biarc validation)
  add_executable(core_${name}_test ${name}_test.cc)
  target_link_libraries(core_${name}_test PRIVATE mspddp_core GTest::gtest_main)
  gtest_discover_tests(core_${name}_test TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)
endforeach()
# The zigzag surveys of the benchmarks (bench/missions.cc), compiled in: the tests do not need
# the benchmarks built.
target_sources(core_solver_test PRIVATE ${PROJECT_SOURCE_DIR}/bench/missions.cc)
