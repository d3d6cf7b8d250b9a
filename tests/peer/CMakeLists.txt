# Ipopt peer tests: its derivatives, and its optimum against core's solver on the same problems.
# bench/ (configured before tests/) defines mspddp_ipopt_peer when pkg-config finds Ipopt.
if(NOT TARGET mspddp_ipopt_peer)
  message(STATUS "tests/peer: not built (needs Ipopt and MSPDDP_BUILD_BENCH)")
  return()
endif()

foreach(name transcription_derivatives agreement constrained_agreement hard_missions
             path_constraints zone_agreement airplane_agreement)
  add_executable(peer_${name}_test ${name}_test.cc)
  target_link_libraries(peer_${name}_test PRIVATE mspddp_ipopt_peer mspddp_bench_missions mspddp_core
                        GTest::gtest_main)
  gtest_discover_tests(peer_${name}_test DISCOVERY_TIMEOUT 60)
endforeach()
