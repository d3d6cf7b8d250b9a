# mspddp_proto: generated C++ messages and gRPC stubs for the wire contract, plus the vendored
# google.rpc (error details) and grpc.health.v1 (test clients) protos.
set(MSPDDP_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${MSPDDP_PROTO_OUT})

# Each entry: <import root>|<path relative to it>|<has services>
set(MSPDDP_PROTOS
  "${CMAKE_CURRENT_SOURCE_DIR}|mspddp/planner/v1/planner.proto|1"
  "${CMAKE_CURRENT_SOURCE_DIR}/third_party|google/rpc/status.proto|0"
  "${CMAKE_CURRENT_SOURCE_DIR}/third_party|google/rpc/error_details.proto|0"
  "${CMAKE_CURRENT_SOURCE_DIR}/third_party|grpc/health/v1/health.proto|1"
)

set(MSPDDP_PROTO_SRCS)
foreach(entry IN LISTS MSPDDP_PROTOS)
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 root)
  list(GET parts 1 rel)
  list(GET parts 2 has_services)
  string(REGEX REPLACE "\\.proto$" "" stem "${rel}")
  set(outs ${MSPDDP_PROTO_OUT}/${stem}.pb.cc ${MSPDDP_PROTO_OUT}/${stem}.pb.h)
  set(grpc_args)
  if(has_services)
    list(APPEND outs ${MSPDDP_PROTO_OUT}/${stem}.grpc.pb.cc ${MSPDDP_PROTO_OUT}/${stem}.grpc.pb.h)
    set(grpc_args --grpc_out=${MSPDDP_PROTO_OUT}
                  --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>)
  endif()
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
      -I ${CMAKE_CURRENT_SOURCE_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR}/third_party
      -I ${Protobuf_INCLUDE_DIRS}
      --cpp_out=${MSPDDP_PROTO_OUT} ${grpc_args}
      ${rel}
    DEPENDS ${root}/${rel} protobuf::protoc gRPC::grpc_cpp_plugin
    COMMENT "protoc ${rel}"
    VERBATIM)
  list(APPEND MSPDDP_PROTO_SRCS ${outs})
endforeach()

add_library(mspddp_proto STATIC ${MSPDDP_PROTO_SRCS})
target_include_directories(mspddp_proto SYSTEM PUBLIC ${MSPDDP_PROTO_OUT})
target_link_libraries(mspddp_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# Generated code is not ours to fix; keep -Werror for our code only.
target_compile_options(mspddp_proto PRIVATE -Wno-unused-parameter -Wno-pedantic)
if(MSPDDP_SANITIZE STREQUAL "thread")
  # Like libprotobuf itself: (de)serialising buffers that gRPC core hands between threads unseen
  # by TSan looks like a race on every byte, and checking each against the suppressions made a
  # 5 MB result take minutes.
  target_compile_options(mspddp_proto PRIVATE -fno-sanitize=thread)
endif()

# The sources of the contract, for clients in other languages (e.g. the Python ground station).
set(MSPDDP_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "planner.proto import root")
set(MSPDDP_PROTO_THIRD_PARTY_DIR ${CMAKE_CURRENT_SOURCE_DIR}/third_party CACHE INTERNAL
    "vendored proto import root")
install(FILES mspddp/planner/v1/planner.proto
        DESTINATION ${CMAKE_INSTALL_DATADIR}/mspddp/proto/mspddp/planner/v1)
install(DIRECTORY third_party/google third_party/grpc
        DESTINATION ${CMAKE_INSTALL_DATADIR}/mspddp/proto
        FILES_MATCHING PATTERN "*.proto")
