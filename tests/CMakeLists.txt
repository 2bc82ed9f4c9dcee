find_package(GTest REQUIRED)

# pelt_add_test_suite(<name> SOURCES ... [LIBS ...] [LABELS ...]): one GoogleTest
# binary, registered with CTest, with the ODR translation units linked in.
function(pelt_add_test_suite name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/tests/support/test_main.cpp)
  target_link_libraries(${name} PRIVATE pelt::pelt pelt_odr GTest::gtest ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE PELT_TEST_DATA_DIR="${PELT_TEST_DATA_DIR}"
                                             PELT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  pelt_internal_target(${name})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# pelt_add_fuzzer(<name> SOURCE <file> [LIBS ...] [SECONDS n] [CORPUS dir]): a
# libFuzzer target, run briefly by the test suite when PELT_BUILD_FUZZERS is on.
function(pelt_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SOURCE;SECONDS;CORPUS" "LIBS" ${ARGN})
  if(NOT PELT_BUILD_FUZZERS)
    return()
  endif()
  if(NOT ARG_SECONDS)
    set(ARG_SECONDS 20)
  endif()
  add_executable(${name} ${ARG_SOURCE})
  target_link_libraries(${name} PRIVATE pelt::pelt ${ARG_LIBS})
  pelt_internal_target(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  file(MAKE_DIRECTORY ${corpus})
  set(dirs ${corpus})
  if(ARG_CORPUS)
    list(APPEND dirs ${ARG_CORPUS})
  endif()
  # A fixed seed keeps the test run reproducible; explore with other seeds by hand.
  add_test(NAME ${name} COMMAND ${name} -seed=1 -runs=50000 -max_total_time=${ARG_SECONDS} -rss_limit_mb=4096 -timeout=10 ${dirs})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
endfunction()

# Where tests unpack real data sets that Debian packages ship (libcgal-demo,
# assimp-testmodels). Nothing is copied into the repository.
set(PELT_TEST_DATA_DIR ${CMAKE_BINARY_DIR}/test-data)
file(MAKE_DIRECTORY ${PELT_TEST_DATA_DIR})
set(_cgal_data /usr/share/doc/libcgal-demo/examples/data.tar.gz)
if(NOT EXISTS ${_cgal_data})
  file(GLOB _cgal_data /usr/share/doc/libcgal-demo/*/data.tar.gz /usr/share/doc/libcgal-demo/data.tar.gz)
endif()
if(_cgal_data AND NOT EXISTS ${PELT_TEST_DATA_DIR}/data/meshes)
  list(GET _cgal_data 0 _cgal_data)
  execute_process(COMMAND ${CMAKE_COMMAND} -E tar xzf ${_cgal_data} data/meshes
                  WORKING_DIRECTORY ${PELT_TEST_DATA_DIR} RESULT_VARIABLE _untar)
endif()

# tinygltf (header-only, optional): pelt/io/tinygltf.hpp and its tests need it.
find_path(PELT_TINYGLTF_INCLUDE_DIR tiny_gltf.h)

# Every header, alone in its own translation unit (twice, to check the guards).
file(GLOB_RECURSE _pelt_headers RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/pelt/*.hpp)
set(_header_tus)
foreach(h ${_pelt_headers})
  if(h MATCHES "^pelt/io/(gltf|tinygltf|json|recipe_json)" AND NOT PELT_HAS_GLTF)
    continue()
  endif()
  if(h STREQUAL "pelt/io/tinygltf.hpp" AND NOT PELT_TINYGLTF_INCLUDE_DIR)
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${h} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${h}>\n#include <${h}>\nint pelt_header_${id}() { return 0; }\n")
  list(APPEND _header_tus ${tu})
endforeach()
set(tu ${CMAKE_CURRENT_BINARY_DIR}/headers/single_include.cpp)
file(CONFIGURE OUTPUT ${tu} CONTENT "#include \"${PROJECT_SOURCE_DIR}/single_include/pelt/pelt.hpp\"\nint pelt_header_single() { return 0; }\n")
list(APPEND _header_tus ${tu})
add_library(pelt_header_check OBJECT ${_header_tus})
target_link_libraries(pelt_header_check PRIVATE pelt::pelt)
if(PELT_HAS_GLTF)
  target_link_libraries(pelt_header_check PRIVATE pelt::gltf)
endif()
target_compile_options(pelt_header_check PRIVATE ${PELT_STRICT_FLAGS})

# ODR: every header in two translation units of every test binary.
add_library(pelt_odr STATIC odr/odr_a.cpp odr/odr_b.cpp)
target_link_libraries(pelt_odr PUBLIC pelt::pelt)
pelt_internal_target(pelt_odr)

# Module suites: each tests/<module>/CMakeLists.txt calls pelt_add_test_suite.
file(GLOB _suite_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _suite_dirs)
foreach(d ${_suite_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
