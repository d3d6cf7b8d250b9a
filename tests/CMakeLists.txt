include(GoogleTest)
# Each area's tests live in their own folder; areas are added as they appear. support/ holds the
# helpers that several areas' tests link (it needs the service), layering/ checks the includes.
set(areas core peer layering)
if(MSPDDP_BUILD_SERVICE)
  list(PREPEND areas support)
  list(APPEND areas server client pyclient deploy reliability)
endif()
foreach(area ${areas})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
