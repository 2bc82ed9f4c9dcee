// pelt-creature's preview renderer on scenes whose pictures are known: framing,
// depth order, alpha MASK and BLEND, back faces, bad input, and the preview
// files of a written .glb (none left behind on failure).
#include "raster_preview.hpp"

#include <gtest/gtest.h>

#include <pelt/pelt.hpp>

#include <cstdio>
#include <string>
#include <unistd.h>

namespace {

// A square of side 2 * half in the plane z = depth, facing +z (the front view's camera).
pelt::scene_mesh square(float half, float depth, int material, bool facing_camera = true) {
    pelt::scene_mesh sm;
    sm.name = "square";
    sm.material = material;
    sm.mesh.positions = {{-half, -half, depth}, {half, -half, depth}, {half, half, depth}, {-half, half, depth}};
    sm.mesh.normals.assign(4, glm::vec3(0.0f, 0.0f, facing_camera ? 1.0f : -1.0f));
    sm.mesh.uvs = {{0.0f, 1.0f}, {1.0f, 1.0f}, {1.0f, 0.0f}, {0.0f, 0.0f}};
    if (facing_camera)
        sm.mesh.indices = {0, 1, 2, 0, 2, 3};
    else
        sm.mesh.indices = {0, 2, 1, 0, 3, 2};
    return sm;
}

pelt::material flat(glm::vec4 color) {
    pelt::material m;
    m.base_color = color;
    return m;
}

struct picture {
    pelt::image_rgba8 img;
    creature::raster_view_stats stats;
};

picture draw(const pelt::scene& s, const char* view = "front") {
    picture p;
    std::string error;
    creature::raster_preview_options o;
    o.width = 160;
    o.height = 120;
    EXPECT_TRUE(creature::render_scene_view(s, view, o, pelt::default_context(), p.img, p.stats, error)) << error;
    return p;
}

const std::uint8_t* at(const picture& p, float fx, float fy) {
    return p.img.at(std::uint32_t(fx * float(p.img.width)), std::uint32_t(fy * float(p.img.height)));
}

bool reddish(const std::uint8_t* c) { return c[0] > 2 * c[1] + 10 && c[0] > 2 * c[2] + 10; }
bool greenish(const std::uint8_t* c) { return c[1] > 2 * c[0] + 10 && c[1] > 2 * c[2] + 10; }

TEST(raster_preview, frames_a_square_to_the_fill_rule) {
    pelt::scene s;
    s.materials.push_back(flat({0.8f, 0.1f, 0.1f, 1.0f}));
    s.meshes.push_back(square(0.5f, 0.0f, 0));
    const picture p = draw(s);
    // The square's height fills 92% of the frame (a 4:3 frame): 0.92^2 * 3/4 of the pixels.
    EXPECT_NEAR(p.stats.coverage, 0.92 * 0.92 * 0.75, 0.03);
    EXPECT_EQ(p.stats.border, 0u);
    EXPECT_TRUE(reddish(at(p, 0.5f, 0.5f)));
    // Outside the square: the background.
    const std::uint8_t* corner = at(p, 0.02f, 0.02f);
    EXPECT_EQ(corner[0], 0x20);
    EXPECT_EQ(corner[1], 0x24);
    EXPECT_EQ(corner[2], 0x2a);
}

TEST(raster_preview, the_nearer_surface_wins_in_any_draw_order) {
    for (int order = 0; order < 2; ++order) {
        pelt::scene s;
        s.materials.push_back(flat({0.8f, 0.1f, 0.1f, 1.0f}));
        s.materials.push_back(flat({0.1f, 0.8f, 0.1f, 1.0f}));
        pelt::scene_mesh far_red = square(0.5f, 0.0f, 0), near_green = square(0.2f, 0.1f, 1);
        if (order == 0) {
            s.meshes.push_back(std::move(far_red));
            s.meshes.push_back(std::move(near_green));
        } else {
            s.meshes.push_back(std::move(near_green));
            s.meshes.push_back(std::move(far_red));
        }
        const picture p = draw(s);
        EXPECT_TRUE(greenish(at(p, 0.5f, 0.5f))) << "order " << order;
        EXPECT_TRUE(reddish(at(p, 0.5f, 0.15f))) << "order " << order;
    }
}

TEST(raster_preview, alpha_mask_cuts_by_the_texture_and_blend_mixes) {
    pelt::scene s;
    s.materials.push_back(flat({0.8f, 0.1f, 0.1f, 1.0f}));
    pelt::material mask = flat({0.1f, 0.8f, 0.1f, 1.0f});
    mask.alpha_mode = pelt::material::alpha::mask;
    mask.alpha_cutoff = 0.5f;
    mask.base_color_texture = 0;
    s.materials.push_back(mask);
    // 8 x 8 texture: white, alpha 0 on the left half and 1 on the right half.
    pelt::image_rgba8 tex;
    tex.width = tex.height = 8;
    tex.pixels.assign(8 * 8 * 4, 255);
    for (std::uint32_t y = 0; y < 8; ++y)
        for (std::uint32_t x = 0; x < 4; ++x) tex.at(x, y)[3] = 0;
    s.textures.push_back(std::move(tex));
    s.meshes.push_back(square(0.5f, 0.0f, 0));
    s.meshes.push_back(square(0.5f, 0.1f, 1));
    const picture p = draw(s);
    EXPECT_TRUE(reddish(at(p, 0.35f, 0.5f)));   // cut away: the red square behind shows
    EXPECT_TRUE(greenish(at(p, 0.65f, 0.5f)));  // kept

    // The same near square blended at alpha 0.5 over the red: between the two.
    pelt::scene b;
    b.materials.push_back(flat({0.8f, 0.1f, 0.1f, 1.0f}));
    pelt::material half = flat({0.1f, 0.8f, 0.1f, 0.5f});
    half.alpha_mode = pelt::material::alpha::blend;
    b.materials.push_back(half);
    b.meshes.push_back(square(0.5f, 0.0f, 0));
    b.meshes.push_back(square(0.5f, 0.1f, 1));
    const picture q = draw(b);
    const std::uint8_t* c = at(q, 0.5f, 0.5f);
    EXPECT_GT(c[0], 40);
    EXPECT_GT(c[1], 40);
    const picture red_only = [] {
        pelt::scene r;
        r.materials.push_back(flat({0.8f, 0.1f, 0.1f, 1.0f}));
        r.meshes.push_back(square(0.5f, 0.0f, 0));
        return draw(r);
    }();
    EXPECT_LT(c[0], at(red_only, 0.5f, 0.5f)[0]);
}

TEST(raster_preview, back_faces_show_only_when_double_sided) {
    pelt::scene s;
    s.materials.push_back(flat({0.8f, 0.1f, 0.1f, 1.0f}));
    s.meshes.push_back(square(0.5f, 0.0f, 0, false));
    EXPECT_LT(draw(s).stats.coverage, 0.001);
    s.materials[0].double_sided = true;
    const picture p = draw(s);
    EXPECT_GT(p.stats.coverage, 0.5);
    EXPECT_TRUE(reddish(at(p, 0.5f, 0.5f)));
}

TEST(raster_preview, bad_input_is_an_error_not_a_picture) {
    pelt::image_rgba8 img;
    creature::raster_view_stats st;
    std::string error;
    pelt::scene empty;
    EXPECT_FALSE(creature::render_scene_view(empty, "front", {}, pelt::default_context(), img, st, error));
    EXPECT_NE(error.find("no visible mesh"), std::string::npos) << error;
    pelt::scene s;
    s.meshes.push_back(square(0.5f, 0.0f, -1));
    error.clear();
    EXPECT_FALSE(creature::render_scene_view(s, "sideways", {}, pelt::default_context(), img, st, error));
    EXPECT_NE(error.find("unknown view"), std::string::npos) << error;
    creature::raster_preview_options huge;
    huge.width = 100000;
    error.clear();
    EXPECT_FALSE(creature::render_scene_view(s, "front", huge, pelt::default_context(), img, st, error));
    EXPECT_FALSE(error.empty());
}

TEST(raster_preview, previews_of_a_written_file_and_none_left_on_failure) {
    char dir[] = "/tmp/pelt-raster-XXXXXX";
    ASSERT_NE(::mkdtemp(dir), nullptr);
    const std::string glb = std::string(dir) + "/sq.glb", prefix = std::string(dir) + "/sq";
    pelt::scene s;
    s.materials.push_back(flat({0.8f, 0.1f, 0.1f, 1.0f}));
    s.meshes.push_back(square(0.5f, 0.0f, 0));
    auto w = pelt::write_gltf(glb.c_str(), s);
    ASSERT_TRUE(w) << w.error().message();
    creature::preview_outcome ok = creature::render_previews_native(glb, prefix, 2, pelt::default_context());
    EXPECT_EQ(ok.kind, creature::preview_outcome::ok) << ok.message;
    for (const char* v : {".front.png", ".three-quarter.png"}) {
        EXPECT_EQ(::access((prefix + v).c_str(), F_OK), 0) << v;
        std::remove((prefix + v).c_str());
    }
    // The writer said 3 triangles, the file has 2: a failure, and no PNG.
    creature::preview_outcome bad = creature::render_previews_native(glb, prefix, 3, pelt::default_context());
    EXPECT_EQ(bad.kind, creature::preview_outcome::failed);
    EXPECT_NE(bad.message.find("decodes to 2 triangles"), std::string::npos) << bad.message;
    for (const char* v : {".front.png", ".three-quarter.png"}) EXPECT_NE(::access((prefix + v).c_str(), F_OK), 0) << v;
    std::remove(glb.c_str());
    ::rmdir(dir);
}

}  // namespace
