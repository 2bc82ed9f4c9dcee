#include <gtest/gtest.h>

#include "pelt/geometry/texel_map.hpp"
#include "pelt/skin/uv_atlas.hpp"
#include "pelt/wrinkles/runtime.hpp"
#include "pelt/wrinkles/surface_furrows.hpp"

#include <cmath>
#include <vector>

namespace {

// An open tube of radius 1 along z: the atlas must cut it, so a ring furrow
// around it crosses a seam.
pelt::mesh tube() {
    const int rings = 12, sectors = 48;
    const float pi = 3.14159265f;
    pelt::mesh m;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            const float a = 2.0f * pi * float(s) / float(sectors);
            m.positions.push_back({std::cos(a), std::sin(a), 2.0f * float(r) / float(rings)});
        }
    auto at = [&](int r, int s) { return std::uint32_t(r * sectors + (s % sectors)); };
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            m.indices.insert(m.indices.end(), {at(r, s), at(r, s + 1), at(r + 1, s + 1)});
            m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s + 1), at(r + 1, s)});
        }
    return m;
}

float value_at(const std::vector<float>& img, std::uint32_t size, glm::vec2 uv) {
    const std::uint32_t x = std::min(size - 1, std::uint32_t(uv.x * float(size)));
    const std::uint32_t y = std::min(size - 1, std::uint32_t(uv.y * float(size)));
    return img[std::size_t(y) * size + x];
}

TEST(SurfaceFurrows, RingAcrossASeamIsDrawnOnBothSidesContinuously) {
    const pelt::mesh m = tube();
    auto atlas = pelt::build_uv_atlas(m);
    ASSERT_TRUE(atlas.has_value()) << atlas.error().message();
    ASSERT_GT(atlas->mesh.vertex_count(), m.vertex_count());  // there is a seam
    const std::uint32_t size = 512;
    pelt::texel_map map;
    const pelt::mesh_view view = pelt::view_of(atlas->mesh);
    ASSERT_TRUE(pelt::build_texel_map(map, view, size, size, 4).ok());
    // Inside texels show points on the tube; gutter texels continue a chart.
    std::size_t inside = 0, gutter = 0;
    for (std::size_t k = 0; k < map.triangle.size(); ++k) {
        if (map.kind[k] == 1) {
            ++inside;
            const glm::vec3 p = map.position(view, k);
            EXPECT_NEAR(std::hypot(p.x, p.y), 1.0f, 0.02f);
        }
        gutter += map.kind[k] == 2;
    }
    EXPECT_GT(inside, 0u);
    EXPECT_GT(gutter, 0u);
    // A ring at mid height, given by points off the surface (they are pulled onto it).
    std::vector<glm::vec3> ring;
    for (int k = 0; k <= 64; ++k) {
        const float a = 6.2831853f * float(k) / 64.0f;
        ring.push_back({1.05f * std::cos(a), 1.05f * std::sin(a), 1.0f});
    }
    pelt::furrow_params fp;
    fp.end_taper = 0.0f;
    pelt::vector<pelt::furrow_stamp> pieces;
    ASSERT_TRUE(pelt::rasterize_surface_furrow(pieces, map, view, ring.data(), ring.size(), 0.3f, fp).ok());
    EXPECT_GE(pieces.size(), 2u);  // one per chart it crosses
    std::vector<float> img(std::size_t(size) * size, 0.0f);
    for (const pelt::furrow_stamp& s : pieces)
        for (std::uint32_t y = s.rect.y0; y < s.rect.y1; ++y)
            for (std::uint32_t x = s.rect.x0; x < s.rect.x1; ++x) img[std::size_t(y) * size + x] += s.at(x, y);
    // Every texel near the ring (by its surface point) is in the groove; the
    // same surface point has the same value in every chart: compare each seam
    // vertex's copies.
    std::size_t compared = 0;
    for (std::size_t v = m.vertex_count(); v < atlas->mesh.vertex_count(); ++v) {
        const std::uint32_t w = atlas->welded_vertex[v];
        const float a = value_at(img, size, atlas->mesh.uvs[v]), b = value_at(img, size, atlas->mesh.uvs[w]);
        EXPECT_NEAR(a, b, 0.25f) << "seam vertex " << v << " at z " << m.positions[w].z;
        if (std::fabs(m.positions[w].z - 1.0f) < 1e-4f) {
            EXPECT_LT(a, -0.7f);  // on the ring: the bottom of the groove, in both charts
            EXPECT_LT(b, -0.7f);
            ++compared;
        }
    }
    EXPECT_GT(compared, 0u);
    // The runtime draws the pieces at the furrow's depth.
    pelt::image_rgba8 base;
    base.width = base.height = size;
    base.pixels.assign(std::size_t(size) * size * 4, 200);
    pelt::runtime_furrow rf;
    rf.stamps = pieces.data();
    rf.stamp_count = pieces.size();
    rf.rest = 1.0f;
    pelt::runtime_setup setup;
    setup.base_color = &base;
    setup.furrows = &rf;
    setup.furrow_count = 1;
    setup.params.normal_map = false;
    auto rt = pelt::wrinkle_runtime::create(setup);
    ASSERT_TRUE(rt.has_value()) << rt.error().message();
    EXPECT_EQ(rt->furrow_count(), 1u);
    EXPECT_EQ(rt->piece_count(), pieces.size());
    for (std::size_t k = 0; k < img.size(); ++k)
        ASSERT_NEAR(rt->height().pixels[k], rt->furrow_depth(0) * img[k], 1e-5f) << k;
    // Stamps and the strain drive do not mix; bad stamps are errors.
    setup.params.drive = pelt::wrinkle_drive::strain;
    EXPECT_EQ(pelt::wrinkle_runtime::create(setup).error().code(), pelt::errc::unsupported);
    setup.params.drive = pelt::wrinkle_drive::action_units;
    pelt::furrow_stamp bad = pieces[0];
    bad.rect.x1 = size + 5;
    rf.stamps = &bad;
    rf.stamp_count = 1;
    EXPECT_EQ(pelt::wrinkle_runtime::create(setup).error().code(), pelt::errc::invalid_argument);
}

TEST(SurfaceFurrows, BadInput) {
    pelt::texel_map map;
    pelt::mesh m = tube();
    EXPECT_EQ(pelt::build_texel_map(map, pelt::view_of(m), 64, 64, 2).code(), pelt::errc::invalid_mesh);  // no UVs
    auto atlas = pelt::build_uv_atlas(m);
    ASSERT_TRUE(atlas.has_value());
    const pelt::mesh_view view = pelt::view_of(atlas->mesh);
    EXPECT_EQ(pelt::build_texel_map(map, view, 64, 64, 100).code(), pelt::errc::invalid_argument);
    ASSERT_TRUE(pelt::build_texel_map(map, view, 64, 64, 2).ok());
    pelt::vector<pelt::furrow_stamp> pieces;
    const glm::vec3 pts[2] = {{1, 0, 1}, {0, 1, 1}};
    EXPECT_EQ(pelt::rasterize_surface_furrow(pieces, map, view, pts, 1, 0.1f, {}).code(), pelt::errc::invalid_argument);
    EXPECT_EQ(pelt::rasterize_surface_furrow(pieces, map, view, pts, 2, -1.0f, {}).code(), pelt::errc::invalid_argument);
    const glm::vec3 nan[2] = {{NAN, 0, 0}, {0, 1, 1}};
    EXPECT_EQ(pelt::rasterize_surface_furrow(pieces, map, view, nan, 2, 0.1f, {}).code(), pelt::errc::invalid_argument);
    const glm::vec3 same[2] = {{1, 0, 1}, {1, 0, 1}};
    EXPECT_EQ(pelt::rasterize_surface_furrow(pieces, map, view, same, 2, 0.1f, {}).code(), pelt::errc::degenerate_input);
}

}  // namespace
