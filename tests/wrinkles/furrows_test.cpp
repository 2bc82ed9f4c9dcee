#include "pelt/wrinkles/furrows.hpp"

#include "pelt/core/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace {
constexpr std::uint32_t tex = 256;
// A straight horizontal furrow through pixel centres of row 128.
const glm::vec2 line_pts[] = {{0.1f, 128.5f / tex}, {0.5f, 128.5f / tex}, {0.9f, 128.5f / tex}};

pelt::furrow_stamp stamp_of(const pelt::furrow_params& p, const glm::vec2* pts = line_pts, std::size_t n = 3) {
    auto f = pelt::make_furrow(pts, n, p, tex, tex);
    EXPECT_TRUE(f) << f.error().message();
    pelt::furrow_stamp s;
    EXPECT_TRUE(pelt::rasterize_furrow(s, *f).ok());
    return s;
}
// Full band size (pixels with a non-zero value) in column x.
int band_pixels(const pelt::furrow_stamp& s, std::uint32_t x) {
    int n = 0;
    for (std::uint32_t y = 0; y < tex; ++y) n += s.at(x, y) != 0.0f;
    return n;
}
}  // namespace

TEST(furrows, profile_matches_its_definition) {
    const float g = 0.3f, b = 0.4f;
    EXPECT_FLOAT_EQ(pelt::furrow_profile(0.0f, g, b, 2.0f), -1.0f);
    EXPECT_NEAR(pelt::furrow_profile(g, g, b, 2.0f), 0.0f, 1e-6f);
    EXPECT_NEAR(pelt::furrow_profile(0.5f * (1 + g), g, b, 2.0f), b, 1e-6f);  // bulge peak
    EXPECT_NEAR(pelt::furrow_profile(-0.5f * (1 + g), g, b, 2.0f), b, 1e-6f);
    EXPECT_NEAR(pelt::furrow_profile(0.999f, g, b, 2.0f), 0.0f, 1e-4f);
    EXPECT_EQ(pelt::furrow_profile(1.0f, g, b, 2.0f), 0.0f);
    EXPECT_EQ(pelt::furrow_profile(3.0f, g, b, 2.0f), 0.0f);
    // Groove half-depth: cos(pi/2 x/g)^s = 1/2; sharper grooves are narrower.
    EXPECT_NEAR(pelt::furrow_profile(g * 2.0f / 3.0f, g, b, 1.0f), -0.5f, 1e-5f);  // cos(pi/3) = 1/2
    EXPECT_GT(pelt::furrow_profile(0.5f * g, g, b, 8.0f), pelt::furrow_profile(0.5f * g, g, b, 2.0f));
    EXPECT_LT(pelt::furrow_profile(0.5f * g, g, b, 0.5f), pelt::furrow_profile(0.5f * g, g, b, 2.0f));
    // Bulge between groove and band edge only, never negative.
    for (float x = g; x < 1.0f; x += 0.01f) EXPECT_GE(pelt::furrow_profile(x, g, b, 2.0f), 0.0f);
}

TEST(furrows, depth_width_and_taper) {
    pelt::furrow_params p;
    p.band = 0.1f;  // 25.6 px
    p.end_taper = 0.1f;
    const auto s = stamp_of(p);
    // Middle column: groove depth -1 (0.5 px from the line at pixel centres is exact here) and
    // band of 25.6 px -> 25 or 26 pixels, symmetric about the line.
    EXPECT_NEAR(s.at(128, 128), -1.0f, 1e-6f);
    const int w = band_pixels(s, 128);
    EXPECT_GE(w, 24);
    EXPECT_LE(w, 26);
    for (std::uint32_t d = 1; d < 14; ++d) EXPECT_NEAR(s.at(128, 128 - d), s.at(128, 128 + d), 1e-5f);
    // Bulge peak at (1 + groove)/2 of the half band: 0.675 * 12.8 = 8.64 px from the line.
    float peak = 0;
    std::uint32_t peak_d = 0;
    for (std::uint32_t d = 0; d < 14; ++d)
        if (s.at(128, 128 + d) > peak) peak = s.at(128, 128 + d), peak_d = d;
    EXPECT_NEAR(peak, p.bulge, 0.01f);
    EXPECT_NEAR(float(peak_d), 8.64f, 1.0f);
    // End taper: zero at the ends, full in the middle.
    EXPECT_NEAR(s.at(std::uint32_t(0.1f * tex), 128), 0.0f, 0.05f);
    EXPECT_NEAR(s.at(std::uint32_t(0.5f * tex), 128), -1.0f, 1e-5f);
    // Nothing outside the band.
    for (std::uint32_t y = 0; y < tex; ++y)
        if (y < 128 - 14 || y > 128 + 14) {
            EXPECT_EQ(s.at(128, y), 0.0f);
        }
    // The stamp rectangle covers the band with a zero margin.
    for (std::uint32_t x = s.rect.x0; x < s.rect.x1; ++x) {
        EXPECT_EQ(s.at(x, s.rect.y0), 0.0f);
        EXPECT_EQ(s.at(x, s.rect.y1 - 1), 0.0f);
    }
}

TEST(furrows, band_size_modes) {
    pelt::furrow_params p;
    p.band = 0.1f;
    p.band_min = 0.25f;
    p.end_taper = 0.0f;
    // Columns at t = 0.125 .. 0.875 (x = 0.1 + 0.8 t of the width).
    auto column = [](float t) { return std::uint32_t((0.1f + 0.8f * t) * tex); };
    auto expected = [&](float fraction) { return fraction * p.band * tex; };
    p.mode = pelt::band_mode::uniform;
    auto u = stamp_of(p);
    p.mode = pelt::band_mode::increasing;
    auto inc = stamp_of(p);
    p.mode = pelt::band_mode::decreasing;
    auto dec = stamp_of(p);
    for (float t = 0.125f; t < 0.9f; t += 0.125f) {
        const float tt = (float(column(t)) + 0.5f) / tex;  // t of that pixel column
        const float t_px = (tt - 0.1f) / 0.8f;
        EXPECT_NEAR(band_pixels(u, column(t)), expected(1.0f), 1.5f) << t;
        EXPECT_NEAR(band_pixels(inc, column(t)), expected(0.25f + 0.75f * t_px), 1.5f) << t;
        EXPECT_NEAR(band_pixels(dec, column(t)), expected(1.0f - 0.75f * t_px), 1.5f) << t;
    }
    // Random: within [band_min, 1] of the band, deterministic per seed, different across seeds.
    p.mode = pelt::band_mode::random;
    p.seed = 7;
    auto r1 = stamp_of(p), r2 = stamp_of(p);
    p.seed = 8;
    auto r3 = stamp_of(p);
    ASSERT_EQ(r1.values.size(), r2.values.size());
    EXPECT_EQ(std::memcmp(r1.values.data(), r2.values.data(), r1.values.size() * sizeof(float)), 0);
    bool differs = r1.values.size() != r3.values.size();
    for (float t = 0.05f; t < 0.96f; t += 0.05f) {
        const int b = band_pixels(r1, column(t));
        EXPECT_GE(b, expected(0.25f) - 1.5f);
        EXPECT_LE(b, expected(1.0f) + 1.5f);
        differs = differs || b != band_pixels(r3, column(t));
    }
    EXPECT_TRUE(differs);
    auto f = pelt::make_furrow(line_pts, 3, p, tex, tex);
    ASSERT_TRUE(f);
    for (float t = 0; t <= 1; t += 0.01f) {
        EXPECT_GE(f->band_fraction(t), 0.25f);
        EXPECT_LE(f->band_fraction(t), 1.0f);
    }
}

TEST(furrows, curve_passes_through_interpolated_points_and_deviation_moves_it) {
    const glm::vec2 pts[] = {{0.2f, 0.3f}, {0.4f, 0.45f}, {0.6f, 0.4f}, {0.8f, 0.6f}};
    pelt::furrow_params p;
    auto f = pelt::make_furrow(pts, 4, p, tex, tex);
    ASSERT_TRUE(f);
    for (const glm::vec2& q : pts) {
        float best = 1e9f;
        for (const auto& s : f->samples()) best = std::min(best, glm::length(s.pixel - q * float(tex)));
        EXPECT_LT(best, 0.75f);
    }
    // Approximating curve: passes through the ends only.
    p.interpolate = false;
    auto a = pelt::make_furrow(pts, 4, p, tex, tex);
    ASSERT_TRUE(a);
    EXPECT_LT(glm::length(a->samples().front().pixel - pts[0] * float(tex)), 1e-3f);
    EXPECT_LT(glm::length(a->samples().back().pixel - pts[3] * float(tex)), 1e-3f);
    // Random deviation: bounded by its amplitude, deterministic, seed-dependent.
    p.interpolate = true;
    p.deviation = 0.01f;
    auto d1 = pelt::make_furrow(pts, 4, p, tex, tex), d2 = pelt::make_furrow(pts, 4, p, tex, tex);
    ASSERT_TRUE(d1 && d2);
    float max_off = 0;
    for (std::size_t i = 0; i < d1->samples().size(); ++i) {
        EXPECT_EQ(d1->samples()[i].pixel, d2->samples()[i].pixel);
        max_off = std::max(max_off, glm::length(d1->samples()[i].pixel - f->samples()[i].pixel));
    }
    EXPECT_GT(max_off, 0.5f);
    EXPECT_LE(max_off, 0.01f * tex + 1e-3f);
}

TEST(furrows, add_into_a_height_field_and_map_3d_points) {
    pelt::image_f32 h;
    ASSERT_TRUE(pelt::resize_image(h, tex, tex, 1, 0.0f).ok());
    pelt::furrow_params p;
    p.depth = 2.5f;
    auto f = pelt::make_furrow(line_pts, 3, p, tex, tex);
    ASSERT_TRUE(f);
    ASSERT_TRUE(pelt::add_furrow(h, *f).ok());
    EXPECT_NEAR(h.at(128, 128), -2.5f, 1e-5f);
    pelt::image_f32 small;
    ASSERT_TRUE(pelt::resize_image(small, 16, 16, 1, 0.0f).ok());
    EXPECT_EQ(pelt::add_furrow(small, *f).code(), pelt::errc::invalid_argument);

    // A unit quad in the plane z = 0 whose UVs are its x, y: 3D points map to their UVs.
    pelt::mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    m.indices = {0, 1, 2, 0, 2, 3};
    const glm::vec3 q[] = {{0.25f, 0.5f, 0.3f}, {0.9f, 0.1f, -0.2f}, {2.0f, 0.5f, 0.0f}};
    glm::vec2 uv[3];
    ASSERT_TRUE(pelt::map_points_to_uv(uv, pelt::view_of(m), q, 3).ok());
    EXPECT_NEAR(glm::length(uv[0] - glm::vec2(0.25f, 0.5f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(uv[1] - glm::vec2(0.9f, 0.1f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(uv[2] - glm::vec2(1.0f, 0.5f)), 0.0f, 1e-6f);
    m.uvs.clear();
    EXPECT_EQ(pelt::map_points_to_uv(uv, pelt::view_of(m), q, 3).code(), pelt::errc::invalid_mesh);
}

TEST(furrows, bad_input) {
    pelt::furrow_params p;
    const glm::vec2 outside[] = {{0.2f, 0.3f}, {1.2f, 0.3f}};
    auto r = pelt::make_furrow(outside, 2, p, tex, tex);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code(), pelt::errc::invalid_argument);
    EXPECT_NE(std::strstr(r.error().message(), "outside the UV range"), nullptr);
    const glm::vec2 nan_pt[] = {{0.2f, 0.3f}, {std::nanf(""), 0.3f}};
    EXPECT_FALSE(pelt::make_furrow(nan_pt, 2, p, tex, tex));
    EXPECT_EQ(pelt::make_furrow(line_pts, 3, p, 0, tex).error().code(), pelt::errc::invalid_argument);  // zero size
    EXPECT_FALSE(pelt::make_furrow(line_pts, 1, p, tex, tex));
    const glm::vec2 same[] = {{0.5f, 0.5f}, {0.5f, 0.5f}};
    EXPECT_EQ(pelt::make_furrow(same, 2, p, tex, tex).error().code(), pelt::errc::degenerate_input);
    pelt::furrow_params bad = p;
    bad.groove = 1.0f;
    EXPECT_FALSE(pelt::make_furrow(line_pts, 3, bad, tex, tex));
    bad = p;
    bad.band = -1.0f;
    EXPECT_FALSE(pelt::make_furrow(line_pts, 3, bad, tex, tex));
    bad = p;
    bad.sharpness = std::nanf("");
    EXPECT_FALSE(pelt::make_furrow(line_pts, 3, bad, tex, tex));
}
