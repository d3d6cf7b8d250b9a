# Server tests: end-to-end over a real loopback channel (127.0.0.1, port 0), plus a Python client.
foreach(test server_plan_test server_control_test server_validate_test server_geo_test server_zones_test
             server_altitude_test server_warm_start_test
    server_connection_ages_test server_outbox_test server_call_registry_test
    server_drain_policy_test server_worker_pool_test)
  add_executable(${test} ${test}.cc)
  target_link_libraries(${test} PRIVATE mspddp_test_server GTest::gtest_main)
  gtest_discover_tests(${test} TEST_PREFIX "server." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300)
endforeach()

# The mspddp-server program itself (flags, JSON logs, health in a drain, metrics scrapes).
foreach(test server_ops_test server_metrics_test)
  add_executable(${test} ${test}.cc)
  target_link_libraries(${test} PRIVATE mspddp_test_server mspddp_test_server_process
                        GTest::gtest_main absl::strings)
  target_compile_definitions(${test} PRIVATE MSPDDP_SERVER_BIN="$<TARGET_FILE:mspddp-server>"
                             MSPDDP_VERSION="${PROJECT_VERSION}")
  add_dependencies(${test} mspddp-server)
  gtest_discover_tests(${test} TEST_PREFIX "server." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300)
endforeach()
target_link_libraries(server_metrics_test PRIVATE mspddp_bench_missions)

# The Python ground-station client (Debian's /usr/bin/python3, not whatever python3 is on PATH).
add_test(NAME server_python_scenario2
  COMMAND /usr/bin/python3 -I ${CMAKE_CURRENT_SOURCE_DIR}/python/plan_scenario2.py
    --server $<TARGET_FILE:mspddp-server>
    --proto-root ${PROJECT_SOURCE_DIR}/proto
    --third-party ${PROJECT_SOURCE_DIR}/proto/third_party
    --mission ${PROJECT_SOURCE_DIR}/examples/missions/scenario2_mspddp.json
    --out ${CMAKE_CURRENT_BINARY_DIR}/python_gen)
set_tests_properties(server_python_scenario2 PROPERTIES TIMEOUT 300)
