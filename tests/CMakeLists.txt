find_package(GTest REQUIRED)
include(GoogleTest)
# Each area's tests live in their own folder; areas are added as they appear.
foreach(area core server client deploy peer reliability)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
