// The one translation unit that holds pelt's glTF/Draco implementation
// (pelt_gltf_impl, built by pelt_gltf_implementation() in
// cmake/pelt_targets.cmake). Programs that use pelt/io/gltf.hpp link it, or
// define PELT_GLTF_IMPLEMENTATION in one of their own files instead.
#define PELT_GLTF_IMPLEMENTATION
#include "pelt/io/gltf.hpp"
