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

# server_process.h: the real mspddp-server as a child process with JSON logs (its ports from its
# startup line), the JSON lines of a log, an HTTP GET over loopback (server and reliability tests)
add_library(mspddp_test_server_process STATIC server_process.cc)
target_include_directories(mspddp_test_server_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mspddp_test_server_process PUBLIC mspddp_test_process
                      nlohmann_json::nlohmann_json)
