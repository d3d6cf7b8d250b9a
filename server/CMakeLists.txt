# mspddp_service: the thin gRPC adapter over mspddp_core; mspddp-server: its binary.

add_library(mspddp_service
  call_registry.cc
  close_connections.cc
  connection_ages.cc
  convert.cc
  validate.cc
  worker_pool.cc
  drain_policy.cc
  plan_call.cc
  planner_service.cc
  planner_server.cc
  tls.cc
)
target_include_directories(mspddp_service PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mspddp_service PRIVATE MSPDDP_VERSION="${PROJECT_VERSION}")
target_link_libraries(mspddp_service
  PUBLIC mspddp_core mspddp_proto gRPC::grpc++ absl::statusor absl::strings
  absl::flat_hash_map
  PRIVATE gRPC::grpc++_reflection spdlog::spdlog absl::str_format)

add_executable(mspddp-server main.cc)
target_link_libraries(mspddp-server PRIVATE mspddp_service spdlog::spdlog absl::flags
                      absl::flags_parse absl::flags_usage absl::synchronization)
install(TARGETS mspddp-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
