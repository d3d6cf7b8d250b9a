# Client tests: run the built mspddp-client binary against the embedded service, an in-test
# PlannerServer on a loopback port, and the mspddp-server program.
add_executable(client_cli_test client_cli_test.cc)
target_include_directories(client_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(client_cli_test PRIVATE mspddp_test_process mspddp_service mspddp_proto
                      absl::strings GTest::gtest_main)
target_compile_definitions(client_cli_test PRIVATE
  MSPDDP_CLIENT_BIN="$<TARGET_FILE:mspddp-client>"
  MSPDDP_SERVER_BIN="$<TARGET_FILE:mspddp-server>"
  MSPDDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MSPDDP_PYTHON="/usr/bin/python3")
add_dependencies(client_cli_test mspddp-client mspddp-server)
gtest_discover_tests(client_cli_test TEST_PREFIX client_ DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS client)

# Output files, help, --version and the vehicle flags; the plots of long missions.
foreach(test client_outputs_test client_flags_test client_svg_test client_warm_start_test)
  add_executable(${test} ${test}.cc)
  target_include_directories(${test} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${test} PRIVATE mspddp_test_process mspddp_proto absl::strings
                        GTest::gtest_main)
  target_compile_definitions(${test} PRIVATE
    MSPDDP_CLIENT_BIN="$<TARGET_FILE:mspddp-client>"
    MSPDDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MSPDDP_PYTHON="/usr/bin/python3"
    MSPDDP_VERSION="${PROJECT_VERSION}")
  add_dependencies(${test} mspddp-client)
  gtest_discover_tests(${test} TEST_PREFIX client_ DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS client)
endforeach()

# --export-plan and --geojson (units of client/densify, export_plan, geojson, and the CLI), and the
# plot's zones: link the client library itself.
foreach(test client_export_test client_zones_svg_test)
  add_executable(${test} ${test}.cc)
  target_include_directories(${test} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${test} PRIVATE mspddp_client_lib mspddp_test_process mspddp_proto
                        nlohmann_json::nlohmann_json PkgConfig::GEOGRAPHICLIB absl::strings
                        GTest::gtest_main)
  target_compile_definitions(${test} PRIVATE
    MSPDDP_CLIENT_BIN="$<TARGET_FILE:mspddp-client>"
    MSPDDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MSPDDP_PYTHON="/usr/bin/python3")
  add_dependencies(${test} mspddp-client)
  gtest_discover_tests(${test} TEST_PREFIX client_ DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS client)
endforeach()
# Mission files (client/mission_file.h): QGroundControl .plan and Mission Planner .waypoints read
# by the library, and planned end to end by the built mspddp-client. One target per file: the
# TSan stage (scripts/test.sh) builds client_<file> for every tests/client/*_test.cc.
foreach(test client_mission_file_test client_mission_file_refusals_test
             client_mission_file_cli_test)
  string(REGEX REPLACE "^client_" "" source ${test})
  add_executable(${test} ${source}.cc)
  target_include_directories(${test} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${test} PRIVATE mspddp_client_lib mspddp_test_process mspddp_proto
                        absl::strings GTest::gtest_main)
  target_compile_definitions(${test} PRIVATE
    MSPDDP_CLIENT_BIN="$<TARGET_FILE:mspddp-client>"
    MSPDDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MSPDDP_PYTHON="/usr/bin/python3")
  add_dependencies(${test} mspddp-client)
  gtest_discover_tests(${test} TEST_PREFIX client_ DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS client)
endforeach()
