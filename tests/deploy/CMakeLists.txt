# Deployment checks: the manifests and their rules (scripts/check_deploy.py, with broken copies that
# must be rejected) and client-side round_robin balancing over three real servers.
add_test(NAME deploy_check_manifests
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_check_manifests PROPERTIES TIMEOUT 120 LABELS deploy)

add_executable(deploy_round_robin_test round_robin_test.cc)
target_link_libraries(deploy_round_robin_test PRIVATE mspddp_service mspddp_proto absl::strings
                      GTest::gtest_main)
gtest_discover_tests(deploy_round_robin_test TEST_PREFIX deploy_ DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS deploy)
