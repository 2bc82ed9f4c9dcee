pelt_gltf_implementation()
set(_io_sources off_obj_test.cpp)
set(_io_libs)
if(PELT_HAS_GLTF)
  list(APPEND _io_sources gltf_test.cpp gltf_fur_test.cpp gltf_morph_test.cpp)
  list(APPEND _io_libs pelt_gltf_impl)
endif()
pelt_add_test_suite(pelt_io_tests SOURCES ${_io_sources} LIBS ${_io_libs} LABELS io)
pelt_add_fuzzer(pelt_meshio_fuzz SOURCE meshio_fuzz.cpp SECONDS 20 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/meshio_seeds)

if(NOT PELT_HAS_GLTF)
  pelt_skipped_without_gltf("the glTF reader/writer tests, fuzzer and third-party checks")
  return()
endif()

# Skin recipes read and written as JSON (pelt/io/recipe_json.hpp over
# nlohmann-json's SAX parser); a binary of its own, so it builds without the
# glTF tests. The fuzzer checks that no input reaches a path where
# nlohmann-json would throw (and so abort under -fno-exceptions).
pelt_add_test_suite(pelt_recipe_json_tests SOURCES recipe_json_test.cpp LIBS pelt::gltf LABELS io)
pelt_add_fuzzer(pelt_recipe_json_fuzz SOURCE recipe_json_fuzz.cpp LIBS pelt::gltf SECONDS 20)

# pelt scenes into a tinygltf::Model and back, anatomy out of one
# (pelt/io/tinygltf.hpp), against Debian's header-only tinygltf.
if(PELT_TINYGLTF_INCLUDE_DIR)
  pelt_add_test_suite(pelt_tinygltf_tests SOURCES tinygltf_test.cpp LIBS pelt_gltf_impl LABELS io)
  target_include_directories(pelt_tinygltf_tests SYSTEM PRIVATE ${PELT_TINYGLTF_INCLUDE_DIR})
else()
  message(STATUS "pelt: tiny_gltf.h not found; the tinygltf interop tests are skipped")
endif()

# Fuzz target for the glTF reader. It compiles the implementation itself so
# that the reader is instrumented for coverage; the committed seeds are tiny.
pelt_add_fuzzer(pelt_gltf_fuzz SOURCE gltf_fuzz.cpp LIBS pelt::gltf SECONDS 20
                CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds)

# Third-party checks of the files pelt writes: the Khronos validator (0 errors,
# 0 warnings) and a real Draco decode with glTF Transform + draco3dgltf.
add_executable(pelt_gltf_samples gltf_samples.cpp)
target_link_libraries(pelt_gltf_samples PRIVATE pelt::pelt pelt_gltf_impl)
target_include_directories(pelt_gltf_samples PRIVATE ${PROJECT_SOURCE_DIR}/tests)
pelt_internal_target(pelt_gltf_samples)

set(_samples_dir ${CMAKE_CURRENT_BINARY_DIR}/gltf_samples)
set(_cgal_meshes ${PELT_TEST_DATA_DIR}/data/meshes)
set(_samples morph_draco.glb morph_raw.glb creature_draco.glb creature_raw.glb creature_draco.gltf creature_raw.gltf plain_draco.glb plain_raw.glb
             big32_draco.glb big32_raw.glb)
set(_sample_args ${_samples_dir})
if(EXISTS ${_cgal_meshes}/bunny00.off AND EXISTS ${_cgal_meshes}/femur.off AND EXISTS ${_cgal_meshes}/ChineseDragon-10kv.off)
  list(APPEND _samples bunny00.glb femur.glb ChineseDragon-10kv.glb)
  list(APPEND _sample_args ${_cgal_meshes})
endif()
file(MAKE_DIRECTORY ${_samples_dir})
add_test(NAME io.gltf_samples COMMAND pelt_gltf_samples ${_sample_args})
set_tests_properties(io.gltf_samples PROPERTIES FIXTURES_SETUP gltf_samples LABELS io)

find_program(PELT_NODE node)
set(_tools ${PROJECT_SOURCE_DIR}/tools)
if(PELT_NODE AND EXISTS ${_tools}/node_modules/gltf-validator AND EXISTS ${_tools}/node_modules/@gltf-transform/core
   AND EXISTS ${_tools}/node_modules/draco3dgltf)
  foreach(s ${_samples})
    add_test(NAME io.gltf_validator.${s} COMMAND ${PELT_NODE} ${_tools}/validate_gltf.mjs ${_samples_dir}/${s})
    add_test(NAME io.gltf_decode.${s}
             COMMAND ${PELT_NODE} ${_tools}/check_gltf.mjs ${_samples_dir}/${s} --expect-json ${_samples_dir}/${s}.expect.json)
    set_tests_properties(io.gltf_validator.${s} io.gltf_decode.${s} PROPERTIES FIXTURES_REQUIRED gltf_samples
                                                                                LABELS "io;thirdparty" TIMEOUT 120)
  endforeach()
  # Negative controls: the checkers must be able to fail.
  add_test(NAME io.gltf_decode.negative_control
           COMMAND ${PELT_NODE} ${_tools}/check_gltf.mjs ${_samples_dir}/creature_draco.glb --expect-triangles 1)
  set_tests_properties(io.gltf_decode.negative_control PROPERTIES FIXTURES_REQUIRED gltf_samples WILL_FAIL TRUE
                                                                  LABELS "io;thirdparty")
  set(_broken /usr/share/assimp/models/glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb)
  if(EXISTS ${_broken})
    add_test(NAME io.gltf_validator.negative_control COMMAND ${PELT_NODE} ${_tools}/validate_gltf.mjs ${_broken})
    set_tests_properties(io.gltf_validator.negative_control PROPERTIES WILL_FAIL TRUE LABELS "io;thirdparty")
  endif()
else()
  message(STATUS "pelt: node or tools/node_modules missing (run tools/setup.sh): glTF validator/decoder checks are off")
endif()
