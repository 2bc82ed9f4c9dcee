#include <gtest/gtest.h>

#include "pelt/skin/mirror_stitch.hpp"

#include <glm/geometric.hpp>

#include <cmath>

namespace {

// A dome half: a fan in the skin side whose rim lies on the plane x = 0.
pelt::mesh half_dome() {
    pelt::mesh m;
    m.positions.push_back({0.5f, 0.0f, 0.0f});  // apex off the plane
    for (int k = 0; k <= 6; ++k) {
        const float a = 3.14159265f * float(k) / 6.0f;
        m.positions.push_back({0.0f, std::sin(a), std::cos(a)});
    }
    // Counter-clockwise in (up = y, forward = z) faces +x.
    for (std::uint32_t k = 0; k < 6; ++k) {
        m.indices.push_back(0);
        m.indices.push_back(2 + k);
        m.indices.push_back(1 + k);
    }
    m.regions.assign(m.positions.size(), 0);
    return m;
}

TEST(MirrorStitch, SharesTheMidlineAndKeepsOrientation) {
    pelt::mesh half = half_dome();
    pelt::vector<std::uint8_t> shared(half.positions.size(), 1);
    shared[0] = 0;
    const pelt::plane_frame f = pelt::plane_frame::of(pelt::mirror_plane{});
    pelt::mesh out;
    pelt::vector<pelt::skin_side> side;
    pelt::vector<pelt::region_id> mr;
    mr.push_back(1);
    ASSERT_TRUE(pelt::mirror_and_stitch(out, side, half, shared.data(), f, mr).ok());
    EXPECT_EQ(out.positions.size(), 9u);
    EXPECT_EQ(out.indices.size(), 36u);
    EXPECT_EQ(out.regions[8], 1);
    EXPECT_EQ(out.positions[8].x, -0.5f);
    auto t = pelt::analyze_topology(pelt::view_of(out));
    ASSERT_TRUE(t.has_value());
    EXPECT_TRUE(t->manifold());
    EXPECT_TRUE(t->oriented());
    EXPECT_EQ(t->boundary_loop_count, 1u);  // apex - rim end - mirrored apex - other rim end
    // Outward: every triangle's normal points away from the plane on its side.
    for (std::size_t k = 0; k < out.indices.size(); k += 3) {
        const glm::vec3 a = out.positions[out.indices[k]], b = out.positions[out.indices[k + 1]], c = out.positions[out.indices[k + 2]];
        const glm::vec3 n = glm::cross(b - a, c - a);
        EXPECT_GT(n.x * (a.x + b.x + c.x), 0.0f);
    }
    // UVs: two charts side by side; the seam copy duplicates the midline for the mirrored half.
    const pelt::skin_uv_layout l = pelt::fit_uv_layout(out.positions, f);
    pelt::vector<glm::vec2> seam;
    pelt::compute_skin_uvs(out, seam, side, f, l);
    for (std::size_t v = 0; v < out.positions.size(); ++v) {
        EXPECT_GE(out.uvs[v].x, 0.0f);
        EXPECT_LE(out.uvs[v].x, 1.0f);
        EXPECT_GE(out.uvs[v].y, 0.0f);
        EXPECT_LE(out.uvs[v].y, 1.0f);
        if (side[v] == pelt::skin_side::mirrored) {
            EXPECT_GE(out.uvs[v].x, 0.5f);
        } else {
            EXPECT_LE(out.uvs[v].x, 0.5f);
        }
        EXPECT_NEAR(seam[v].x, side[v] == pelt::skin_side::midline ? 1.0f - out.uvs[v].x : out.uvs[v].x, 1e-6f);
    }
    pelt::mesh split;
    pelt::vector<std::uint32_t> remap;
    ASSERT_TRUE(pelt::split_uv_seam(split, out, side, seam, &remap).ok());
    EXPECT_EQ(split.positions.size(), 9u + 7u);
    ASSERT_EQ(remap.size(), split.positions.size());
    for (std::size_t v = 0; v < split.positions.size(); ++v) EXPECT_EQ(split.positions[v], out.positions[remap[v]]);
    for (std::size_t k = 18; k < 36; ++k) EXPECT_GE(split.uvs[split.indices[k]].x, 0.5f);  // mirrored half
    for (std::size_t k = 0; k < 18; ++k) EXPECT_LE(split.uvs[split.indices[k]].x, 0.5f);
}

TEST(MirrorStitch, BadInput) {
    pelt::mesh empty, out;
    pelt::vector<pelt::skin_side> side;
    pelt::vector<pelt::region_id> mr;
    const std::uint8_t flag = 0;
    EXPECT_FALSE(pelt::mirror_and_stitch(out, side, empty, &flag, pelt::plane_frame{}, mr).ok());
    pelt::mesh half = half_dome();
    EXPECT_FALSE(pelt::mirror_and_stitch(out, side, half, nullptr, pelt::plane_frame{}, mr).ok());
}

}  // namespace
