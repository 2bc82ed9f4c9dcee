// The aged face shape (tissue/aged_shape.hpp) on a labelled skin sheet.
#include "tissue_fixture.hpp"

#include <pelt/tissue/aged_shape.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace {

using tissue_test::skin_sheet;

// The sheet (it faces +z, x = 0 is its mirror plane) with normals and
// regions: 0 skin, 1 cheek (a band at each side), 2 nose (around the
// centre), 3 mouth (the bottom band).
pelt::mesh face_sheet() {
    pelt::mesh m = skin_sheet(40);
    // The surface's own normals (the grid's diagonals all lean one way, so
    // vertex normals from its triangles would not be mirror symmetric).
    m.normals.resize(m.vertex_count());
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const float x = m.positions[v].x;
        m.normals[v] = glm::normalize(glm::vec3(0.4f * std::sin(x / 0.05f), 0.0f, 1.0f));
    }
    m.regions.assign(m.vertex_count(), 0);
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const glm::vec3 p = m.positions[v];
        // (the borders lie between grid lines, so both sides get the same vertices)
        if (p.y < -0.031f) m.regions[v] = 3;
        else if (std::fabs(p.x) > 0.021f && std::fabs(p.x) < 0.039f && std::fabs(p.y) < 0.016f) m.regions[v] = 1;
        else if (std::fabs(p.x) < 0.008f && std::fabs(p.y - 0.01f) < 0.008f) m.regions[v] = 2;
    }
    return m;
}

const pelt::name_string names[4] = {"skin", "cheek", "nose", "mouth"};

TEST(aged_shape, a_feature_moves_its_centre_fully_and_nothing_beyond_its_radius) {
    const pelt::mesh m = face_sheet();
    pelt::aged_shape_feature f;
    f.center = m.positions[20 * 41 + 20];  // the sheet's centre vertex
    f.radius = 0.02f;
    f.offset = {0.0f, -0.002f, 0.0f};
    f.sink = 0.003f;
    pelt::vector<glm::vec3> d;
    ASSERT_TRUE(pelt::aged_shape_displacement(d, m, &f, 1).ok());
    ASSERT_EQ(d.size(), m.vertex_count());
    const glm::vec3 full = f.offset - f.sink * m.normals[20 * 41 + 20];
    EXPECT_LT(glm::length(d[20 * 41 + 20] - full), 1e-7f);
    std::size_t inside = 0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const float s = glm::length(m.positions[v] - f.center);
        if (s >= f.radius) {
            EXPECT_EQ(d[v], glm::vec3(0.0f)) << v;
        } else {
            ++inside;
            // never more than the full move, and inward (the sink) where it moves
            EXPECT_LE(glm::length(d[v]), glm::length(full) * 1.0001f) << v;
            EXPECT_LE(glm::dot(d[v], m.normals[v]), 0.0f) << v;
        }
    }
    EXPECT_GT(inside, 30u);
    // No crease: neighbours differ by at most what the falloff's slope
    // (at most 1.54 / r) and the normals' turn allow.
    float worst = 0.0f, allowed = 0.0f;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::uvec3 tri = m.triangle(t);
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
            const float edge = glm::length(m.positions[a] - m.positions[b]);
            worst = std::max(worst, glm::length(d[a] - d[b]));
            allowed = std::max(allowed, 1.6f * glm::length(full) * edge / f.radius +
                                            f.sink * glm::length(m.normals[a] - m.normals[b]));
        }
    }
    EXPECT_LE(worst, allowed);
    EXPECT_GT(worst, 0.0f);
}

TEST(aged_shape, features_add_up) {
    const pelt::mesh m = face_sheet();
    pelt::aged_shape_feature f[2];
    f[0].center = {-0.01f, 0.0f, 0.02f};
    f[0].radius = 0.03f;
    f[0].sink = 0.002f;
    f[1].center = {0.015f, -0.01f, 0.02f};
    f[1].radius = 0.025f;
    f[1].offset = {0.0f, -0.003f, 0.001f};
    pelt::vector<glm::vec3> both, a, b;
    ASSERT_TRUE(pelt::aged_shape_displacement(both, m, f, 2).ok());
    ASSERT_TRUE(pelt::aged_shape_displacement(a, m, f, 1).ok());
    ASSERT_TRUE(pelt::aged_shape_displacement(b, m, f + 1, 1).ok());
    for (std::size_t v = 0; v < m.vertex_count(); ++v) EXPECT_LT(glm::length(both[v] - (a[v] + b[v])), 1e-9f) << v;
}

TEST(aged_shape, face_features_are_mirror_symmetric_on_a_symmetric_face) {
    const pelt::mesh m = face_sheet();
    pelt::vector<pelt::aged_shape_feature> f;
    const pelt::mirror_plane plane;  // x = 0
    ASSERT_TRUE(pelt::aged_face_features(f, m, names, 4, plane).ok());
    ASSERT_EQ(f.size(), 5u);  // a cheek and a jowl per side, the nose
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const glm::vec3& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const float diag = glm::length(hi - lo);
    const pelt::aged_face_options o;
    std::size_t cheeks = 0, sags = 0, noses = 0;
    for (const pelt::aged_shape_feature& a : f) {
        if (a.sink > 0.0f) {
            ++cheeks;
            EXPECT_NEAR(a.sink, o.cheek_hollow * diag, 1e-7f);
            EXPECT_GT(std::fabs(a.center.x), 0.02f);  // on the cheek band
        } else if (std::fabs(a.center.x) < 1e-6f) {
            ++noses;
            EXPECT_NEAR(a.offset.y, -o.nose_drop * diag, 1e-7f);
            EXPECT_NEAR(a.center.y, 0.01f, 0.004f);
        } else {
            ++sags;
            EXPECT_NEAR(a.offset.y, -o.jowl_sag * diag, 1e-7f);
            EXPECT_LT(a.center.y, -0.031f);  // on the mouth band, at its back
        }
        // its mirror image is a feature too
        bool mirrored = false;
        for (const pelt::aged_shape_feature& b : f)
            mirrored = mirrored || (glm::length(plane.reflect(a.center) - b.center) < 1e-6f && a.sink == b.sink &&
                                    a.radius == b.radius && a.offset == b.offset);
        EXPECT_TRUE(mirrored);
    }
    EXPECT_EQ(cheeks, 2u);
    EXPECT_EQ(sags, 2u);
    EXPECT_EQ(noses, 1u);
    // The shape is mirror symmetric: vertex (x, y) and (-x, y) move as mirror images.
    pelt::vector<glm::vec3> d;
    ASSERT_TRUE(pelt::aged_shape_displacement(d, m, f.data(), f.size()).ok());
    float moved = 0.0f;
    for (int j = 0; j <= 40; ++j)
        for (int i = 0; i <= 40; ++i) {
            const glm::vec3 a = d[j * 41 + i], b = d[j * 41 + (40 - i)];
            EXPECT_LT(glm::length(a - glm::vec3(-b.x, b.y, b.z)), 1e-6f) << i << " " << j;
            moved = std::max(moved, glm::length(a));
        }
    EXPECT_GT(moved, 0.5f * o.cheek_hollow * diag);
    // A face without the regions gets no feature; a left-out feature is left out.
    ASSERT_TRUE(pelt::aged_face_features(f, m, names, 1, plane).ok());
    EXPECT_TRUE(f.empty());
    pelt::aged_face_options no_nose;
    no_nose.nose_drop = 0.0f;
    ASSERT_TRUE(pelt::aged_face_features(f, m, names, 4, plane, no_nose).ok());
    EXPECT_EQ(f.size(), 4u);
}

TEST(aged_shape, the_skin_stays_out_of_the_keep_out_spheres) {
    const pelt::mesh m = face_sheet();
    // A ball just behind the sheet's centre (the sheet is at z = 0.02 there)
    // and a hollow sinking the skin 6 mm into it.
    pelt::sphere ball;
    ball.center = {0.0f, 0.0f, 0.009f};
    ball.radius = 0.01f;
    pelt::aged_shape_feature f;
    f.center = {0.004f, 0.0f, 0.02f};
    f.radius = 0.03f;
    f.sink = 0.006f;
    pelt::vector<glm::vec3> free, kept;
    ASSERT_TRUE(pelt::aged_shape_displacement(free, m, &f, 1).ok());
    ASSERT_TRUE(pelt::aged_shape_displacement(kept, m, &f, 1, &ball, 1).ok());
    std::size_t entered_free = 0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        if (glm::length(m.positions[v] - ball.center) < ball.radius) continue;
        for (float a : {0.25f, 0.5f, 1.0f}) {
            EXPECT_GE(glm::length(m.positions[v] + a * kept[v] - ball.center), ball.radius) << v << " " << a;
            entered_free += glm::length(m.positions[v] + a * free[v] - ball.center) < ball.radius;
        }
        // beyond a radius from the ball's surface the displacement is untouched
        if (glm::length(m.positions[v] - ball.center) >= 2.0f * ball.radius) {
            EXPECT_EQ(kept[v], free[v]) << v;
        }
    }
    EXPECT_GT(entered_free, 0u);  // without the sphere the hollow would enter it
    pelt::sphere bad = ball;
    bad.radius = 0.0f;
    EXPECT_FALSE(pelt::aged_shape_displacement(kept, m, &f, 1, &bad, 1).ok());
    EXPECT_FALSE(pelt::aged_shape_displacement(kept, m, &f, 1, nullptr, 1).ok());
}

TEST(aged_shape, bad_input_gives_a_status_and_leaves_the_output) {
    pelt::mesh m = face_sheet();
    pelt::vector<glm::vec3> d(3, glm::vec3(7.0f));
    pelt::aged_shape_feature f;
    f.center = {0.0f, 0.0f, 0.02f};
    f.radius = 0.01f;
    EXPECT_FALSE(pelt::aged_shape_displacement(d, m, nullptr, 1).ok());
    pelt::aged_shape_feature bad = f;
    bad.radius = 0.0f;
    EXPECT_FALSE(pelt::aged_shape_displacement(d, m, &bad, 1).ok());
    bad = f;
    bad.center.x = std::nanf("");
    EXPECT_FALSE(pelt::aged_shape_displacement(d, m, &bad, 1).ok());
    bad = f;
    bad.sink = INFINITY;
    EXPECT_FALSE(pelt::aged_shape_displacement(d, m, &bad, 1).ok());
    pelt::mesh no_normals = m;
    no_normals.normals.clear();
    const pelt::status s = pelt::aged_shape_displacement(d, no_normals, &f, 1);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("compute_vertex_normals"), std::string::npos) << s.message();
    ASSERT_EQ(d.size(), 3u);
    EXPECT_EQ(d[0], glm::vec3(7.0f));

    pelt::vector<pelt::aged_shape_feature> out;
    pelt::aged_face_options o;
    o.cheek_hollow = -0.1f;
    EXPECT_FALSE(pelt::aged_face_features(out, m, names, 4, pelt::mirror_plane{}, o).ok());
    o = pelt::aged_face_options{};
    o.up = glm::vec3(0.0f);
    EXPECT_FALSE(pelt::aged_face_features(out, m, names, 4, pelt::mirror_plane{}, o).ok());
    EXPECT_FALSE(pelt::aged_face_features(out, m, nullptr, 4, pelt::mirror_plane{}).ok());
    EXPECT_NEAR(pelt::aged_shape_falloff(0.0f, 1.0f), 1.0f, 0.0f);
    EXPECT_EQ(pelt::aged_shape_falloff(1.0f, 1.0f), 0.0f);
    EXPECT_EQ(pelt::aged_shape_falloff(0.5f, 0.0f), 0.0f);
}

}  // namespace
