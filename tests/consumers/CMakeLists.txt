# Build pelt the three ways a user would consume it, as part of the test run:
# find_package after `cmake --install`, add_subdirectory, and copying
# single_include/ alone; each writes and reads a .glb when pelt::gltf is
# available. Then a configure without Draco must pass and say what it skipped.
add_test(NAME consumers
         COMMAND ${CMAKE_COMMAND} -DPELT_SOURCE=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DCXX=${CMAKE_CXX_COMPILER} -DGENERATOR=${CMAKE_GENERATOR} -DHAS_GLTF=${PELT_HAS_GLTF}
                 "-DSTB_DIR=${PELT_STB_INCLUDE_DIR}" "-DNLOHMANN_DIR=${PELT_NLOHMANN_INCLUDE_DIR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumers.cmake)
set_tests_properties(consumers PROPERTIES TIMEOUT 900 LABELS consumers)
