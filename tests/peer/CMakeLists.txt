# Ipopt peer tests: its derivatives, and its optimum against core's solver on the same problems.
# bench/ defines mspddp_ipopt_peer when pkg-config finds Ipopt; the same check is made here
# because tests/ is configured before bench/.
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(PEER_IPOPT QUIET ipopt)
endif()
if(NOT PEER_IPOPT_FOUND OR NOT MSPDDP_BUILD_BENCH)
  message(STATUS "tests/peer: not built (needs Ipopt and MSPDDP_BUILD_BENCH)")
  return()
endif()

foreach(name transcription_derivatives agreement)
  add_executable(peer_${name}_test ${name}_test.cc)
  target_link_libraries(peer_${name}_test PRIVATE mspddp_ipopt_peer mspddp_bench_missions mspddp_core
                        GTest::gtest_main)
  gtest_discover_tests(peer_${name}_test DISCOVERY_TIMEOUT 60)
endforeach()
