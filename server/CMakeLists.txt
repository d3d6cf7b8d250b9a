# mspddp_service: the thin gRPC adapter over mspddp_core; mspddp-server: its binary.

add_library(mspddp_service
  call_registry.cc
  close_connections.cc
  connection_ages.cc
  convert.cc
  geo.cc
  validate.cc
  worker_pool.cc
  drain_policy.cc
  log_format.cc
  metrics.cc
  memory_budget.cc
  plan_call.cc
  request_parse.cc
  send_deadline.cc
  planner_service.cc
  planner_server.cc
  tls.cc
  health_port.cc
  accept_watchdog.cc
  open_file_limit.cc
  memory_release.cc
  result_size.cc
)
target_include_directories(mspddp_service PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mspddp_service PRIVATE MSPDDP_VERSION="${PROJECT_VERSION}")
target_link_libraries(mspddp_service
  PUBLIC mspddp_core mspddp_proto gRPC::grpc++ absl::statusor absl::strings
  absl::flat_hash_map nlohmann_json::nlohmann_json spdlog::spdlog PkgConfig::GEOGRAPHICLIB
  PRIVATE gRPC::grpc++_reflection absl::str_format prometheus-cpp::pull OpenSSL::Crypto)

add_executable(mspddp-server main.cc)
target_link_libraries(mspddp-server PRIVATE mspddp_service spdlog::spdlog absl::flags
                      absl::flags_parse absl::flags_usage absl::synchronization absl::flags_reflection)
target_compile_definitions(mspddp-server PRIVATE MSPDDP_VERSION="${PROJECT_VERSION}")
install(TARGETS mspddp-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
