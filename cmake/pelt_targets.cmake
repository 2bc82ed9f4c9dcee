# Helpers for pelt's own tests, examples and benchmarks. The warning,
# no-exception and sanitizer flags live here and are never exported.

set(PELT_STRICT_FLAGS -Wall -Wextra -Wpedantic -Werror -fno-exceptions -fno-rtti)
set(PELT_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# pelt_internal_target(<target>): strict flags, sanitizers when asked, and the
# single header forced in first when PELT_USE_SINGLE_INCLUDE is on (its
# include guards then turn every later include of a module header into a
# no-op, so the target really compiles against the single header).
function(pelt_internal_target target)
  target_compile_options(${target} PRIVATE ${PELT_STRICT_FLAGS})
  if(PELT_SANITIZE)
    target_compile_options(${target} PRIVATE ${PELT_SANITIZER_FLAGS})
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(PELT_USE_SINGLE_INCLUDE)
    target_compile_options(${target} PRIVATE -include ${PROJECT_SOURCE_DIR}/single_include/pelt/pelt.hpp)
  endif()
endfunction()

# pelt_gltf_implementation(): pelt_gltf_impl (made with pelt::gltf in the
# top-level CMakeLists.txt) gets pelt's own warning and sanitizer flags when
# pelt builds its tests and examples.
function(pelt_gltf_implementation)
  if(NOT PELT_HAS_GLTF)
    return()
  endif()
  get_target_property(_done pelt_gltf_impl PELT_INTERNAL_FLAGS)
  if(NOT _done)
    pelt_internal_target(pelt_gltf_impl)
    set_target_properties(pelt_gltf_impl PROPERTIES PELT_INTERNAL_FLAGS ON)
  endif()
endfunction()

# pelt_add_example(<name> SOURCES ... [LIBS ...]): an example program.
function(pelt_add_example name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE pelt::pelt ${ARG_LIBS})
  pelt_internal_target(${name})
endfunction()
