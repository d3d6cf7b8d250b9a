add_library(mspddp_core
  mission.cc
  airplane_mission.cc
  validation.cc
  field_violation.cc
  solver.cc
  solver_airplane.cc
  verdict.cc
  zone.cc
  zone_rules.cc
  zone_verdict.cc
  zone_solve.cc
  zone_clear.cc
  zone_corners.cc
  zone_path.cc
  zone_guess.cc
  zone_track.cc
  warm_start.cc
  parallel_help.cc
)
target_include_directories(mspddp_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(mspddp_core PUBLIC Eigen3::Eigen absl::status absl::statusor absl::strings
  Threads::Threads)
