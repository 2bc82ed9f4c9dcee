#include "pelt/skin/eyes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

// A rim: a circle of n points around `axis` at polar angle `cone` from it, on a sphere of radius r around c.
std::vector<glm::vec3> rim_circle(const glm::vec3& c, float r, const glm::vec3& axis, float cone, int n) {
    const glm::vec3 a = glm::normalize(axis);
    const glm::vec3 t = glm::normalize(glm::cross(std::fabs(a.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0), a));
    const glm::vec3 b = glm::cross(a, t);
    std::vector<glm::vec3> out;
    for (int i = 0; i < n; ++i) {
        const float ph = 6.2831853f * float(i) / float(n);
        out.push_back(c + r * (std::cos(cone) * a + std::sin(cone) * (std::cos(ph) * t + std::sin(ph) * b)));
    }
    return out;
}

TEST(eyes, ball_meets_the_rim_and_looks_out_of_it) {
    const pelt::sphere eye{{0.03f, 0.03f, 0.03f}, 0.013f};
    const glm::vec3 out_dir = glm::normalize(glm::vec3(1.0f, 0.0f, 1.0f));
    const auto rim = rim_circle(eye.center, 0.016f, out_dir, 0.8f, 40);
    pelt::eye_options o;
    o.gaze_forward = 0.0f;
    auto e = pelt::make_eye(eye, rim.data(), rim.size(), o);
    ASSERT_TRUE(e.has_value()) << e.error().message();
    EXPECT_NEAR(e->ball.radius, 0.016f, 1e-5f);
    EXPECT_GT(glm::dot(e->gaze, out_dir), 0.999f);
    // Every vertex on the sphere; normals outward; the iris (uv near the centre) faces the gaze.
    ASSERT_EQ(e->ball_mesh.uvs.size(), e->ball_mesh.positions.size());
    for (std::size_t v = 0; v < e->ball_mesh.positions.size(); ++v) {
        const glm::vec3 d = e->ball_mesh.positions[v] - eye.center;
        EXPECT_NEAR(glm::length(d), 0.016f, 1e-5f);
        EXPECT_GT(glm::dot(e->ball_mesh.normals[v], d), 0.0f);
        const float theta = std::acos(std::min(1.0f, glm::dot(glm::normalize(d), e->gaze)));
        const glm::vec2 uv = e->ball_mesh.uvs[v];
        if (theta < 2.5f) {
            EXPECT_NEAR(glm::length(uv - glm::vec2(0.5f)), 0.5f * theta / 3.14159265f, 2e-3f) << v;
        }
    }
    // Growth is capped.
    const auto far_rim = rim_circle(eye.center, 0.05f, out_dir, 0.8f, 40);
    auto big = pelt::make_eye(eye, far_rim.data(), far_rim.size(), o);
    ASSERT_TRUE(big.has_value());
    EXPECT_NEAR(big->ball.radius, 0.013f * o.max_growth, 1e-5f);
    // Without a rim: anatomy radius, forward gaze.
    auto bare = pelt::make_eye(eye, nullptr, 0, o);
    ASSERT_TRUE(bare.has_value());
    EXPECT_EQ(bare->ball.radius, eye.radius);
    EXPECT_GT(bare->gaze.z, 0.999f);
}

TEST(eyes, texture_has_pupil_iris_and_sclera) {
    pelt::eye_options o;
    o.texture_size = 128;
    auto t = pelt::make_eye_texture(o);
    ASSERT_TRUE(t.has_value()) << t.error().message();
    ASSERT_EQ(t->width, 128u);
    auto lum = [&](float theta, float phi) {
        const float r = 0.5f * theta / 3.14159265f;
        const auto x = std::uint32_t((0.5f + r * std::cos(phi)) * 128.0f), y = std::uint32_t((0.5f + r * std::sin(phi)) * 128.0f);
        const std::uint8_t* p = t->at(x, y);
        return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
    };
    const float mid_iris = 0.5f * (o.pupil_angle + o.iris_angle);
    for (float phi : {0.3f, 1.9f, 4.0f}) {
        EXPECT_LT(lum(0.05f, phi), 10.0f);                      // pupil: nearly black
        EXPECT_GT(lum(mid_iris, phi), lum(0.05f, phi) + 20.0f);  // iris brighter than the pupil
        EXPECT_GT(lum(1.2f, phi), lum(mid_iris, phi) + 60.0f);   // sclera brighter than the iris
    }
    // Iris fibres: the iris is not one flat colour around the pupil.
    float lo = 1e9f, hi = -1e9f;
    for (int k = 0; k < 64; ++k) {
        const float l = lum(mid_iris, 6.2831853f * float(k) / 64.0f);
        lo = std::min(lo, l);
        hi = std::max(hi, l);
    }
    EXPECT_GT(hi - lo, 8.0f);
}

TEST(eyes, bad_input_is_an_error) {
    const pelt::sphere eye{{0, 0, 0}, 0.01f};
    pelt::eye_options o;
    EXPECT_FALSE(pelt::make_eye({{0, 0, 0}, 0.0f}, nullptr, 0, o).has_value());
    EXPECT_FALSE(pelt::make_eye({{std::nanf(""), 0, 0}, 0.01f}, nullptr, 0, o).has_value());
    EXPECT_FALSE(pelt::make_eye(eye, nullptr, 3, o).has_value());
    const glm::vec3 bad[2] = {{0, 0, 0.01f}, {0, std::nanf(""), 0}};
    EXPECT_FALSE(pelt::make_eye(eye, bad, 2, o).has_value());
    o.subdivisions = 9;
    EXPECT_FALSE(pelt::make_eye(eye, nullptr, 0, o).has_value());
    o = {};
    o.pupil_angle = 1.0f;  // beyond the iris
    EXPECT_FALSE(pelt::make_eye_texture(o).has_value());
    o = {};
    o.texture_size = 1u << 20;
    EXPECT_FALSE(pelt::make_eye_texture(o).has_value());
}

}  // namespace

#include "pelt/skin/skin_color.hpp"

namespace {

TEST(skin_color, colours_follow_the_regions_and_blend_at_borders) {
    // A strip of 8 x 1 quads: the left half "nose", the right half "skull".
    pelt::mesh m;
    for (int y = 0; y <= 1; ++y)
        for (int x = 0; x <= 8; ++x) {
            m.positions.push_back({float(x), float(y), 0.0f});
            m.uvs.push_back({float(x) / 8.0f, float(y)});
            m.regions.push_back(pelt::region_id(x < 4 ? 0 : 1));
        }
    for (std::uint32_t x = 0; x < 8; ++x) m.indices.insert(m.indices.end(), {x, x + 1, x + 10, x, x + 10, x + 9});
    const pelt::name_string names[2] = {"nose", "skull"};
    pelt::skin_color_options o;
    o.smoothing = 0;
    pelt::vector<glm::vec3> c;
    ASSERT_TRUE(pelt::skin_vertex_colors(c, m, names, 2, o).ok());
    EXPECT_LT(c[0].x, 0.3f);                   // nose: dark
    EXPECT_NEAR(c[8].x, o.base.x, 1e-6f);      // skull: no entry, base colour
    o.smoothing = 2;
    ASSERT_TRUE(pelt::skin_vertex_colors(c, m, names, 2, o).ok());
    EXPECT_GT(c[4].x, 0.3f);                   // the border vertex blends
    EXPECT_LT(c[4].x, o.base.x);
    pelt::image_rgba8 img;
    o.raster.width = 64;
    o.raster.height = 8;
    ASSERT_TRUE(pelt::paint_skin_base_color(img, m, names, 2, o).ok());
    EXPECT_LT(img.at(2, 4)[0], img.at(60, 4)[0]);  // dark nose on the left of the map
    o.base = glm::vec3(2.0f);
    EXPECT_FALSE(pelt::skin_vertex_colors(c, m, names, 2, o).ok());
    o = {};
    m.regions.pop_back();
    EXPECT_FALSE(pelt::skin_vertex_colors(c, m, names, 2, o).ok());
}

}  // namespace
