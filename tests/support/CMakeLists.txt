# Helpers shared by the tests of several areas, as libraries the tests link: no test target
# compiles another folder's sources.
#   mspddp_test_process  process_util.h: run and stop programs with their output captured, free
#                        loopback ports, temporary files (client and reliability tests)
#   mspddp_test_server   server_util.h: an in-process PlannerServer on loopback, channels, the
#                        requests and call drivers of the end-to-end tests (server, reliability)
add_library(mspddp_test_process STATIC process_util.cc)
target_include_directories(mspddp_test_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mspddp_test_process PUBLIC GTest::gtest)

add_library(mspddp_test_server STATIC server_util.cc)
target_include_directories(mspddp_test_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mspddp_test_server PUBLIC mspddp_service mspddp_proto gRPC::grpc++)
