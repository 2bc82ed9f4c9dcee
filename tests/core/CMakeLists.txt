pelt_add_test_suite(pelt_core_tests SOURCES status_test.cpp context_test.cpp adapter_test.cpp mesh_test.cpp random_test.cpp
                    name_test.cpp
                    LABELS core)

find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME single_include_fresh COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/amalgamate.py --check)

# Its own binary: it defines PELT_ERROR_ALLOCATE, which every translation unit
# of a program must agree on, so it links neither pelt_odr nor other suites,
# and it includes pelt itself (the single header in that configuration)
# after its definitions instead of having the single header forced in first.
add_executable(pelt_status_block_tests status_block_test.cpp)
target_compile_options(pelt_status_block_tests PRIVATE ${PELT_STRICT_FLAGS})
if(PELT_SANITIZE)
  target_compile_options(pelt_status_block_tests PRIVATE ${PELT_SANITIZER_FLAGS})
  target_link_options(pelt_status_block_tests PRIVATE -fsanitize=address,undefined)
endif()
if(PELT_USE_SINGLE_INCLUDE)
  target_include_directories(pelt_status_block_tests PRIVATE ${PROJECT_SOURCE_DIR}/single_include)
  target_compile_definitions(pelt_status_block_tests PRIVATE PELT_STATUS_BLOCK_SINGLE_HEADER)
else()
  target_include_directories(pelt_status_block_tests PRIVATE ${PROJECT_SOURCE_DIR}/include)
endif()
target_link_libraries(pelt_status_block_tests PRIVATE glm::glm GTest::gtest GTest::gtest_main)
add_test(NAME pelt_status_block_tests COMMAND pelt_status_block_tests)
set_tests_properties(pelt_status_block_tests PROPERTIES TIMEOUT 120 LABELS core)
