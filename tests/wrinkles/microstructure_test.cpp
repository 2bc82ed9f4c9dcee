#include "pelt/wrinkles/microstructure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace {
pelt::image_f32 grow(const pelt::microstructure_params& p, pelt::microstructure_report* r = nullptr) {
    auto img = pelt::make_microstructure(p, r);
    EXPECT_TRUE(img) << img.error().message();
    return img ? std::move(*img) : pelt::image_f32();
}
}  // namespace

TEST(microstructure, ridge_function) {
    EXPECT_NEAR(pelt::microstructure_ridge(1.0f / 3, 1.0f / 3, 1.0f / 3, 2.0f), 1.0f, 1e-5f);
    EXPECT_EQ(pelt::microstructure_ridge(0.0f, 0.5f, 0.5f, 2.0f), 0.0f);
    EXPECT_EQ(pelt::microstructure_ridge(1.0f, 0.0f, 0.0f, 2.0f), 0.0f);
    // Larger shape: flatter top, steeper furrow walls.
    EXPECT_GT(pelt::microstructure_ridge(0.1f, 0.45f, 0.45f, 4.0f), pelt::microstructure_ridge(0.1f, 0.45f, 0.45f, 1.0f));
}

TEST(microstructure, heights_levels_and_hierarchy) {
    pelt::microstructure_params p;
    p.width = p.height = 128;
    p.edge_size = 24;
    p.levels = 1;
    pelt::microstructure_report r1, r3;
    const auto one = grow(p, &r1);
    p.levels = 3;
    const auto three = grow(p, &r3);
    ASSERT_EQ(one.pixels.size(), 128u * 128u);
    const float top = p.ridge_height * (1 + p.height_decay + p.height_decay * p.height_decay);
    float lo = 1e9f, hi = -1e9f;
    for (float h : three.pixels) lo = std::min(lo, h), hi = std::max(hi, h);
    EXPECT_GE(lo, 0.0f);
    EXPECT_LE(hi, top + 1e-5f);
    EXPECT_GT(hi, 0.5f * top);
    // Each level has about 1/subdivision^2 times more triangles.
    EXPECT_EQ(r1.triangles[0], r3.triangles[0]);
    EXPECT_GT(r3.triangles[1], 3 * r3.triangles[0]);
    EXPECT_GT(r3.triangles[2], 3 * r3.triangles[1]);
    // Coarse furrows persist through the finer levels (they are constraints):
    // where level 0 is on a furrow, the full pattern is low too.
    std::size_t on_edge = 0, low = 0;
    for (std::size_t i = 0; i < one.pixels.size(); ++i)
        if (one.pixels[i] < 0.02f) {
            ++on_edge;
            low += three.pixels[i] < 0.3f * top;
        }
    ASSERT_GT(on_edge, 100u);
    EXPECT_GT(double(low) / double(on_edge), 0.95);
}

TEST(microstructure, deterministic_and_tileable) {
    pelt::microstructure_params p;
    p.width = p.height = 96;
    p.edge_size = 16;
    p.levels = 2;
    const auto a = grow(p), b = grow(p);
    EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0);
    p.seed = 2;
    const auto c = grow(p);
    EXPECT_NE(std::memcmp(a.pixels.data(), c.pixels.data(), a.pixels.size() * sizeof(float)), 0);
    // Across the wrap-around seam the pattern is as continuous as inside.
    double seam = 0, interior = 0;
    for (std::uint32_t y = 0; y < p.height; ++y) {
        seam += std::fabs(a.at(0, y) - a.at(p.width - 1, y));
        interior += std::fabs(a.at(p.width / 2, y) - a.at(p.width / 2 - 1, y));
    }
    EXPECT_LT(seam, 2.0 * interior + 1e-3);
}

TEST(microstructure, region_only) {
    pelt::microstructure_params p;
    p.width = p.height = 128;
    p.region = {32, 16, 96, 80};
    p.edge_size = 16;
    p.levels = 2;
    const auto img = grow(p);
    float inside = 0;
    for (std::uint32_t y = 0; y < 128; ++y)
        for (std::uint32_t x = 0; x < 128; ++x) {
            if (p.region.contains(x, y)) {
                inside = std::max(inside, img.at(x, y));
            } else {
                EXPECT_EQ(img.at(x, y), 0.0f);
            }
        }
    EXPECT_GT(inside, 0.5f);
}

TEST(microstructure, bad_input) {
    pelt::microstructure_params p;
    p.width = 0;
    EXPECT_EQ(pelt::make_microstructure(p).error().code(), pelt::errc::invalid_argument);
    p = {};
    p.levels = 0;
    EXPECT_FALSE(pelt::make_microstructure(p));
    p = {};
    p.edge_size = std::nanf("");
    EXPECT_FALSE(pelt::make_microstructure(p));
    p = {};
    p.edge_size = 4;
    p.levels = 6;  // finest edges 0.125 texels
    EXPECT_FALSE(pelt::make_microstructure(p));
    p = {};
    p.region = {0, 0, 600, 10};
    EXPECT_FALSE(pelt::make_microstructure(p));
    p = {};
    p.ridge_shape = 0.0f;
    EXPECT_FALSE(pelt::make_microstructure(p));
}
