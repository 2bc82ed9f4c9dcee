# Build pelt the three ways a user would consume it, as part of the test run:
# find_package after `cmake --install`, add_subdirectory, and copying
# single_include/ alone.
add_test(NAME consumers
         COMMAND ${CMAKE_COMMAND} -DPELT_SOURCE=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DCXX=${CMAKE_CXX_COMPILER} -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumers.cmake)
set_tests_properties(consumers PROPERTIES TIMEOUT 900 LABELS consumers)
