# The web viewer is a static page (nothing to build); its test loads a
# synthetic Draco .glb in headless Chromium and drives the toggles, sliders
# and drag and drop (tools/viewer_test.mjs).
if(PELT_BUILD_TESTS)
  find_program(PELT_NODE node)
  if(PELT_NODE)
    add_test(NAME example.web-viewer COMMAND ${PELT_NODE} ${PROJECT_SOURCE_DIR}/tools/viewer_test.mjs)
    set_tests_properties(example.web-viewer PROPERTIES TIMEOUT 180 LABELS "example;viewer")
  else()
    message(STATUS "pelt: node not found; the web viewer test is not registered")
  endif()
endif()
