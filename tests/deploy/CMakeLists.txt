# Deployment checks: the manifests and their rules (scripts/check_deploy.py, with broken copies that
# must be rejected), the entrypoint running the real server as the Deployment configures it, and
# client-side round_robin balancing over three real servers.
add_test(NAME deploy_check_manifests
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_check_manifests PROPERTIES TIMEOUT 120 LABELS deploy)

# deploy/entrypoint.sh with the Deployment's environment, running the built server on loopback:
# "limits" checks the limit variables and the container-arguments-win rule; "full" the whole
# environment (mutual TLS from the Secret's layout, the plaintext health port the probes use,
# metrics, JSON logs).
foreach(case limits full)
  add_test(NAME deploy_entrypoint_${case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/entrypoint_test.py
      --root ${PROJECT_SOURCE_DIR} --server $<TARGET_FILE:mspddp-server>
      --client $<TARGET_FILE:mspddp-client> --case ${case})
  set_tests_properties(deploy_entrypoint_${case} PROPERTIES TIMEOUT 120 LABELS deploy)
endforeach()

# The Dockerfile's runtime stage provides every shared library the built programs load.
add_test(NAME deploy_runtime_libraries
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/runtime_libs_test.py
    --dockerfile ${PROJECT_SOURCE_DIR}/deploy/Dockerfile
    $<TARGET_FILE:mspddp-server> $<TARGET_FILE:mspddp-client>)
set_tests_properties(deploy_runtime_libraries PROPERTIES TIMEOUT 60 LABELS deploy)

add_executable(deploy_round_robin_test round_robin_test.cc)
target_link_libraries(deploy_round_robin_test PRIVATE mspddp_service mspddp_proto absl::strings
                      GTest::gtest_main)
gtest_discover_tests(deploy_round_robin_test TEST_PREFIX deploy_ DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS deploy)
