cmake_minimum_required(VERSION 3.25)
project(mspddp_planner VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(MSPDDP_WERROR "Treat warnings as errors" ON)
option(MSPDDP_BUILD_TESTS "Build the tests" ON)
option(MSPDDP_BUILD_BENCH "Build the benchmarks" ON)
option(MSPDDP_BUILD_SERVICE "Build the gRPC service and client" ON)
set(MSPDDP_SANITIZE "" CACHE STRING "Sanitizer build: address (ASan+UBSan) or thread (TSan)")
option(MSPDDP_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; see scripts/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(MSPDDP_WERROR)
  add_compile_options(-Werror)
endif()
if(MSPDDP_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(MSPDDP_SANITIZED=10)  # ~ the solver's slowdown; tests size slow solves by it
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND NOT MSPDDP_FUZZ)
    # Edge coverage only (cheap, unlike MSPDDP_FUZZ's full instrumentation): this build also links
    # the fuzz targets, for scripts/test.sh's short fuzz stage.
    add_compile_options(-fsanitize-coverage=inline-8bit-counters,pc-table)
    set(MSPDDP_FUZZ_TARGETS ON)
  endif()
elseif(MSPDDP_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(MSPDDP_SANITIZED=1)  # the solver's own code runs nearly as fast
elseif(NOT MSPDDP_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MSPDDP_SANITIZE must be empty, address or thread")
endif()
if(MSPDDP_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is looked up here, once: the imported targets are then visible in every folder.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(absl REQUIRED)
if(MSPDDP_BUILD_SERVICE)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  # gRPC's own TLS library (Debian's libgrpc29 links libssl3): server/tls.cc reads the server's
  # certificate and key with it at start.
  find_package(OpenSSL REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(prometheus-cpp CONFIG REQUIRED)  # the server's metrics (its pull exposer)
  find_package(nlohmann_json 3 REQUIRED)        # the server's JSON log lines
  # Geographic requests' geodesy (server/geo.cc). Debian's libgeographiclib-dev ships a
  # pkg-config file (its find module is off CMake's path): PkgConfig::GEOGRAPHICLIB.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)
endif()
if(MSPDDP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  # Its Dubins state space is an independent reference for the minimum-time tests (tests/core).
  find_package(ompl REQUIRED)
endif()
if(MSPDDP_BUILD_BENCH)
  find_package(benchmark)
  # The Ipopt peer (bench/) and its tests (tests/peer) are built only when pkg-config finds Ipopt.
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
  endif()
endif()

include(GNUInstallDirs)
add_subdirectory(core)
if(MSPDDP_BUILD_SERVICE)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(client)
endif()
# Always: its missions library is linked by tests/core; the benchmarks only with MSPDDP_BUILD_BENCH.
add_subdirectory(bench)
if(MSPDDP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MSPDDP_FUZZ OR MSPDDP_FUZZ_TARGETS)
  add_subdirectory(tests/fuzz)
endif()
