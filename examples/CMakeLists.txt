# Every examples/<name>/CMakeLists.txt is one example program; examples that
# can run without arguments also register a CTest test so they cannot rot.

# examples/common/png.hpp: PNG through stb_image_write (libstb-dev, found
# with the glTF dependencies in the top-level CMakeLists.txt).
if(NOT PELT_STB_INCLUDE_DIR)
  message(STATUS "pelt: the examples write PNG through stb (libstb-dev), which is missing: examples skipped")
  return()
endif()
add_library(pelt_example_png INTERFACE)
target_include_directories(pelt_example_png SYSTEM INTERFACE ${PELT_STB_INCLUDE_DIR})
pelt_add_example(png_check SOURCES common/png_check.cpp LIBS pelt_example_png)
target_include_directories(png_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(PELT_BUILD_TESTS)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/png_check.out)
  add_test(NAME example.png_check COMMAND png_check ${CMAKE_CURRENT_BINARY_DIR}/png_check.out)
endif()

file(GLOB _example_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _example_dirs)
foreach(d ${_example_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
