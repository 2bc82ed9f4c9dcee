# engine_irrlicht: pelt inside Irrlicht 1.8 (Debian's libirrlicht-dev), drawn
# by its software renderer. Skipped with one message when Irrlicht is missing.
find_path(PELT_IRRLICHT_INCLUDE_DIR irrlicht/irrlicht.h)
find_library(PELT_IRRLICHT_LIBRARY Irrlicht)
if(NOT PELT_IRRLICHT_INCLUDE_DIR OR NOT PELT_IRRLICHT_LIBRARY)
  message(STATUS "pelt: Irrlicht (libirrlicht-dev) not found; examples/engine_irrlicht is skipped")
  return()
endif()
find_package(Threads REQUIRED)
pelt_add_example(engine_irrlicht SOURCES main.cpp LIBS ${PELT_IRRLICHT_LIBRARY} Threads::Threads)
target_include_directories(engine_irrlicht SYSTEM PRIVATE ${PELT_IRRLICHT_INCLUDE_DIR})

if(PELT_BUILD_TESTS)
  find_program(PELT_XVFB Xvfb)
  if(PELT_XVFB)
    # Headless: the test starts its own X server, renders a small creature
    # (one skin level, split into several 16-bit buffers), regrows it with a
    # second seed in the same engine, and checks the frames and the heap.
    add_test(NAME example.engine_irrlicht
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_headless.sh $<TARGET_FILE:engine_irrlicht>
                     --check --seed 1 --seed 7 --subdiv 1 --frames 4 --fur-layers 6 --texture 256
                     --max-buffer-vertices 600 --size 320x240 --out ${CMAKE_CURRENT_BINARY_DIR}/frames)
    # Leak checking is the example's own (the engine heap must be empty at the
    # end); Irrlicht and libX11 keep memory until exit, which LeakSanitizer
    # would report.
    set_tests_properties(example.engine_irrlicht PROPERTIES TIMEOUT 600 LABELS example
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  else()
    message(STATUS "pelt: Xvfb not found; the engine_irrlicht test is skipped (tools/setup.sh installs xvfb)")
  endif()
endif()
