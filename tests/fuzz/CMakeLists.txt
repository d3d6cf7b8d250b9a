# libFuzzer targets (issue 6), built with clang either with -DMSPDDP_FUZZ=ON (the whole build then
# carries -fsanitize=fuzzer-no-link,address,undefined: scripts/fuzz.sh's long runs) or in an ASan
# build (edge coverage only: scripts/test.sh's short fuzz stage); these link the fuzzer.
foreach(target fuzz_plan_request fuzz_mission_json)
  add_executable(${target} ${target}.cc)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE mspddp_service mspddp_core mspddp_proto)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_mission_json PRIVATE mspddp_client_lib)

# Turns examples/missions/*.json into binary PlanRequest seeds for fuzz_plan_request.
add_executable(fuzz_make_seeds make_seeds.cc)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_make_seeds PRIVATE mspddp_client_lib)
