pelt_add_test_suite(pelt_creature_tests SOURCES creature_test.cpp creature_face_test.cpp LABELS creature)
# Both files instantiate the whole pipeline: one translation unit compiles it once.
set_target_properties(pelt_creature_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
# grow_creature gives the creature pelt-creature wrote (the skin hash in its report).
# With the glTF reader it also reads the .glb back and checks its morph targets and expression
# animations against the library (and prints the linear-combination error of the expressions).
# Like the end-to-end creature runs it is left out of sanitizer builds, where it
# would only cost a long compile: it needs pelt-creature's own output.
if(PELT_BUILD_EXAMPLES AND NOT PELT_SANITIZE)
  add_executable(pelt_creature_same_as_command same_as_command.cpp)
  target_link_libraries(pelt_creature_same_as_command PRIVATE pelt::pelt)
  set(_creature_glb)
  if(PELT_HAS_GLTF)
    pelt_gltf_implementation()
    target_link_libraries(pelt_creature_same_as_command PRIVATE pelt_gltf_impl)
    target_compile_definitions(pelt_creature_same_as_command PRIVATE PELT_CREATURE_CHECK_GLTF)
    set(_creature_glb ${CMAKE_BINARY_DIR}/examples/pelt-creature/test/out/creature.glb)
  endif()
  pelt_internal_target(pelt_creature_same_as_command)
  add_test(NAME creature.same_as_command
           COMMAND pelt_creature_same_as_command ${CMAKE_BINARY_DIR}/examples/pelt-creature/test/creature-report.json
                   ${_creature_glb})
  set_tests_properties(creature.same_as_command PROPERTIES TIMEOUT 300 LABELS creature
                       FIXTURES_REQUIRED pelt_creature_output)
endif()
