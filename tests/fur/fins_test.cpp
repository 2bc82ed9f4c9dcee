#include "pelt/fur/fins.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fur/fur_test_meshes.hpp"

TEST(fur_fins, one_quad_per_edge_from_root_to_tip) {
    const pelt::mesh skin = pelt_test::fur_grid(2);  // 9 vertices, 8 faces, 16 edges (8 on the boundary)
    pelt::shell_options so;
    so.length = 0.5f;
    so.comb_direction = {1, 0, 0};
    so.comb_strength = 0.5f;
    so.gravity_strength = 0.2f;
    auto shells = pelt::build_shells(skin, so);
    ASSERT_TRUE(shells.has_value());
    auto fins = pelt::build_fins(skin, *shells);
    ASSERT_TRUE(fins.has_value()) << fins.error().message();
    EXPECT_EQ(fins->fin_count(), 16u);
    EXPECT_EQ(fins->fins.vertex_count(), 64u);
    EXPECT_EQ(fins->fins.triangle_count(), 32u);
    EXPECT_TRUE(pelt::validate(pelt::view_of(fins->fins)).ok());
    for (std::size_t f = 0; f < fins->fin_count(); ++f) {
        const std::uint32_t a = fins->edges[2 * f], b = fins->edges[2 * f + 1];
        const glm::vec3* p = fins->fins.positions.data() + 4 * f;
        EXPECT_EQ(p[0], skin.positions[a]);
        EXPECT_EQ(p[1], skin.positions[b]);
        EXPECT_LT(glm::length(p[2] - shells->position(skin.positions[b], b, 1.0f)), 1e-6f);
        EXPECT_LT(glm::length(p[3] - shells->position(skin.positions[a], a, 1.0f)), 1e-6f);
        EXPECT_EQ(fins->fins.uvs[4 * f].y, 0.0f);
        EXPECT_EQ(fins->fins.uvs[4 * f + 3].y, 1.0f);
        for (int q = 0; q < 4; ++q) {
            EXPECT_LT(glm::length(fins->normal0[4 * f + q] - glm::vec3(0, 0, 1)), 1e-6f);
            EXPECT_LT(glm::length(fins->normal1[4 * f + q] - glm::vec3(0, 0, 1)), 1e-6f);
        }
    }
    pelt::fin_options fo;
    fo.boundary_edges = false;
    EXPECT_EQ(pelt::build_fins(skin, *shells, fo)->fin_count(), 8u);
}

TEST(fur_fins, fade_follows_the_documented_formula) {
    const glm::vec3 n0 = glm::normalize(glm::vec3(1, 0, 1)), n1 = glm::normalize(glm::vec3(-1, 0, 1));
    EXPECT_FLOAT_EQ(pelt::fin_fade(n0, n1, {1, 0, 0}, 0.3f), 1.0f);   // silhouette: normals disagree
    EXPECT_FLOAT_EQ(pelt::fin_fade(n0, n1, {0, 0, 1}, 0.3f), 0.0f);   // face on
    const glm::vec3 v = glm::normalize(glm::vec3(0, 1, 0.15f));      // grazing, both faces front facing
    EXPECT_NEAR(pelt::fin_fade(n0, n1, v, 0.3f), 1.0f - std::fabs(v.z) / 0.3f, 1e-6f);
    EXPECT_EQ(pelt::fin_fade(n0, n0, {0, 1, 0}, 0.3f), 1.0f);
}

TEST(fur_fins, sphere_fins_fade_in_only_at_the_silhouette) {
    const pelt::mesh skin = pelt_test::fur_sphere(32, 16);
    pelt::shell_options so;
    so.length = 0.1f;
    auto shells = pelt::build_shells(skin, so);
    ASSERT_TRUE(shells.has_value());
    auto fins = pelt::build_fins(skin, *shells);
    ASSERT_TRUE(fins.has_value());
    // Orthographic view along -z: fins at |z| small (the outline) are visible, fins facing the eye are not.
    std::size_t outline = 0, facing = 0;
    for (std::size_t f = 0; f < fins->fin_count(); ++f) {
        const glm::vec3 mid = 0.5f * (fins->fins.positions[4 * f] + fins->fins.positions[4 * f + 1]);
        const float fade = pelt::fin_fade(fins->normal0[4 * f], fins->normal1[4 * f], {0, 0, 1}, 0.3f);
        if (std::fabs(mid.z) < 0.05f && std::fabs(mid.y) < 0.8f) {
            EXPECT_GT(fade, 0.5f);
            ++outline;
        }
        if (mid.z > 0.9f) {
            EXPECT_EQ(fade, 0.0f);
            ++facing;
        }
        // Face normals agree with the outward vertex normals (consistent winding).
        EXPECT_GT(glm::dot(fins->normal0[4 * f], glm::normalize(mid)), 0.5f);
    }
    EXPECT_GT(outline, 0u);
    EXPECT_GT(facing, 0u);
}

TEST(fur_fins, bare_regions_grow_no_fins_and_bad_input_fails) {
    pelt::mesh skin = pelt_test::fur_grid(3);
    skin.regions.assign(skin.vertex_count(), 0);
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        if (skin.positions[v].x < 0.5f) skin.regions[v] = 2;
    const pelt::region_id bare[] = {2};
    pelt::vector<float> scale;
    ASSERT_TRUE(pelt::fur_length_scale_from_regions(scale, skin.regions.data(), skin.regions.size(), bare, 1).ok());
    pelt::shell_options so;
    so.length_scale = scale.data();
    auto shells = pelt::build_shells(skin, so);
    ASSERT_TRUE(shells.has_value());
    auto fins = pelt::build_fins(skin, *shells);
    ASSERT_TRUE(fins.has_value());
    EXPECT_GT(fins->fin_count(), 0u);
    for (std::size_t f = 0; f < fins->fin_count(); ++f) {
        const bool a_bare = skin.regions[fins->edges[2 * f]] == 2, b_bare = skin.regions[fins->edges[2 * f + 1]] == 2;
        EXPECT_FALSE(a_bare && b_bare);
    }
    pelt::mesh other = pelt_test::fur_grid(2);
    EXPECT_EQ(pelt::build_fins(other, *shells).error().code(), pelt::errc::invalid_argument);
    pelt::fin_options fo;
    fo.texture_length = -1.0f;
    EXPECT_EQ(pelt::build_fins(skin, *shells, fo).error().code(), pelt::errc::invalid_argument);
}

TEST(fur_fins, fin_texture_is_seeded_and_thins_toward_the_tip) {
    pelt::fin_texture_options o;
    auto a = pelt::make_fin_texture(o);
    auto b = pelt::make_fin_texture(o);
    o.seed = 2;
    auto c = pelt::make_fin_texture(o);
    ASSERT_TRUE(a.has_value() && b.has_value() && c.has_value());
    EXPECT_TRUE(a->pixels == b->pixels);
    EXPECT_FALSE(a->pixels == c->pixels);
    auto row_cover = [&](std::uint32_t y) {
        std::size_t n = 0;
        for (std::uint32_t x = 0; x < a->width; ++x) n += a->at(x, y)[3] == 255;
        return n;
    };
    EXPECT_GT(row_cover(2), row_cover(a->height / 2));
    EXPECT_GT(row_cover(a->height / 2), row_cover(a->height - 3));
    o.width = 1u << 20;
    EXPECT_EQ(pelt::make_fin_texture(o).error().code(), pelt::errc::out_of_memory);
}

#include "pelt/io/off_obj.hpp"

#include <fstream>

// A real mesh no one here wrote: normals are computed, fins grow on every
// edge, and the UV-space stages refuse it with a message that names the cause.
TEST(fur_real_data, bunny_without_normals_or_uvs) {
    const std::string path = std::string(PELT_TEST_DATA_DIR) + "/data/meshes/bunny00.off";
    if (!std::ifstream(path).good()) GTEST_SKIP() << "libcgal-demo data not unpacked: " << path;
    auto bunny = pelt::read_off(path.c_str());
    ASSERT_TRUE(bunny.has_value()) << bunny.error().message();
    bunny->normals.clear();
    bunny->uvs.clear();
    const pelt::aabb box = pelt::bounds(*bunny);
    pelt::shell_options so;
    so.layers = 8;
    so.length = 0.02f * glm::length(box.extent());
    auto shells = pelt::build_shells(*bunny, so);
    ASSERT_TRUE(shells.has_value()) << shells.error().message();
    std::vector<glm::vec3> normals(bunny->vertex_count());
    ASSERT_TRUE(pelt::compute_vertex_normals(*pelt::vec3_out_view::make(normals.data(), normals.size()),
                                             pelt::view_of(*bunny)).ok());
    std::size_t checked = 0;
    for (std::size_t v = 0; v < bunny->vertex_count(); ++v) {
        if (glm::length(normals[v]) < 0.5f) continue;
        ASSERT_LT(glm::length(shells->offsets[v] - so.length * normals[v]), 1e-4f * so.length + 1e-7f) << v;
        ++checked;
    }
    EXPECT_GT(checked, bunny->vertex_count() / 2);
    auto fins = pelt::build_fins(*bunny, *shells);
    ASSERT_TRUE(fins.has_value()) << fins.error().message();
    EXPECT_GT(fins->fin_count(), bunny->triangle_count());  // E ~ 1.5 F on a closed-ish surface
    pelt::fur_mask_options mo;
    mo.width = mo.height = 64;
    auto mask = pelt::rasterize_fur_mask(*bunny, mo);
    ASSERT_FALSE(mask.has_value());
    EXPECT_EQ(mask.error().code(), pelt::errc::invalid_mesh);
    EXPECT_NE(std::string(mask.error().message()).find("no UVs"), std::string::npos);
}

TEST(fur_fins, edges_along_the_skip_plane_grow_no_fins) {
    const pelt::mesh skin = pelt_test::fur_grid(4);  // vertices on x = 0, 0.25, ..., 1
    pelt::shell_options so;
    so.length = 0.2f;
    auto shells = pelt::build_shells(skin, so);
    ASSERT_TRUE(shells.has_value());
    auto all = pelt::build_fins(skin, *shells);
    ASSERT_TRUE(all.has_value());
    // x = 0.5 (normal not unit). The column's 4 edges; with a band of one
    // mean edge length (0.28) also the columns at x = 0.25 and 0.75, edges at
    // most 30 degrees off the plane: the 12 vertical edges there.
    struct config {
        float band, sine;
        std::size_t dropped;
    };
    for (const config& k : {config{0.05f, 1.0f, 4}, config{1.0f, 0.5f, 12}}) {
        pelt::fin_options fo;
        fo.skip_plane = glm::vec4(2.0f, 0.0f, 0.0f, -1.0f);
        fo.plane_band = k.band;
        fo.plane_max_sine = k.sine;
        auto cut = pelt::build_fins(skin, *shells, fo);
        ASSERT_TRUE(cut.has_value()) << cut.error().message();
        EXPECT_EQ(cut->fin_count(), all->fin_count() - k.dropped) << k.band;
        for (std::size_t f = 0; f < cut->fin_count(); ++f) {
            const glm::vec3 a = skin.positions[cut->edges[2 * f]], b = skin.positions[cut->edges[2 * f + 1]];
            const bool vertical = std::fabs(a.x - b.x) < 1e-6f;
            const bool in_band = std::fabs(a.x - 0.5f) <= (k.band > 0.5f ? 0.26f : 1e-6f);
            EXPECT_FALSE(vertical && in_band) << f;
        }
    }
    pelt::fin_options fo;
    fo.skip_plane = glm::vec4(1.0f, 0.0f, 0.0f, std::numeric_limits<float>::quiet_NaN());
    EXPECT_FALSE(pelt::build_fins(skin, *shells, fo).has_value());
    fo.skip_plane.w = 0.0f;
    fo.plane_max_sine = 1.5f;
    EXPECT_FALSE(pelt::build_fins(skin, *shells, fo).has_value());
}

TEST(fur_fins, extended_fins_reach_past_their_vertices_along_the_edge) {
    const pelt::mesh skin = pelt_test::fur_grid(3);
    pelt::shell_options so;
    so.length = 0.3f;
    so.comb_direction = {1, 0, 0};
    so.comb_strength = 0.5f;
    so.gravity_strength = 0.2f;
    auto shells = pelt::build_shells(skin, so);
    ASSERT_TRUE(shells.has_value());
    pelt::fin_options fo;
    fo.extend = 0.3f;
    auto fins = pelt::build_fins(skin, *shells, fo);
    ASSERT_TRUE(fins.has_value()) << fins.error().message();
    auto again = pelt::build_fins(skin, *shells, fo);
    ASSERT_TRUE(again.has_value());
    EXPECT_TRUE(fins->fins.positions == again->fins.positions);  // seeded
    float longest = 0.0f;
    for (std::size_t f = 0; f < fins->fin_count(); ++f) {
        const std::uint32_t a = fins->edges[2 * f], b = fins->edges[2 * f + 1];
        const glm::vec3 pa = skin.positions[a], e = skin.positions[b] - pa;
        const glm::vec3 ta = shells->position(pa, a, 1.0f) - pa, tb = shells->position(skin.positions[b], b, 1.0f) - skin.positions[b];
        const glm::vec3* p = fins->fins.positions.data() + 4 * f;
        // Roots on the edge's line at s0 in [-0.3, 0] and s1 in [1, 1.3]; tips extrapolated alike.
        const float s0 = glm::dot(p[0] - pa, e) / glm::dot(e, e), s1 = glm::dot(p[1] - pa, e) / glm::dot(e, e);
        EXPECT_LT(glm::length(p[0] - (pa + s0 * e)), 1e-5f);
        EXPECT_LT(glm::length(p[1] - (pa + s1 * e)), 1e-5f);
        EXPECT_GE(s0, -0.3f - 1e-5f);
        EXPECT_LE(s0, 1e-5f);
        EXPECT_GE(s1, 1.0f - 1e-5f);
        EXPECT_LE(s1, 1.3f + 1e-5f);
        EXPECT_LT(glm::length(p[3] - (p[0] + ta + s0 * (tb - ta))), 1e-5f);
        EXPECT_LT(glm::length(p[2] - (p[1] + ta + s1 * (tb - ta))), 1e-5f);
        longest = std::max(longest, s1 - s0);
    }
    EXPECT_GT(longest, 1.3f);  // they do reach past
    fo.extend = 1.5f;
    EXPECT_FALSE(pelt::build_fins(skin, *shells, fo).has_value());
}
