pelt_add_test_suite(pelt_core_tests SOURCES status_test.cpp context_test.cpp adapter_test.cpp mesh_test.cpp random_test.cpp
                    name_test.cpp
                    LABELS core)

find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME single_include_fresh COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/amalgamate.py --check)

# Its own binary: it defines PELT_ERROR_ALLOCATE, which every translation unit
# of a program must agree on, so it links neither pelt_odr nor other suites.
add_executable(pelt_status_block_tests status_block_test.cpp)
target_link_libraries(pelt_status_block_tests PRIVATE pelt::pelt GTest::gtest GTest::gtest_main)
pelt_internal_target(pelt_status_block_tests)
add_test(NAME pelt_status_block_tests COMMAND pelt_status_block_tests)
set_tests_properties(pelt_status_block_tests PROPERTIES TIMEOUT 120 LABELS core)
