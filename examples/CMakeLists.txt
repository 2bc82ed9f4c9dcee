# Every examples/<name>/CMakeLists.txt is one example program; examples that
# can run without arguments also register a CTest test so they cannot rot.
file(GLOB _example_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _example_dirs)
foreach(d ${_example_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
