pelt_add_example(fur_shader SOURCES main.cpp)
if(PELT_BUILD_TESTS)
  set(_fur_out ${CMAKE_CURRENT_BINARY_DIR}/out)
  file(MAKE_DIRECTORY ${_fur_out})
  add_test(NAME example.fur_shader COMMAND fur_shader --small --out ${_fur_out})
  add_test(NAME example.fur_shader.bad_layers COMMAND fur_shader --small --layers 0 --out ${_fur_out})
  set_tests_properties(example.fur_shader.bad_layers PROPERTIES
                       PASS_REGULAR_EXPRESSION "fur needs at least one shell layer")
  add_test(NAME example.fur_shader.bad_length COMMAND fur_shader --small --length -1 --out ${_fur_out})
  set_tests_properties(example.fur_shader.bad_length PROPERTIES
                       PASS_REGULAR_EXPRESSION "fur length must be finite and > 0")
endif()
