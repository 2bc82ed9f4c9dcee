#include "pelt/core/adapter.hpp"
#include "pelt/core/mesh.hpp"

#include "support/engine_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <vector>

namespace {

using pelt_test::engine_mesh;
using pelt_test::engine_vertex;

engine_mesh make_quad() {
    engine_mesh m;
    m.vertices = {{{0, 0, 0}, {0, 0, 1}, {0, 0}, {255, 0, 0, 255}},
                  {{1, 0, 0}, {0, 0, 1}, {1, 0}, {0, 255, 0, 255}},
                  {{1, 1, 0}, {0, 0, 1}, {1, 1}, {0, 0, 255, 255}},
                  {{0, 1, 0}, {0, 0, 1}, {0, 1}, {255, 255, 255, 255}}};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

}  // namespace

TEST(adapter, interleaved_view_reads_engine_memory_in_place) {
    const engine_mesh m = make_quad();
    const auto r = pelt::view_of(m);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    const pelt::mesh_view& v = *r;
    ASSERT_EQ(v.vertex_count(), 4u);
    ASSERT_EQ(v.triangle_count(), 2u);
    // Zero copy: the view points into the engine buffer.
    EXPECT_EQ(v.positions.data(), static_cast<const void*>(m.vertices[0].pos));
    EXPECT_EQ(v.positions.stride(), sizeof(engine_vertex));
    EXPECT_EQ(v.indices.width(), 2u);
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(v.positions[i], glm::vec3(m.vertices[i].pos[0], m.vertices[i].pos[1], m.vertices[i].pos[2]));
        EXPECT_EQ(v.normals[i], glm::vec3(0, 0, 1));
        EXPECT_EQ(v.uvs[i], glm::vec2(m.vertices[i].uv[0], m.vertices[i].uv[1]));
    }
    EXPECT_EQ(v.triangle(1), glm::uvec3(0, 2, 3));
    // The colour stream reads the packed RGBA8 bytes.
    ASSERT_EQ(v.colors.size(), 4u);
    EXPECT_EQ(v.colors.format(), pelt::color_format::rgba8);
    EXPECT_EQ(v.colors[1], glm::vec4(0, 1, 0, 1));
    EXPECT_EQ(v.colors[2], glm::vec4(0, 0, 1, 1));
    EXPECT_TRUE(pelt::validate(v).ok());
}

TEST(adapter, float4_colours_and_colour_count_checks) {
    const float c[2][4] = {{0.25f, 0.5f, 0.75f, 1.0f}, {1.0f, 0.0f, 0.0f, 0.5f}};
    auto cv = pelt::color_view::make(c, 2, pelt::color_format::float4);
    ASSERT_TRUE(cv.has_value()) << cv.error().message();
    EXPECT_EQ((*cv)[0], glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
    EXPECT_EQ((*cv)[1].w, 0.5f);
    EXPECT_FALSE(pelt::color_view::make(c, 2, pelt::color_format::float4, 8).has_value());  // overlapping
    EXPECT_FALSE(pelt::color_view::make(nullptr, 2, pelt::color_format::rgba8).has_value());
    const engine_mesh m = make_quad();
    pelt::mesh_view v = *pelt::view_of(m);
    v.colors = *cv;  // 2 colours for 4 vertices
    const pelt::status s = pelt::validate(v);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("colours"), std::string::npos);
}

// An engine layout that does not fit is reported where the view is made.
namespace {
struct tiny_vertex {
    float pos[2];
};
struct tiny_mesh {
    std::vector<tiny_vertex> vertices;
    std::vector<std::uint32_t> indices;
};
}  // namespace

template <>
struct pelt::mesh_traits<tiny_mesh> {
    static result<mesh_view> view(const tiny_mesh& m) {
        return make_interleaved_view(m.vertices.data(), m.vertices.size(), m.indices.data(), m.indices.size(), 0);
    }
};

TEST(adapter, a_bad_engine_layout_is_an_error_of_view_of) {
    tiny_mesh m;
    m.vertices.resize(3);
    m.indices = {0, 1, 2};
    const auto v = pelt::view_of(m);
    ASSERT_FALSE(v.has_value());
    EXPECT_NE(std::string(v.error().message()).find("position offset"), std::string::npos) << v.error().message();
}

TEST(adapter, stride_smaller_than_element_is_rejected) {
    float data[9] = {};
    auto v = pelt::vec3_view::make(data, 3, 8);
    ASSERT_FALSE(v.has_value());
    EXPECT_EQ(v.error().code(), pelt::errc::invalid_argument);
    EXPECT_NE(std::string(v.error().message()).find("smaller than one element"), std::string::npos);
    std::uint32_t idx[3] = {};
    EXPECT_FALSE(pelt::index_view::make(idx, 3, 2).has_value());
    EXPECT_FALSE(pelt::index_view::make_raw(idx, 3, 3).has_value());
}

TEST(adapter, null_data_is_rejected) {
    EXPECT_FALSE(pelt::vec3_view::make(nullptr, 4).has_value());
    EXPECT_TRUE(pelt::vec3_view::make(nullptr, 0).has_value());
}

TEST(adapter, offsets_outside_the_vertex_are_rejected) {
    const engine_mesh m = make_quad();
    auto v = pelt::make_interleaved_view(m.vertices.data(), m.vertices.size(), m.indices.data(), m.indices.size(),
                                         sizeof(engine_vertex) - 4);
    EXPECT_FALSE(v.has_value());
}

TEST(adapter, writes_results_back_into_engine_buffers) {
    pelt::mesh src;
    src.positions = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
    src.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    src.uvs = {{0, 0}, {1, 0}, {0, 1}};
    src.indices = {0, 1, 2};
    engine_mesh dst;
    ASSERT_TRUE(pelt::assign(dst, src).ok());
    ASSERT_EQ(dst.vertices.size(), 3u);
    EXPECT_EQ(dst.vertices[1].pos[0], 2.0f);
    EXPECT_EQ(dst.vertices[2].pos[1], 3.0f);
    EXPECT_EQ(dst.vertices[2].uv[1], 1.0f);
    EXPECT_EQ(dst.vertices[0].normal[2], 1.0f);
    EXPECT_EQ(dst.indices, (std::vector<std::uint16_t>{0, 1, 2}));
}

TEST(adapter, sixteen_bit_engine_indices_refuse_large_meshes) {
    pelt::mesh src;
    src.positions.assign(70000, glm::vec3(0.0f));
    src.indices = {0, 1, 69999};
    engine_mesh dst;
    const pelt::status s = pelt::assign(dst, src);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("16-bit"), std::string::npos);
}

TEST(adapter, pelt_mesh_round_trips_through_a_view) {
    const engine_mesh m = make_quad();
    pelt::mesh copy;
    ASSERT_TRUE(pelt::assign(copy, *pelt::view_of(m)).ok());
    EXPECT_EQ(copy.vertex_count(), 4u);
    EXPECT_EQ(copy.indices, (pelt::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(copy.uvs[2], glm::vec2(1, 1));
}
