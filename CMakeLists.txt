cmake_minimum_required(VERSION 3.21)
project(pelt VERSION 0.1.0 DESCRIPTION "Header-only creature skin, fur and wrinkle SDK" LANGUAGES CXX)

option(PELT_BUILD_TESTS "Build pelt's tests" ${PROJECT_IS_TOP_LEVEL})
option(PELT_BUILD_EXAMPLES "Build pelt's examples" ${PROJECT_IS_TOP_LEVEL})
option(PELT_BUILD_BENCHMARKS "Build pelt's benchmarks (Google Benchmark; CGAL/Embree peers if found)" OFF)
option(PELT_INSTALL "Generate pelt's install and package files" ${PROJECT_IS_TOP_LEVEL})
option(PELT_USE_SINGLE_INCLUDE "Build tests and examples against single_include/pelt/pelt.hpp" OFF)
option(PELT_SANITIZE "Build pelt's own tests/examples with ASan and UBSan" OFF)
option(PELT_BUILD_FUZZERS "Build libFuzzer targets (clang only) and run them briefly in the tests" OFF)

include(GNUInstallDirs)

find_package(glm CONFIG REQUIRED)

# pelt::pelt - every module that needs only GLM.
add_library(pelt INTERFACE)
add_library(pelt::pelt ALIAS pelt)
target_include_directories(pelt INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(pelt INTERFACE cxx_std_17)
target_link_libraries(pelt INTERFACE glm::glm)

# pelt::gltf - adds the glTF/Draco reader and writer (Draco, nlohmann-json,
# stb: what pelt/io/gltf.hpp includes). It links pelt_gltf_impl, the static
# library holding the implementation translation unit
# (cmake/pelt_gltf_impl.cpp), for add_subdirectory and find_package users
# alike; single-header users define PELT_GLTF_IMPLEMENTATION in one file
# before including single_include/pelt/gltf.hpp.
find_package(draco CONFIG QUIET)
find_path(PELT_NLOHMANN_INCLUDE_DIR nlohmann/json.hpp)
find_path(PELT_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb)
set(PELT_GLTF_MISSING)
if(NOT draco_FOUND)
  list(APPEND PELT_GLTF_MISSING "Draco (libdraco-dev)")
endif()
if(NOT PELT_NLOHMANN_INCLUDE_DIR)
  list(APPEND PELT_GLTF_MISSING "nlohmann-json (nlohmann-json3-dev)")
endif()
if(NOT PELT_STB_INCLUDE_DIR)
  list(APPEND PELT_GLTF_MISSING "stb (libstb-dev)")
endif()
if(NOT PELT_GLTF_MISSING)
  set(PELT_HAS_GLTF ON)
  add_library(pelt_gltf_impl STATIC cmake/pelt_gltf_impl.cpp)
  set_target_properties(pelt_gltf_impl PROPERTIES EXPORT_NAME gltf_impl POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(pelt_gltf_impl PUBLIC pelt draco::draco)
  target_include_directories(pelt_gltf_impl SYSTEM PUBLIC ${PELT_NLOHMANN_INCLUDE_DIR} ${PELT_STB_INCLUDE_DIR})
  add_library(pelt_gltf INTERFACE)
  add_library(pelt::gltf ALIAS pelt_gltf)
  set_target_properties(pelt_gltf PROPERTIES EXPORT_NAME gltf)
  target_link_libraries(pelt_gltf INTERFACE pelt pelt_gltf_impl)
else()
  set(PELT_HAS_GLTF OFF)
endif()

# What a build without pelt::gltf leaves out, said once at the end of configure.
function(pelt_skipped_without_gltf what)
  set_property(GLOBAL APPEND PROPERTY PELT_SKIPPED_WITHOUT_GLTF "${what}")
endfunction()

if(PELT_BUILD_TESTS OR PELT_BUILD_EXAMPLES OR PELT_BUILD_BENCHMARKS)
  include(cmake/pelt_targets.cmake)
endif()

if(PELT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PELT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(PELT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(NOT PELT_HAS_GLTF)
  get_property(_pelt_skipped GLOBAL PROPERTY PELT_SKIPPED_WITHOUT_GLTF)
  list(JOIN PELT_GLTF_MISSING ", " _pelt_missing)
  list(JOIN _pelt_skipped ", " _pelt_skipped)
  if(NOT _pelt_skipped)
    set(_pelt_skipped "nothing else")
  endif()
  message(STATUS "pelt: ${_pelt_missing} not found: pelt::gltf (pelt/io/gltf.hpp) is not available, skipped: "
                 "${_pelt_skipped}")
endif()

if(PELT_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES single_include/pelt/pelt.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pelt_single RENAME pelt.hpp)
  set(_pelt_targets pelt)
  if(PELT_HAS_GLTF)
    list(APPEND _pelt_targets pelt_gltf pelt_gltf_impl)
    install(FILES single_include/pelt/gltf.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pelt_single)
  endif()
  install(TARGETS ${_pelt_targets} EXPORT pelt-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT pelt-targets NAMESPACE pelt:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/pelt)
  configure_package_config_file(cmake/peltConfig.cmake.in ${PROJECT_BINARY_DIR}/peltConfig.cmake
                                INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/pelt)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/peltConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/peltConfig.cmake ${PROJECT_BINARY_DIR}/peltConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/pelt)
endif()
