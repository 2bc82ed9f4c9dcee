# The web viewer is a static page; its test loads a synthetic Draco .glb in
# headless Chromium and drives the toggles, sliders and drag and drop
# (tools/viewer_test.mjs).
#
# pelt's wrinkle runtime in the page: runtime/runtime_api.cpp compiled to
# WebAssembly with Debian's emscripten into <build>/web-viewer/pelt_runtime.js
# (one file, the .wasm inlined, WebAssembly SIMD on; tools/serve.mjs serves it; it decodes the
# file's PNG textures with stb_image itself), and natively into runtime_check, which prints the
# hashes the browser test compares with.
set(_pelt_runtime_dir ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
if(PELT_HAS_GLTF AND EXISTS ${PROJECT_SOURCE_DIR}/cmake/pelt_gltf_impl.cpp)
  pelt_gltf_implementation()
  if(TARGET pelt_gltf_impl)
    pelt_add_example(runtime_check SOURCES ${_pelt_runtime_dir}/runtime_check.cpp ${_pelt_runtime_dir}/runtime_api.cpp
                     LIBS pelt::gltf pelt_gltf_impl)
  endif()
endif()

# The sanitizer configuration skips the WebAssembly build (the optimized ones build it).
find_program(PELT_EMXX em++)
set(PELT_RUNTIME_JS "")
if(PELT_EMXX AND NOT PELT_SANITIZE)
  set(_out ${CMAKE_BINARY_DIR}/web-viewer)
  set(PELT_RUNTIME_JS ${_out}/pelt_runtime.js)
  file(GLOB_RECURSE _pelt_runtime_deps ${PROJECT_SOURCE_DIR}/include/pelt/*.hpp)
  list(APPEND _pelt_runtime_deps ${_pelt_runtime_dir}/runtime_api.cpp ${_pelt_runtime_dir}/runtime_api.hpp
       ${PROJECT_SOURCE_DIR}/examples/common/wrinkle_description.hpp)
  set(_exports _prt_new _prt_set_image _prt_set_png _prt_add_furrow _prt_add_piece _prt_add_binding _prt_set_normal_map _prt_create
      _prt_set_action_unit _prt_set_age _prt_update
      _prt_color _prt_normal _prt_size _prt_dirty_count _prt_dirty_rects _prt_dirty_texels _prt_color_hash_lo _prt_color_hash_hi
      _prt_error _prt_alloc _prt_release _prt_free)
  list(JOIN _exports "\",\"" _exports_joined)
  # A folder with only glm and stb: -I/usr/include would pull the host's libc headers into the build.
  add_custom_command(OUTPUT ${PELT_RUNTIME_JS}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}/sysinc
    COMMAND ${CMAKE_COMMAND} -E create_symlink /usr/include/glm ${_out}/sysinc/glm
    COMMAND ${CMAKE_COMMAND} -E create_symlink ${PELT_STB_INCLUDE_DIR} ${_out}/sysinc/stb
    COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs
            ${PELT_EMXX} -std=c++17 -O3 -msimd128 -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic -Werror
            -DPRT_WITH_PNG=1 -I${PROJECT_SOURCE_DIR}/include -I${_out}/sysinc ${_pelt_runtime_dir}/runtime_api.cpp
            -o ${PELT_RUNTIME_JS} -sSINGLE_FILE=1 -sALLOW_MEMORY_GROWTH=1 -sMODULARIZE=1 -sEXPORT_ES6=1
            -sEXPORT_NAME=createPeltRuntime -sENVIRONMENT=web
            "-sEXPORTED_FUNCTIONS=[\"${_exports_joined}\"]" "-sEXPORTED_RUNTIME_METHODS=[\"UTF8ToString\"]"
    DEPENDS ${_pelt_runtime_deps}
    COMMENT "em++: pelt's wrinkle runtime to WebAssembly (web-viewer/pelt_runtime.js)"
    VERBATIM)
  add_custom_target(pelt_runtime_wasm ALL DEPENDS ${PELT_RUNTIME_JS})
elseif(NOT PELT_EMXX)
  message(STATUS "pelt: em++ not found; the web viewer runs without pelt's wrinkle runtime")
endif()

if(PELT_BUILD_TESTS)
  find_program(PELT_NODE node)
  if(PELT_NODE)
    add_test(NAME example.web-viewer COMMAND ${PELT_NODE} ${PROJECT_SOURCE_DIR}/tools/viewer_test.mjs)
    set_tests_properties(example.web-viewer PROPERTIES TIMEOUT 180 LABELS "example;viewer")
    # The default creature in the viewer with the WebAssembly runtime: same bytes as runtime_check, dirty
    # rectangles only, AU12 changes the lower face and not the forehead.
    if(PELT_RUNTIME_JS AND TARGET runtime_check AND TARGET pelt-creature)
      add_test(NAME example.web-viewer.runtime
               COMMAND ${PELT_NODE} ${PROJECT_SOURCE_DIR}/tools/runtime_test.mjs
                       --glb ${CMAKE_BINARY_DIR}/examples/pelt-creature/test/out/creature.glb
                       --runtime ${PELT_RUNTIME_JS} --check $<TARGET_FILE:runtime_check>
                       --cases ${_pelt_runtime_dir}/cases.json)
      set_tests_properties(example.web-viewer.runtime PROPERTIES TIMEOUT 300 LABELS "example;viewer"
                           FIXTURES_REQUIRED pelt_creature_output)
    endif()
    # The wrinkle maps for engines without pelt: the reference shader draws the runtime's colour map.
    if(PELT_RUNTIME_JS AND TARGET pelt-creature)
      add_test(NAME example.web-viewer.wrinkle_maps
               COMMAND ${PELT_NODE} ${PROJECT_SOURCE_DIR}/tools/wrinkle_maps_test.mjs
                       --glb ${CMAKE_BINARY_DIR}/examples/pelt-creature/test/out/creature.glb --runtime ${PELT_RUNTIME_JS})
      set_tests_properties(example.web-viewer.wrinkle_maps PROPERTIES TIMEOUT 300 LABELS "example;viewer"
                           FIXTURES_REQUIRED pelt_creature_output)
    endif()
  else()
    message(STATUS "pelt: node not found; the web viewer test is not registered")
  endif()
  # The set-up pelt-creature writes rebuilds the library's own runtime: a creature drawn
  # smiling at 70 (the bindings and the age enter the file's color map) is redrawn exactly
  # by runtime_check from the file's extras and textures alone; and --no-morph-targets left
  # every target and animation out of that file. A whole pipeline: optimized builds only.
  if(TARGET runtime_check AND TARGET pelt-creature AND NOT PELT_SANITIZE AND PELT_NODE)
    set(_baked ${CMAKE_CURRENT_BINARY_DIR}/baked)
    file(MAKE_DIRECTORY ${_baked})
    set(_no_targets "var b = require('fs').readFileSync('out/creature.glb'), j = JSON.parse(b.subarray(20, 20 + b.readUInt32LE(12))), t = j.meshes.filter((m) => m.primitives.some((p) => p.targets)).length, a = (j.animations || []).length, r = (console.log('--no-morph-targets: ' + t + ' meshes with targets, ' + a + ' animations'), process.exit(t || a ? 1 : 0))")
    add_test(NAME example.web-viewer.runtime_baked
             COMMAND sh -c "rm -rf out && \"$1\" --expression smile --age 70 --no-morph-targets --no-preview -o out/creature.glb >/dev/null && \"$2\" out/creature.glb \"$3\" >/dev/null && \"$4\" -e \"$5\""
                     sh $<TARGET_FILE:pelt-creature> $<TARGET_FILE:runtime_check> ${_pelt_runtime_dir}/cases.json ${PELT_NODE} "${_no_targets}"
             WORKING_DIRECTORY ${_baked})
    set_tests_properties(example.web-viewer.runtime_baked PROPERTIES TIMEOUT 300 LABELS "example;viewer")
  endif()
endif()
