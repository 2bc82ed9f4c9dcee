pelt_add_test_suite(pelt_core_tests SOURCES status_test.cpp context_test.cpp adapter_test.cpp mesh_test.cpp random_test.cpp
                    name_test.cpp
                    LABELS core)

find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME single_include_fresh COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/amalgamate.py --check)
