# towel; its recipe goes through pelt/io/json.hpp (nlohmann-json, in pelt::gltf)
if(NOT PELT_HAS_GLTF)
  return()
endif()
pelt_gltf_implementation()
pelt_add_example(towel_real SOURCES main.cpp LIBS pelt::gltf)
if(PELT_BUILD_TESTS AND EXISTS ${CMAKE_BINARY_DIR}/test-data/data/meshes/bones.off)
  set(_d ${CMAKE_BINARY_DIR}/test-data/data/meshes)
  add_test(NAME example.towel_real_bones
           COMMAND towel_real ${CMAKE_CURRENT_SOURCE_DIR}/bones.json ${_d} ${CMAKE_CURRENT_BINARY_DIR}/bones_skin.off)
  add_test(NAME example.towel_real_bad_recipe
           COMMAND towel_real ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt ${_d} ${CMAKE_CURRENT_BINARY_DIR}/bad.off)
  set_tests_properties(example.towel_real_bad_recipe PROPERTIES WILL_FAIL TRUE)
endif()
