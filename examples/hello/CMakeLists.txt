pelt_add_example(hello SOURCES main.cpp)
if(PELT_BUILD_TESTS)
  add_test(NAME example.hello COMMAND hello)
endif()
