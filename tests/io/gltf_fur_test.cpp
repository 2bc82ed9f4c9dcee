#include "pelt/io/gltf_fur.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "fur/fur_test_meshes.hpp"

namespace {

struct fixture {
    pelt::mesh skin = pelt_test::fur_sphere(24, 12);
    pelt::shell_set shells;
    pelt::fur_textures tex;
    pelt::fin_set fins;
    pelt::image_rgba8 fin_tex;

    explicit fixture(std::size_t layers, bool baked) {
        pelt::shell_options so;
        so.layers = layers;
        so.length = 0.1f;
        shells = *pelt::build_shells(skin, so);
        pelt::fur_texture_options to;
        to.strands.width = 128;
        to.strands.height = 64;
        to.layer_textures = baked;
        tex = *pelt::make_fur_textures(skin, shells.layers, to);
        fins = *pelt::build_fins(skin, shells);
        pelt::fin_texture_options fo;
        fo.width = 64;
        fo.height = 32;
        fin_tex = *pelt::make_fin_texture(fo);
    }
};

std::string temp_path(const char* name) {
    return std::string(::testing::TempDir()) + name;
}

}  // namespace

TEST(fur_gltf, shared_strand_map_uses_mask_cutoffs_per_shell) {
    fixture f(6, false);
    pelt::scene s;
    auto r = pelt::add_fur_to_scene(s, f.skin, f.shells, f.tex, &f.fins, &f.fin_tex);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_EQ(r->mesh_count, 7u);
    EXPECT_EQ(r->texture_count, 2u);  // strand map + fin texture
    ASSERT_EQ(s.meshes.size(), 7u);
    for (std::size_t i = 0; i < 6; ++i) {
        char name[32];
        std::snprintf(name, sizeof(name), "fur.shell.%02zu", i);
        const pelt::scene_mesh& m = s.meshes[i];
        EXPECT_EQ(m.name, name);
        EXPECT_FALSE(m.hidden);
        EXPECT_TRUE(std::equal(m.mesh.indices.begin(), m.mesh.indices.end(), f.skin.indices.begin(), f.skin.indices.end()));
        EXPECT_NEAR(glm::length(m.mesh.positions[5]), 1.0f + 0.1f * float(i + 1) / 6.0f, 1e-5f);
        const pelt::material& mat = s.materials[std::size_t(m.material)];
        EXPECT_EQ(mat.alpha_mode, pelt::material::alpha::mask);
        EXPECT_FLOAT_EQ(mat.alpha_cutoff, f.shells.layers[i].threshold);
        EXPECT_FLOAT_EQ(mat.base_color.x, f.shells.layers[i].shadow);
        EXPECT_TRUE(mat.double_sided);
        EXPECT_EQ(mat.base_color_texture, 0);
        EXPECT_NE(m.extras_json.find("\"threshold\""), std::string::npos);
    }
    EXPECT_EQ(s.meshes[6].name, "fur.fins");
    EXPECT_TRUE(s.meshes[6].hidden);

    for (bool draco : {false, true}) {
        const std::string path = temp_path(draco ? "fur_draco.glb" : "fur_raw.glb");
        pelt::write_options wo;
        wo.draco = draco;
        auto w = pelt::write_gltf(path.c_str(), s, wo);
        ASSERT_TRUE(w.has_value()) << w.error().message();
        auto back = pelt::read_gltf(path.c_str());
        ASSERT_TRUE(back.has_value()) << back.error().message();
        ASSERT_EQ(back->meshes.size(), 7u);
        std::size_t shells_seen = 0;
        for (const pelt::scene_mesh& m : back->meshes) {
            if (m.name.rfind("fur.shell.", 0) != 0) continue;
            const std::size_t i = std::size_t(std::stoul(m.name.substr(10)));
            ASSERT_LT(i, 6u);
            ++shells_seen;
            EXPECT_EQ(m.mesh.triangle_count(), f.skin.triangle_count());
            ASSERT_GE(m.material, 0);
            const pelt::material& mat = back->materials[std::size_t(m.material)];
            EXPECT_EQ(mat.alpha_mode, pelt::material::alpha::mask);
            EXPECT_NEAR(mat.alpha_cutoff, f.shells.layers[i].threshold, 1e-4f);
            EXPECT_TRUE(mat.double_sided);
        }
        EXPECT_EQ(shells_seen, 6u);
        std::remove(path.c_str());
    }
}

TEST(fur_gltf, baked_layers_and_lod_subsets) {
    fixture f(8, true);
    pelt::scene s;
    pelt::fur_gltf_options o;
    o.textures = pelt::fur_gltf_options::texture_mode::baked_layers;
    auto r = pelt::add_fur_to_scene(s, f.skin, f.shells, f.tex, nullptr, nullptr, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_EQ(r->mesh_count, 8u);
    EXPECT_EQ(r->texture_count, 8u);
    for (std::size_t i = 0; i < 8; ++i) {
        const pelt::material& mat = s.materials[std::size_t(s.meshes[i].material)];
        EXPECT_EQ(mat.alpha_mode, pelt::material::alpha::blend);
        EXPECT_EQ(mat.base_color_texture, int(i));
    }

    auto lod = pelt::select_lod_layers(f.shells.layers, 3);
    ASSERT_TRUE(lod.has_value());
    pelt::scene s2;
    pelt::fur_gltf_options lo;
    lo.layers = lod->params.data();
    lo.layer_ids = lod->layers.data();
    lo.layer_count = lod->params.size();
    auto r2 = pelt::add_fur_to_scene(s2, f.skin, f.shells, f.tex, nullptr, nullptr, lo);
    ASSERT_TRUE(r2.has_value()) << r2.error().message();
    EXPECT_EQ(s2.meshes.size(), 3u);
    EXPECT_FLOAT_EQ(s2.materials[2].alpha_cutoff, lod->params[2].threshold);

    // Bad input: baked export without matching layer textures, skin without UVs.
    fixture g(4, false);
    pelt::scene s3;
    EXPECT_EQ(pelt::add_fur_to_scene(s3, g.skin, g.shells, g.tex, nullptr, nullptr, o).error().code(),
              pelt::errc::invalid_argument);
    pelt::mesh no_uv = g.skin;
    no_uv.uvs.clear();
    EXPECT_EQ(pelt::add_fur_to_scene(s3, no_uv, g.shells, g.tex).error().code(), pelt::errc::invalid_mesh);
    EXPECT_EQ(pelt::add_fur_to_scene(s3, g.skin, g.shells, g.tex, &g.fins, nullptr).error().code(),
              pelt::errc::invalid_argument);
}
