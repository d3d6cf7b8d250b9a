# Reliability and security tests (issue 6): overload, cancel storms, stalled readers, SIGTERM on the
# real binary, solver edge cases through the service, TLS/mTLS, request limits. Loopback only.
add_library(reliability_util STATIC reliability_util.cc)
target_include_directories(reliability_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(reliability_util PUBLIC mspddp_test_server mspddp_test_process mspddp_proto
                      GTest::gtest absl::strings)

set(programs
  MSPDDP_SERVER_BIN="$<TARGET_FILE:mspddp-server>"
  MSPDDP_CLIENT_BIN="$<TARGET_FILE:mspddp-client>")
foreach(name load sigterm edge tls limits memory_budget call_limits program tls_start
             memory_release)
  set(test reliability_${name}_test)
  add_executable(${test} ${name}_test.cc)
  target_link_libraries(${test} PRIVATE reliability_util mspddp_client_lib
                        mspddp_test_server_process GTest::gtest_main)
  target_compile_definitions(${test} PRIVATE ${programs})
  add_dependencies(${test} mspddp-server mspddp-client)
  gtest_discover_tests(${test} TEST_PREFIX "reliability." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS reliability)
endforeach()
