#include "pelt/fur/shells.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "fur/fur_test_meshes.hpp"

namespace {

float dist(const glm::vec3& a, const glm::vec3& b) { return glm::length(a - b); }

std::vector<glm::vec3> layer_positions(const pelt::mesh& skin, const pelt::shell_set& s, std::size_t layer) {
    std::vector<glm::vec3> out(skin.vertex_count());
    auto view = pelt::vec3_out_view::make(out.data(), out.size());
    EXPECT_TRUE(view.has_value());
    EXPECT_TRUE(pelt::write_shell_positions(*view, pelt::view_of(skin), s, layer).ok());
    return out;
}

}  // namespace

TEST(fur_shells, layer_i_sits_at_length_i_over_n_along_the_normal) {
    const pelt::mesh skin = pelt_test::fur_sphere(24, 12, 2.0f);
    pelt::shell_options o;
    o.layers = 8;
    o.length = 0.25f;
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value()) << s.error().message();
    ASSERT_EQ(s->layer_count(), 8u);
    for (std::size_t i = 1; i <= 8; ++i) {
        const auto pos = layer_positions(skin, *s, i - 1);
        EXPECT_FLOAT_EQ(s->layers[i - 1].height, float(i) / 8.0f);
        EXPECT_FLOAT_EQ(s->layers[i - 1].threshold, (float(i) - 0.5f) / 8.0f);
        for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
            const glm::vec3 expect = skin.positions[v] + skin.normals[v] * (0.25f * float(i) / 8.0f);
            ASSERT_LT(dist(pos[v], expect), 1e-5f) << "layer " << i << " vertex " << v;
        }
    }
    // Heights strictly increase, shadow factors never decrease and end at 1.
    for (std::size_t i = 1; i < 8; ++i) {
        EXPECT_LT(s->layers[i - 1].height, s->layers[i].height);
        EXPECT_LE(s->layers[i - 1].shadow, s->layers[i].shadow);
    }
    EXPECT_FLOAT_EQ(s->layers.back().shadow, 1.0f);
}

TEST(fur_shells, all_layers_in_one_buffer_match_single_layers) {
    const pelt::mesh skin = pelt_test::fur_grid(3);
    pelt::shell_options o;
    o.layers = 5;
    o.length = 1.0f;
    o.comb_direction = {1, 0, 0};
    o.comb_strength = 0.5f;
    o.gravity_strength = 0.3f;
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value());
    std::vector<glm::vec3> all(5 * skin.vertex_count());
    ASSERT_TRUE(pelt::write_all_shell_positions(*pelt::vec3_out_view::make(all.data(), all.size()),
                                                pelt::view_of(skin), *s).ok());
    for (std::size_t i = 0; i < 5; ++i) {
        const auto one = layer_positions(skin, *s, i);
        for (std::size_t v = 0; v < one.size(); ++v) EXPECT_EQ(all[i * one.size() + v], one[v]);
    }
    std::vector<glm::vec3> small(3);
    EXPECT_EQ(pelt::write_all_shell_positions(*pelt::vec3_out_view::make(small.data(), small.size()),
                                              pelt::view_of(skin), *s).code(),
              pelt::errc::invalid_argument);
}

TEST(fur_shells, global_comb_tilts_by_the_documented_formula) {
    const pelt::mesh skin = pelt_test::fur_grid(2);  // normal +z
    pelt::shell_options o;
    o.layers = 4;
    o.length = 2.0f;
    o.comb_direction = {3, 0, 5};  // tangent part (3, 0, 0)
    o.comb_strength = 1.0f / 3.0f; // n + s t = (1, 0, 1): 45 degrees toward +x
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value());
    const glm::vec3 d = glm::normalize(glm::vec3(1, 0, 1));
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) EXPECT_LT(dist(s->offsets[v], 2.0f * d), 1e-6f);
    const auto pos = layer_positions(skin, *s, 1);  // h = 1/2
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        EXPECT_LT(dist(pos[v], skin.positions[v] + 1.0f * d), 1e-6f);
    // Straight strands: every layer stays on the line x + t d.
    const auto top = layer_positions(skin, *s, 3);
    EXPECT_NEAR(glm::length(top[0] - skin.positions[0]), 2.0f, 1e-5f);
}

TEST(fur_shells, direction_field_replaces_the_global_comb) {
    pelt::mesh skin = pelt_test::fur_grid(2);
    std::vector<glm::vec3> field(skin.vertex_count());
    for (std::size_t v = 0; v < field.size(); ++v) field[v] = v % 2 ? glm::vec3(0, 1, 0) : glm::vec3(-1, 0, -7);
    pelt::shell_options o;
    o.layers = 2;
    o.length = 1.0f;
    o.comb_direction = {1, 0, 0};
    o.comb_strength = 1.0f;
    o.direction_field = *pelt::vec3_view::make(field.data(), field.size());
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value());
    for (std::size_t v = 0; v < field.size(); ++v) {
        const glm::vec3 expect = v % 2 ? glm::normalize(glm::vec3(0, 1, 1)) : glm::normalize(glm::vec3(-1, 0, 1));
        EXPECT_LT(dist(s->offsets[v], expect), 1e-6f) << v;
    }
    std::vector<glm::vec3> short_field(2);
    o.direction_field = *pelt::vec3_view::make(short_field.data(), short_field.size());
    EXPECT_EQ(pelt::build_shells(skin, o).error().code(), pelt::errc::invalid_argument);
}

TEST(fur_shells, gravity_droops_with_h_squared_and_never_into_the_skin) {
    const pelt::mesh skin = pelt_test::fur_sphere(16, 8);
    pelt::shell_options o;
    o.layers = 10;
    o.length = 0.5f;
    o.gravity = {0, -2, 0};  // only its direction counts
    o.gravity_strength = 0.4f;
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value());
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const glm::vec3 n = skin.normals[v];
        glm::vec3 g(0, -1, 0);
        const float ng = glm::dot(n, g);
        if (ng < 0) g -= n * ng;  // the part into the skin is removed
        const glm::vec3 droop = 0.5f * 0.4f * g;
        EXPECT_LT(dist(s->droops[v], droop), 1e-6f);
        EXPECT_GE(glm::dot(s->droops[v], n), -1e-6f) << "gravity pulls vertex " << v << " into the skin";
        for (float h : {0.1f, 0.5f, 1.0f}) {
            const glm::vec3 p = s->position(skin.positions[v], v, h);
            EXPECT_LT(dist(p, skin.positions[v] + h * 0.5f * n + h * h * droop), 1e-5f);
        }
    }
    // On the equator (normal orthogonal to g) the tip falls by w L.
    const std::size_t equator = 4 * 17 + 3;
    ASSERT_NEAR(skin.normals[equator].y, 0.0f, 1e-5f);
    const auto tip = layer_positions(skin, *s, 9);
    EXPECT_NEAR(tip[equator].y - skin.positions[equator].y, -0.2f, 1e-5f);
}

TEST(fur_shells, normals_are_computed_when_missing) {
    pelt::mesh skin = pelt_test::fur_grid(2);
    skin.normals.clear();
    pelt::shell_options o;
    o.length = 1.0f;
    o.layers = 3;
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value()) << s.error().message();
    for (const glm::vec3& off : s->offsets) EXPECT_LT(dist(off, glm::vec3(0, 0, 1)), 1e-6f);
}

TEST(fur_shells, length_scale_and_bad_input) {
    pelt::mesh skin = pelt_test::fur_grid(1);
    pelt::shell_options o;
    o.length = 1.0f;
    std::vector<float> scale = {0.0f, 0.5f, 1.0f, 2.0f};
    o.length_scale = scale.data();
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value());
    for (std::size_t v = 0; v < 4; ++v) EXPECT_FLOAT_EQ(s->offsets[v].z, scale[v]);

    auto code = [&](pelt::shell_options bad) { return pelt::build_shells(skin, bad).error().code(); };
    pelt::shell_options b;
    b.layers = 0;
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    EXPECT_NE(std::string(pelt::build_shells(skin, b).error().message()).find("layers"), std::string::npos);
    b = {};
    b.layers = pelt::max_fur_layers + 1;
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    b = {};
    b.length = -1.0f;
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    EXPECT_NE(std::string(pelt::build_shells(skin, b).error().message()).find("length"), std::string::npos);
    b.length = 0.0f;
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    b.length = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    b = {};
    b.comb_strength = -1.0f;
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    b = {};
    b.gravity.x = std::numeric_limits<float>::infinity();
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    b = {};
    b.root_shadow = 2.0f;
    EXPECT_EQ(code(b), pelt::errc::invalid_argument);
    scale[1] = -1.0f;
    EXPECT_EQ(code(o), pelt::errc::invalid_argument);

    pelt::mesh nan = pelt_test::fur_grid(1);
    nan.normals[2].x = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(pelt::build_shells(nan, pelt::shell_options{}).error().code(), pelt::errc::invalid_mesh);
    pelt::mesh empty;
    EXPECT_EQ(pelt::build_shells(empty, pelt::shell_options{}).error().code(), pelt::errc::invalid_mesh);

    auto good = pelt::build_shells(skin, pelt::shell_options{});
    ASSERT_TRUE(good.has_value());
    std::vector<glm::vec3> out(4);
    auto view = *pelt::vec3_out_view::make(out.data(), out.size());
    EXPECT_EQ(pelt::write_shell_positions(view, pelt::view_of(skin), *good, 99).code(), pelt::errc::invalid_argument);
    EXPECT_EQ(pelt::write_shell_positions_at(view, pelt::view_of(skin), *good, 1.5f).code(),
              pelt::errc::invalid_argument);
    pelt::mesh other = pelt_test::fur_grid(2);
    EXPECT_EQ(pelt::write_shell_positions(view, pelt::view_of(other), *good, 0).code(), pelt::errc::invalid_argument);
}

TEST(fur_shells, shell_mesh_shares_topology) {
    const pelt::mesh skin = pelt_test::fur_sphere(8, 4);
    pelt::shell_options o;
    o.layers = 4;
    o.length = 0.1f;
    auto s = pelt::build_shells(skin, o);
    ASSERT_TRUE(s.has_value());
    pelt::mesh shell;
    ASSERT_TRUE(pelt::make_shell_mesh(shell, pelt::view_of(skin), *s, 3).ok());
    EXPECT_TRUE(std::equal(shell.indices.begin(), shell.indices.end(), skin.indices.begin(), skin.indices.end()));
    EXPECT_EQ(shell.uvs.size(), skin.uvs.size());
    EXPECT_EQ(shell.normals.size(), skin.normals.size());
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        EXPECT_NEAR(glm::length(shell.positions[v]), 1.1f, 1e-5f);
}

TEST(fur_shells, lod_subsets_keep_the_outer_shell_and_widen_thresholds) {
    pelt::shell_options o;
    o.layers = 16;
    pelt::vector<pelt::fur_layer> layers;
    ASSERT_TRUE(pelt::make_fur_layers(layers, o).ok());
    auto full = pelt::select_lod_layers(layers, 16);
    ASSERT_TRUE(full.has_value());
    for (std::size_t i = 0; i < 16; ++i) {
        EXPECT_EQ(full->layers[i], i);
        EXPECT_FLOAT_EQ(full->params[i].threshold, layers[i].threshold);
    }
    for (std::size_t m : {1u, 3u, 4u, 5u, 8u, 15u}) {
        auto lod = pelt::select_lod_layers(layers, m);
        ASSERT_TRUE(lod.has_value());
        ASSERT_EQ(lod->layers.size(), m);
        EXPECT_EQ(lod->layers.back(), 15u) << "the outermost shell keeps the silhouette";
        std::size_t prev = 0;
        for (std::size_t k = 0; k < m; ++k) {
            const pelt::fur_layer& src = layers[lod->layers[k]];
            if (k > 0) {
                EXPECT_GT(lod->layers[k], lod->layers[k - 1]);
            }
            EXPECT_FLOAT_EQ(lod->params[k].height, src.height);
            EXPECT_FLOAT_EQ(lod->params[k].shadow, src.shadow);
            EXPECT_FLOAT_EQ(lod->params[k].threshold, (float(prev) + 0.5f) / 16.0f);
            EXPECT_LE(lod->params[k].threshold, src.threshold + 1e-6f);
            prev = lod->layers[k] + 1;
        }
    }
    auto four = pelt::select_lod_layers(layers, 4);
    EXPECT_FLOAT_EQ(four->params[0].threshold, layers[0].threshold) << "base coverage is kept";
    EXPECT_EQ(four->layers[0], 3u);
    EXPECT_EQ(four->layers[1], 7u);
    EXPECT_EQ(pelt::select_lod_layers(layers, 0).error().code(), pelt::errc::invalid_argument);
    EXPECT_EQ(pelt::select_lod_layers(layers, 17).error().code(), pelt::errc::invalid_argument);
    EXPECT_EQ(pelt::lod_layer_count(16, 1.0f, 2.0f), 16u);
    EXPECT_EQ(pelt::lod_layer_count(16, 4.0f, 2.0f), 8u);
    EXPECT_EQ(pelt::lod_layer_count(16, 100.0f, 2.0f), 4u);
    EXPECT_EQ(pelt::lod_layer_count(16, std::numeric_limits<float>::quiet_NaN(), 2.0f), 16u);
}
