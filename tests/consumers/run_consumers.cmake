# cmake -DPELT_SOURCE=... -DWORK=... -DCXX=... -DGENERATOR=... -P run_consumers.cmake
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
run(${CMAKE_COMMAND} --install ${WORK}/pelt-build)
if(NOT EXISTS ${WORK}/prefix/include/pelt/pelt.hpp)
  message(FATAL_ERROR "install did not place include/pelt/pelt.hpp")
endif()
run(${CMAKE_COMMAND} -S ${PELT_SOURCE}/tests/consumers/find_package -B ${WORK}/fp-build ${common}
    -DCMAKE_PREFIX_PATH=${WORK}/prefix)
run(${CMAKE_COMMAND} --build ${WORK}/fp-build)
run(${WORK}/fp-build/consumer)

# 2. add_subdirectory(pelt)
run(${CMAKE_COMMAND} -S ${PELT_SOURCE}/tests/consumers/add_subdirectory -B ${WORK}/as-build ${common}
    -DPELT_SOURCE=${PELT_SOURCE})
run(${CMAKE_COMMAND} --build ${WORK}/as-build)
run(${WORK}/as-build/consumer)

# 3. the single header alone (plus GLM), no CMake package at all
run(${CXX} -std=c++17 -Wall -Wextra -Wpedantic -Werror -fno-exceptions -fno-rtti -I${PELT_SOURCE}/single_include
    ${PELT_SOURCE}/tests/consumers/consumer_main.cpp -o ${WORK}/single-consumer)
run(${WORK}/single-consumer)
message(STATUS "all three consumers built and ran")
