#include "pelt/geometry/uv_raster.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

// Two triangles covering the left half of the texture: u in [0, 0.5], v in [0, 1].
pelt::mesh half_quad() {
    pelt::mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.uvs = {{0, 0}, {0.5f, 0}, {0.5f, 1}, {0, 1}};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

TEST(uv_raster, colours_interpolate_inside_and_dilate_past_the_edge) {
    const pelt::mesh m = half_quad();
    const glm::vec3 colors[4] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 0}};  // red grows with u
    pelt::uv_raster_options o;
    o.width = o.height = 64;
    o.padding = 3;
    o.background = {0, 0, 1};
    pelt::image_rgba8 img;
    ASSERT_TRUE(pelt::rasterize_vertex_colors(img, pelt::view_of(m), colors, o).ok());
    for (std::uint32_t x = 0; x < 31; x += 5) {
        const float u = (float(x) + 0.5f) / 64.0f;
        EXPECT_NEAR(img.at(x, 20)[0], 255.0f * u / 0.5f, 1.5f) << x;
        EXPECT_EQ(img.at(x, 20)[2], 0);
        EXPECT_EQ(img.at(x, 20)[3], 255);
    }
    // Texels just past the chart's edge take the edge colour; far ones the background.
    for (std::uint32_t x = 32; x < 35; ++x) EXPECT_GT(img.at(x, 20)[0], 240) << x;
    EXPECT_EQ(img.at(40, 20)[2], 255);
    EXPECT_EQ(img.at(40, 20)[0], 0);
}

TEST(uv_raster, bad_input_is_an_error) {
    pelt::mesh m = half_quad();
    pelt::image_rgba8 img;
    glm::vec3 colors[4] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 0}};
    EXPECT_FALSE(pelt::rasterize_vertex_colors(img, pelt::view_of(m), nullptr).ok());
    colors[2].y = std::nanf("");
    EXPECT_FALSE(pelt::rasterize_vertex_colors(img, pelt::view_of(m), colors).ok());
    colors[2].y = 0.0f;
    pelt::uv_raster_options o;
    o.padding = 65;
    EXPECT_FALSE(pelt::rasterize_vertex_colors(img, pelt::view_of(m), colors, o).ok());
    o = {};
    o.width = 1u << 20;
    EXPECT_FALSE(pelt::rasterize_vertex_colors(img, pelt::view_of(m), colors, o).ok());
    m.uvs.pop_back();
    EXPECT_FALSE(pelt::rasterize_vertex_colors(img, pelt::view_of(m), colors).ok());
}

}  // namespace
