pelt_add_example(triangulate SOURCES main.cpp)
if(PELT_BUILD_TESTS)
  set(_d ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME example.triangulate.good
           COMMAND triangulate ${_d}/square_with_hole.txt --constraints ${_d}/square_with_hole_segments.txt
                   --hole 5 5 --out ${CMAKE_CURRENT_BINARY_DIR}/square_with_hole.tri)
  set_tests_properties(example.triangulate.good PROPERTIES PASS_REGULAR_EXPRESSION "wrote 8 triangles")
  add_test(NAME example.triangulate.bad_point COMMAND triangulate ${_d}/bad_points.txt)
  set_tests_properties(example.triangulate.bad_point PROPERTIES WILL_FAIL TRUE)
  add_test(NAME example.triangulate.bad_point_message COMMAND triangulate ${_d}/bad_points.txt)
  set_tests_properties(example.triangulate.bad_point_message PROPERTIES PASS_REGULAR_EXPRESSION "bad_points.txt:4: ")
  add_test(NAME example.triangulate.bad_segments
           COMMAND triangulate ${_d}/square_with_hole.txt --constraints ${_d}/bad_segments.txt)
  set_tests_properties(example.triangulate.bad_segments PROPERTIES PASS_REGULAR_EXPRESSION "bad_segments.txt:2: .*out of range")
  add_test(NAME example.triangulate.collinear COMMAND triangulate ${_d}/collinear.txt)
  set_tests_properties(example.triangulate.collinear PROPERTIES PASS_REGULAR_EXPRESSION "collinear")
  add_test(NAME example.triangulate.missing_file COMMAND triangulate ${_d}/does_not_exist.txt)
  set_tests_properties(example.triangulate.missing_file PROPERTIES WILL_FAIL TRUE)
endif()
