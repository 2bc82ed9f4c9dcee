// tests/support/engine_mesh.hpp - what an engine's mesh typically looks like
// (interleaved vertices with a colour, 16-bit indices) and its
// pelt::mesh_traits specialization, for the tests that hand pelt an engine's
// own mesh.
#ifndef PELT_TESTS_SUPPORT_ENGINE_MESH_HPP
#define PELT_TESTS_SUPPORT_ENGINE_MESH_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/mesh.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pelt_test {

struct engine_vertex {
    float pos[3];
    float normal[3];
    float uv[2];
    std::uint8_t rgba[4];
};

struct engine_mesh {
    std::vector<engine_vertex> vertices;
    std::vector<std::uint16_t> indices;
};

}  // namespace pelt_test

template <>
struct pelt::mesh_traits<pelt_test::engine_mesh> {
    using engine_mesh = pelt_test::engine_mesh;
    using engine_vertex = pelt_test::engine_vertex;
    static result<mesh_view> view(const engine_mesh& m) {
        return make_interleaved_view(m.vertices.data(), m.vertices.size(), m.indices.data(), m.indices.size(),
                                     offsetof(engine_vertex, pos), offsetof(engine_vertex, normal),
                                     offsetof(engine_vertex, uv), offsetof(engine_vertex, rgba));
    }
    static status resize(engine_mesh& m, std::size_t vertices, std::size_t triangles) {
        m.vertices.assign(vertices, engine_vertex{});
        m.indices.assign(3 * triangles, 0);
        return status::success();
    }
    static mesh_out_view out_view(engine_mesh& m) {
        mesh_out_view o;
        auto* base = reinterpret_cast<unsigned char*>(m.vertices.data());
        o.positions = *vec3_out_view::make(base + offsetof(engine_vertex, pos), m.vertices.size(), sizeof(engine_vertex));
        o.normals = *vec3_out_view::make(base + offsetof(engine_vertex, normal), m.vertices.size(), sizeof(engine_vertex));
        o.uvs = *vec2_out_view::make(base + offsetof(engine_vertex, uv), m.vertices.size(), sizeof(engine_vertex));
        o.indices = m.indices.data();
        o.index_count = m.indices.size();
        o.index_width = 2;
        return o;
    }
};

#endif  // PELT_TESTS_SUPPORT_ENGINE_MESH_HPP
