# mspddp-client: the command-line client. Talks the wire contract only (mspddp_proto); --embedded
# links the real service (mspddp_service) to run it in-process. gRPC comes through mspddp_proto.
add_library(mspddp_client_lib STATIC
  cli_args.cc
  densify.cc
  export_plan.cc
  geo_frame.cc
  geojson.cc
  help_text.cc
  json_fields.cc
  mission_altitude.cc
  mission_file.cc
  mission_items.cc
  mission_util.cc
  mp_waypoints.cc
  output.cc
  qgc_fence.cc
  qgc_plan.cc
  rpc.cc
  svg_durations.cc
  svg_plot.cc
  svg_primitives.cc
  tls.cc
  vehicle_flags.cc
  warm_start_file.cc
)
target_include_directories(mspddp_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mspddp_client_lib PRIVATE MSPDDP_VERSION="${PROJECT_VERSION}")
target_link_libraries(mspddp_client_lib PUBLIC
  mspddp_proto absl::status absl::statusor absl::strings absl::str_format
  nlohmann_json::nlohmann_json PkgConfig::GEOGRAPHICLIB)

# spdlog only to quiet the embedded service's log.
add_executable(mspddp-client main.cc)
target_link_libraries(mspddp-client PRIVATE mspddp_client_lib mspddp_service spdlog::spdlog)
install(TARGETS mspddp-client RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
