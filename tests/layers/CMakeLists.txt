# The layering rule (core -> geometry -> anatomy -> skin/fur/wrinkles/tissue ->
# creature.hpp -> io) read from the headers' #include lines.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "pelt: python3 not found; the layering check is off")
  return()
endif()
add_test(NAME layers.include_graph
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR}/include)
add_test(NAME layers.self_test COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)
set_tests_properties(layers.include_graph layers.self_test PROPERTIES LABELS layers TIMEOUT 60)
