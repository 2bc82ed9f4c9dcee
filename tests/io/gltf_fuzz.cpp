// libFuzzer target: pelt's glTF/GLB reader on arbitrary bytes must return a
// status or a valid scene, never crash, hang or exhaust memory. This TU holds
// the implementation so that libFuzzer's coverage sees the reader.
#define PELT_GLTF_IMPLEMENTATION
#include "pelt/io/gltf.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    pelt::read_options o;
    o.max_file_bytes = 1u << 24;
    o.max_vertices = 1u << 20;
    o.max_triangles = 1u << 20;
    o.max_texture_size = 512;
    auto r = pelt::read_gltf_from_memory(data, size, o);
    if (r.has_value())
        for (const auto& m : r->meshes)
            if (!pelt::validate(pelt::view_of(m.mesh)).ok()) __builtin_trap();
    return 0;
}
