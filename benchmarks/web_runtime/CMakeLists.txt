# The native side of the web viewer's WebAssembly benchmark (tools/runtime_test.mjs --bench):
# the same runtime, set up from the same .glb, the same expression sequence.
if(NOT PELT_HAS_GLTF)
  return()
endif()
pelt_gltf_implementation()
set(_rt ${PROJECT_SOURCE_DIR}/examples/web-viewer/runtime)
pelt_add_benchmark(pelt_web_runtime_bench SOURCES web_runtime_bench.cpp ${_rt}/runtime_api.cpp LIBS pelt::gltf pelt_gltf_impl)
target_include_directories(pelt_web_runtime_bench PRIVATE ${_rt})
