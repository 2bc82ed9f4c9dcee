#include "pelt/fur/opacity.hpp"
#include "pelt/fur/regions.hpp"

#include "fur_test_meshes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

// A grid with a square hole in the middle (the "eye"), its ring labelled eye,
// the left columns "nose", the right columns "neck".
pelt::mesh holed_grid(int n, pelt::name_string* names) {
    pelt::mesh g = pelt_test::fur_grid(n);
    pelt::mesh m = g;
    m.indices.clear();
    const int lo = n / 2 - 1, hi = n / 2 + 1;
    for (std::size_t t = 0; t < g.triangle_count(); ++t) {
        const glm::vec3 c = (g.positions[g.indices[3 * t]] + g.positions[g.indices[3 * t + 1]] + g.positions[g.indices[3 * t + 2]]) / 3.0f;
        const int cx = int(c.x * float(n)), cy = int(c.y * float(n));
        if (cx >= lo && cx < hi && cy >= lo && cy < hi) continue;
        m.indices.insert(m.indices.end(), {g.indices[3 * t], g.indices[3 * t + 1], g.indices[3 * t + 2]});
    }
    names[0] = "skull";
    names[1] = "eye.L";
    names[2] = "nose";
    names[3] = "neck";
    m.regions.assign(m.positions.size(), 0);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        const glm::vec3 p = m.positions[v] * float(n);
        if (p.x >= lo - 0.01f && p.x <= hi + 0.01f && p.y >= lo - 0.01f && p.y <= hi + 0.01f) m.regions[v] = 1;
        else if (p.x < 1.5f) m.regions[v] = 2;
        else if (p.x > float(n) - 1.5f) m.regions[v] = 3;
    }
    return m;
}

TEST(fur_regions, length_tint_and_rim_fade_follow_the_regions) {
    pelt::name_string names[4];
    const pelt::mesh m = holed_grid(20, names);
    pelt::fur_layout_options o;
    o.rim_bare = 0.02f;
    o.rim_ramp = 0.1f;
    o.smoothing = 0;
    auto l = pelt::layout_fur(m, names, 4, o);
    ASSERT_TRUE(l.has_value()) << l.error().message();
    EXPECT_EQ(l->rim_vertices, 8u);  // the hole's ring: 3 x 3 vertices less the centre
    std::size_t cnt = 0;
    const glm::vec3 hole(0.5f, 0.5f, 0.0f);
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const glm::vec3 p = m.positions[v];
        // distance to the rim square [0.45, 0.55]^2 (its vertices every 0.05)
        float d2 = 1e9f;
        for (int i = 0; i <= 2; ++i)
            for (int j = 0; j <= 2; ++j) {
                if (i == 1 && j == 1) continue;
                const glm::vec3 q(0.45f + 0.05f * float(i), 0.45f + 0.05f * float(j), 0.0f);
                d2 = std::min(d2, glm::dot(p - q, p - q));
            }
        const float d = std::sqrt(d2);
        const float t = std::min(1.0f, std::max(0.0f, (d - 0.02f) / 0.1f));
        const float r = t * t * (3.0f - 2.0f * t);
        float style = 1.0f;
        if (m.regions[v] == 1) style = 0.45f;
        if (m.regions[v] == 2) style = 0.12f;
        if (m.regions[v] == 3) style = 1.45f;
        EXPECT_NEAR(l->length_scale[v], style * r, 1e-5f) << v;
        EXPECT_NEAR(l->mask[v], r, 1e-5f) << v;
        if (m.regions[v] == 2) {
            EXPECT_LT(l->tint[v].x, 0.3f);
        }
        if (d < 0.02f) ++cnt;
        (void)hole;
    }
    EXPECT_GT(cnt, 0u);
    // Smoothing blends across the nose / skull border: values between the two.
    o.smoothing = 3;
    auto s = pelt::layout_fur(m, names, 4, o);
    ASSERT_TRUE(s.has_value());
    const std::size_t border = 2;  // x = 2 / 20 on row 0: skull next to the nose column
    EXPECT_LT(s->length_scale[border], 1.0f);
    EXPECT_GT(s->length_scale[border], 0.12f);
}

TEST(fur_regions, bad_input_is_an_error) {
    pelt::name_string names[4];
    pelt::mesh m = holed_grid(8, names);
    pelt::fur_layout_options o;
    o.rim_ramp = 0.0f;
    EXPECT_FALSE(pelt::layout_fur(m, names, 4, o).has_value());
    o = {};
    o.smoothing = 100;
    EXPECT_FALSE(pelt::layout_fur(m, names, 4, o).has_value());
    o = {};
    const pelt::fur_region_style bad[1] = {{"nose", 9.0f, {1, 1, 1}, 1.0f}};
    o.styles = bad;
    o.style_count = 1;
    EXPECT_FALSE(pelt::layout_fur(m, names, 4, o).has_value());
    m.regions.pop_back();
    EXPECT_FALSE(pelt::layout_fur(m, names, 4).has_value());
    pelt::image_rgba8 a, b;
    a.width = a.height = 2;
    a.pixels.assign(16, 200);
    b.width = b.height = 1;
    b.pixels.assign(4, 100);
    EXPECT_FALSE(pelt::tint_rgb(a, b).ok());
    b = a;
    for (std::size_t i = 0; i < 16; ++i) b.pixels[i] = std::uint8_t(i % 4 == 3 ? 0 : 128);
    ASSERT_TRUE(pelt::tint_rgb(a, b).ok());
    EXPECT_EQ(a.pixels[0], (200 * 128 + 127) / 255);
    EXPECT_EQ(a.pixels[3], 200);  // alpha kept
}

TEST(fur_underfur, base_height_closes_the_gaps_between_strands) {
    pelt::strand_map_options o;
    o.width = o.height = 128;
    o.overcoat.density = 0.01f;
    o.undercoat.density = 0.02f;
    auto sparse = pelt::make_strand_map(o);
    ASSERT_TRUE(sparse.has_value());
    EXPECT_LT(pelt::fur_coverage(*sparse, 0.03f), 0.5);
    o.base_height = 0.06f;
    auto dense = pelt::make_strand_map(o);
    ASSERT_TRUE(dense.has_value());
    EXPECT_EQ(pelt::fur_coverage(*dense, 0.03f), 1.0);
    EXPECT_LT(pelt::fur_coverage(*dense, 0.1f), 0.5);  // only the roots are closed
    // Strands are kept: every texel is the sparse map's or the underfur.
    for (std::size_t i = 0; i < dense->pixels.size(); i += 4)
        if (sparse->pixels[i + 3] >= 15) {
            EXPECT_EQ(sparse->pixels[i + 3], dense->pixels[i + 3]);
        } else {
            EXPECT_EQ(dense->pixels[i + 3], 15);
        }
    o.base_height = 1.0f;
    EXPECT_FALSE(pelt::make_strand_map(o).has_value());
}

TEST(fur_underfur, vertex_mask_values_replace_the_regions) {
    pelt::mesh g = pelt_test::fur_grid(4);
    std::vector<float> values(g.vertex_count());
    for (std::size_t v = 0; v < g.vertex_count(); ++v) values[v] = g.positions[v].x;  // 0 on the left, 1 on the right
    pelt::fur_mask_options o;
    o.width = o.height = 64;
    o.vertex_values = values.data();
    auto m = pelt::rasterize_fur_mask(g, o);
    ASSERT_TRUE(m.has_value()) << m.error().message();
    for (std::uint32_t x = 0; x < 64; x += 9) EXPECT_NEAR(m->at(x, 30), (float(x) + 0.5f) / 64.0f, 0.02f) << x;
    values[3] = 1.5f;
    EXPECT_FALSE(pelt::rasterize_fur_mask(g, o).has_value());
}

}  // namespace
