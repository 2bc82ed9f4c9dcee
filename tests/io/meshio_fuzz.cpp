// libFuzzer target: the OFF, OBJ, STL and PLY readers on arbitrary bytes must
// return a status or a mesh that validates, never crash or hang.
#include "pelt/io/off_obj.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    pelt::mesh_read_options o;
    o.max_vertices = 1u << 20;
    o.max_triangles = 1u << 20;
    const char* text = reinterpret_cast<const char*>(data);
    pelt::result<pelt::mesh> r[4] = {pelt::read_off_from_memory(text, size, o), pelt::read_obj_from_memory(text, size, o),
                                     pelt::read_stl_from_memory(text, size, o), pelt::read_ply_from_memory(text, size, o)};
    for (const auto& m : r)
        if (m.has_value() && !pelt::validate(pelt::view_of(*m)).ok()) __builtin_trap();
    return 0;
}
