# The layers by their #include lines (check_includes.py): core/ includes nothing of the service,
# the client or the generated proto code; client/ only the embedded mode's header of server/.
add_test(NAME layering_includes
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py
                 ${PROJECT_SOURCE_DIR})
# The check itself: violations planted in a scratch tree are found, with their file and line.
add_test(NAME layering_includes_self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py --self-test)
set_tests_properties(layering_includes layering_includes_self_test PROPERTIES TIMEOUT 60
                     LABELS layering)
