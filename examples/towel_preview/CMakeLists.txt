# towel
pelt_add_example(towel_preview SOURCES main.cpp LIBS pelt_example_png)
target_include_directories(towel_preview PRIVATE ${PROJECT_SOURCE_DIR}/examples)
if(PELT_BUILD_TESTS)
  add_test(NAME example.towel_preview COMMAND towel_preview ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME example.towel_preview_bad_input COMMAND towel_preview ${CMAKE_CURRENT_BINARY_DIR} /nonexistent.off)
  set_tests_properties(example.towel_preview_bad_input PROPERTIES WILL_FAIL TRUE)
endif()
