# cmake -DPELT_SOURCE=... -DWORK=... -DCXX=... -DGENERATOR=... [-DHAS_GLTF=ON -DSTB_DIR=... -DNLOHMANN_DIR=...]
#       -P run_consumers.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

set(common -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release)

# 1. install, then find_package(pelt)
run(${CMAKE_COMMAND} -S ${PELT_SOURCE} -B ${WORK}/pelt-build ${common} -DPELT_BUILD_TESTS=OFF
    -DPELT_BUILD_EXAMPLES=OFF -DPELT_INSTALL=ON -DCMAKE_INSTALL_PREFIX=${WORK}/prefix)
run(${CMAKE_COMMAND} --build ${WORK}/pelt-build)  # pelt_gltf_impl, when pelt::gltf is available
run(${CMAKE_COMMAND} --install ${WORK}/pelt-build)
if(NOT EXISTS ${WORK}/prefix/include/pelt/pelt.hpp)
  message(FATAL_ERROR "install did not place include/pelt/pelt.hpp")
endif()
if(NOT HAS_GLTF)
  set(HAS_GLTF OFF)
endif()
run(${CMAKE_COMMAND} -S ${PELT_SOURCE}/tests/consumers/find_package -B ${WORK}/fp-build ${common}
    -DCMAKE_PREFIX_PATH=${WORK}/prefix -DPELT_EXPECT_GLTF=${HAS_GLTF})
run(${CMAKE_COMMAND} --build ${WORK}/fp-build)
run(${WORK}/fp-build/consumer ${WORK}/find_package.glb)

# 2. add_subdirectory(pelt)
run(${CMAKE_COMMAND} -S ${PELT_SOURCE}/tests/consumers/add_subdirectory -B ${WORK}/as-build ${common}
    -DPELT_SOURCE=${PELT_SOURCE} -DPELT_EXPECT_GLTF=${HAS_GLTF})
run(${CMAKE_COMMAND} --build ${WORK}/as-build)
run(${WORK}/as-build/consumer ${WORK}/add_subdirectory.glb)

# 3. the single header alone (plus GLM), no CMake package at all
#    (with the glTF path: single_include/pelt/gltf.hpp, its implementation in
#    the one file, Draco linked)
set(single_gltf)
if(HAS_GLTF)
  set(single_gltf -DPELT_CONSUMER_GLTF -DPELT_CONSUMER_SINGLE_HEADER -isystem ${STB_DIR} -ldraco)
  if(NLOHMANN_DIR AND NOT NLOHMANN_DIR STREQUAL "/usr/include")  # -isystem /usr/include breaks #include_next
    list(APPEND single_gltf -isystem ${NLOHMANN_DIR})
  endif()
endif()
run(${CXX} -std=c++17 -Wall -Wextra -Wpedantic -Werror -fno-exceptions -fno-rtti -I${PELT_SOURCE}/single_include
    ${PELT_SOURCE}/tests/consumers/consumer_main.cpp ${single_gltf} -o ${WORK}/single-consumer)
run(${WORK}/single-consumer ${WORK}/single_header.glb)
if(HAS_GLTF)
  foreach(glb find_package add_subdirectory single_header)
    if(NOT EXISTS ${WORK}/${glb}.glb)
      message(FATAL_ERROR "the ${glb} consumer wrote no ${glb}.glb")
    endif()
  endforeach()
endif()
message(STATUS "all three consumers built and ran")

# 4. a configure without Draco passes and says, once, what it skipped
execute_process(COMMAND ${CMAKE_COMMAND} -S ${PELT_SOURCE} -B ${WORK}/no-draco ${common} -DPELT_BUILD_TESTS=ON
                        -DPELT_BUILD_EXAMPLES=ON -DPELT_INSTALL=ON -DCMAKE_DISABLE_FIND_PACKAGE_draco=ON
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring without Draco failed (${rc}):\n${out}\n${err}")
endif()
string(REGEX MATCHALL "pelt: [^\n]*not found: pelt::gltf[^\n]*skipped: [^\n]*" said "${out}")
list(LENGTH said n)
if(NOT n EQUAL 1 OR NOT said MATCHES "Draco" OR NOT said MATCHES "pelt-creature")
  message(FATAL_ERROR "a configure without Draco should say once what it skipped; it said:\n${out}")
endif()
message(STATUS "without Draco: ${said}")
