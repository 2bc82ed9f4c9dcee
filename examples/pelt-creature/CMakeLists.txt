# pelt-creature: the command that grows a creature and writes its .glb and previews.
if(NOT PELT_HAS_GLTF)
  pelt_skipped_without_gltf("pelt-creature (it writes .glb files) and its tests")
  return()
endif()
find_package(Threads REQUIRED)
pelt_gltf_implementation()
set(_pelt_creature_libs Threads::Threads pelt::gltf pelt_example_png)
# Artists' anatomy files (FBX, DAE, OBJ, PLY, STL) through Debian's Assimp, when found:
# a dependency of this command only, never of the header-only SDK.
set(_pelt_creature_sources main.cpp cli.cpp report.cpp files.cpp pipeline.cpp anatomy_io.cpp morph.cpp raster_preview.cpp)
find_package(assimp CONFIG QUIET)
if(TARGET assimp::assimp)
  list(APPEND _pelt_creature_sources anatomy_assimp.cpp)
  list(APPEND _pelt_creature_libs assimp::assimp)
  set(PELT_CREATURE_HAVE_ASSIMP ON)
else()
  set(PELT_CREATURE_HAVE_ASSIMP OFF)
  message(STATUS "pelt: Assimp (libassimp-dev) not found: pelt-creature reads glTF and JSON anatomy only; its FBX, DAE, OBJ, PLY and STL reader and tests are skipped")
endif()
pelt_add_example(pelt-creature SOURCES ${_pelt_creature_sources} LIBS ${_pelt_creature_libs})
target_include_directories(pelt-creature PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(pelt-creature PRIVATE PELT_CREATURE_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools"
                                                 PELT_CREATURE_HAVE_ASSIMP=$<BOOL:${PELT_CREATURE_HAVE_ASSIMP}>)

# The end-to-end tests need the skin and warm-towel modules (stages wired as they land).
if(EXISTS ${PROJECT_SOURCE_DIR}/include/pelt/skin/bottom_up.hpp AND EXISTS ${PROJECT_SOURCE_DIR}/include/pelt/skin/warm_towel.hpp)
  set(_pelt_creature_complete ON)
else()
  set(_pelt_creature_complete OFF)
  message(STATUS "pelt: pelt-creature end-to-end tests need pelt/skin/bottom_up.hpp and pelt/skin/warm_towel.hpp")
endif()
if(PELT_BUILD_TESTS AND _pelt_creature_complete)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/test)
  # The README's main job: no arguments, in a fresh directory, writes out/creature.glb (+ previews).
  add_test(NAME example.pelt-creature.default
           COMMAND sh -c "rm -rf out && \"$<TARGET_FILE:pelt-creature>\" --json > creature-report.json"
           WORKING_DIRECTORY ${_dir})
  set_tests_properties(example.pelt-creature.default PROPERTIES TIMEOUT 600 LABELS example
                       FIXTURES_SETUP pelt_creature_output)
  file(MAKE_DIRECTORY ${_dir})
  find_program(PELT_NODE node)
  if(PELT_NODE)
    # Khronos validator (0 errors, 0 warnings) and a Draco decode that matches the reported counts.
    add_test(NAME example.pelt-creature.check
             COMMAND ${PELT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_creature.mjs creature-report.json
             WORKING_DIRECTORY ${_dir})
    # The viewer loads the file in headless Chromium with the reported triangle count; in the same
    # browser start: the framing rule (>= 25% of each view, nothing at the border), bare skin in a
    # flat-colour render (<= 3% of skin and fur), rays through the eyes and mouth hit the creature, rays
    # from the front see at least half of each pupil (fur and fins alpha-tested), and
    # three.js reads the same morph target names (targetNames) on every mesh.
    add_test(NAME example.pelt-creature.viewer
             COMMAND sh -c "\"${PELT_NODE}\" \"${PROJECT_SOURCE_DIR}/tools/screenshot.mjs\" out/creature.glb --out-prefix viewer-check --width 480 --height 360 --min-coverage 0.25 --classify --max-bare 0.03 --probe-openings --expect-triangles $(\"${PELT_NODE}\" -p 'require(\"./creature-report.json\").summary.output.triangles') --expect-morph-targets $(\"${PELT_NODE}\" -p '(require(\"./creature-report.json\").summary.morph || {targets: 0}).targets')"
             WORKING_DIRECTORY ${_dir})
    set_tests_properties(example.pelt-creature.check example.pelt-creature.viewer PROPERTIES
                         TIMEOUT 300 LABELS example FIXTURES_REQUIRED pelt_creature_output)
  endif()
  # The whole pipeline under ASan takes many minutes (the warm towel alone);
  # the end-to-end tests run in the optimized configurations of tools/test.sh.
  if(PELT_SANITIZE)
    set_tests_properties(example.pelt-creature.default PROPERTIES DISABLED ON)
    if(PELT_NODE)
      set_tests_properties(example.pelt-creature.check example.pelt-creature.viewer PROPERTIES DISABLED ON)
    endif()
  endif()
endif()
# Anatomy without a recipe: the built-in creature's anatomy written to glTF
# grows a creature with a derived recipe under --strict, and the recipe written
# with --write-recipe, read back, grows the same skin. Whole pipelines: too
# slow under ASan, they run in the optimized builds.
if(PELT_BUILD_TESTS AND _pelt_creature_complete AND NOT PELT_SANITIZE AND PELT_NODE)
  set(_artist_writer "")
  if(PELT_CREATURE_HAVE_ASSIMP)
    # The test setup writes an artist's anatomy file with Assimp's exporter.
    add_executable(write_artist_anatomy test/write_artist_anatomy.cpp)
    target_link_libraries(write_artist_anatomy PRIVATE pelt::pelt assimp::assimp)
    pelt_internal_target(write_artist_anatomy)
    set(_artist_writer $<TARGET_FILE:write_artist_anatomy>)
  endif()
  add_test(NAME example.pelt-creature.no_recipe
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/no_recipe_test.sh $<TARGET_FILE:pelt-creature> ${CMAKE_CURRENT_BINARY_DIR}/no-recipe
                   ${_artist_writer})
  set_tests_properties(example.pelt-creature.no_recipe PROPERTIES TIMEOUT 600 LABELS example)
  if(PELT_CREATURE_HAVE_ASSIMP)
    # The writer is not a dependency of anything else: a build of selected
    # targets would leave it out, so the test builds it first (a no-op when it
    # is up to date).
    add_test(NAME example.pelt-creature.build_artist_writer
             COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target write_artist_anatomy)
    set_tests_properties(example.pelt-creature.build_artist_writer PROPERTIES
                         FIXTURES_SETUP pelt_artist_writer LABELS example)
    set_tests_properties(example.pelt-creature.no_recipe PROPERTIES FIXTURES_REQUIRED pelt_artist_writer)
  endif()
endif()
if(PELT_BUILD_TESTS)
  # The preview renderer on scenes whose pictures are known.
  find_package(GTest REQUIRED)
  pelt_add_test_suite(pelt_creature_raster_tests SOURCES raster_preview_test.cpp raster_preview.cpp
                      LIBS pelt::gltf pelt_example_png LABELS example)
  target_include_directories(pelt_creature_raster_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/examples)
  add_test(NAME example.pelt-creature.bad_input
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh $<TARGET_FILE:pelt-creature> ${CMAKE_CURRENT_BINARY_DIR}/bad-input
                   $<IF:$<BOOL:${_pelt_creature_complete}>,complete,partial>
                   $<IF:$<BOOL:${PELT_CREATURE_HAVE_ASSIMP}>,assimp,no-assimp>)
  set_tests_properties(example.pelt-creature.bad_input PROPERTIES TIMEOUT 300 LABELS example)
  if(PELT_SANITIZE AND PELT_CREATURE_HAVE_ASSIMP)
    set_tests_properties(example.pelt-creature.bad_input PROPERTIES
                         ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/test/lsan_assimp.supp")
  endif()
endif()
