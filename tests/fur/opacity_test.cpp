#include "pelt/fur/opacity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "fur/fur_test_meshes.hpp"

namespace {

pelt::strand_map_options small_map(std::uint64_t seed = 7) {
    pelt::strand_map_options o;
    o.width = 128;
    o.height = 96;
    o.seed = seed;
    // Explicit coats: the golden checksum below must not follow default tuning.
    o.overcoat = {0.03f, 1.0f, 0.35f, 1.3f, 0.7f, {0.62f, 0.45f, 0.28f}, 0.2f};
    o.undercoat = {0.2f, 0.55f, 0.4f, 1.0f, 0.6f, {0.42f, 0.30f, 0.19f}, 0.15f};
    return o;
}

std::size_t strand_texels(const pelt::image_rgba8& img, unsigned min_alpha = 1) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < std::size_t(img.width) * img.height; ++i) n += img.pixels[4 * i + 3] >= min_alpha;
    return n;
}

}  // namespace

TEST(fur_opacity, seeds_reproduce_bit_exactly_and_differ) {
    auto a = pelt::make_strand_map(small_map(7));
    auto b = pelt::make_strand_map(small_map(7));
    auto c = pelt::make_strand_map(small_map(8));
    ASSERT_TRUE(a.has_value() && b.has_value() && c.has_value());
    EXPECT_EQ(a->width, 128u);
    EXPECT_EQ(a->height, 96u);
    EXPECT_TRUE(a->pixels == b->pixels);
    EXPECT_FALSE(a->pixels == c->pixels);
    // A golden checksum of one map guards against platform-dependent draws.
    std::uint64_t hash = 1469598103934665603ull;
    for (std::uint8_t v : a->pixels) hash = (hash ^ v) * 1099511628211ull;
    EXPECT_EQ(hash, 0x3b9a3281d10a5e57ull);
    // Strands exist, and no texel without a strand carries color.
    EXPECT_GT(strand_texels(*a), a->pixels.size() / 4 / 10);
    for (std::size_t i = 0; i < a->pixels.size() / 4; ++i)
        if (a->pixels[4 * i + 3] == 0) {
            ASSERT_EQ(a->pixels[4 * i] | a->pixels[4 * i + 1] | a->pixels[4 * i + 2], 0);
        }
}

TEST(fur_opacity, strand_heights_follow_the_coats) {
    pelt::strand_map_options o = small_map();
    o.undercoat.density = 0.0f;
    o.overcoat.length = 0.6f;
    o.overcoat.length_jitter = 0.0f;
    o.overcoat.taper = 0.0f;  // cylinders: every strand texel has height exactly 0.6
    auto m = pelt::make_strand_map(o);
    ASSERT_TRUE(m.has_value());
    for (std::size_t i = 0; i < m->pixels.size() / 4; ++i) {
        const unsigned a = m->pixels[4 * i + 3];
        ASSERT_TRUE(a == 0 || a == 153u) << a;
    }
    // Tapered strands: heights never exceed the coat length.
    o.overcoat.taper = 0.8f;
    o.undercoat.density = 0.05f;
    o.undercoat.length = 0.3f;
    m = pelt::make_strand_map(o);
    for (std::size_t i = 0; i < m->pixels.size() / 4; ++i) ASSERT_LE(m->pixels[4 * i + 3], 153u);
}

TEST(fur_opacity, coverage_decreases_with_layer_height) {
    auto m = pelt::make_strand_map(small_map());
    ASSERT_TRUE(m.has_value());
    pelt::shell_options so;
    so.layers = 32;
    pelt::vector<pelt::fur_layer> layers;
    ASSERT_TRUE(pelt::make_fur_layers(layers, so).ok());
    pelt::vector<pelt::image_rgba8> tex;
    ASSERT_TRUE(pelt::make_layer_textures(tex, *m, layers).ok());
    ASSERT_EQ(tex.size(), 32u);
    std::size_t previous = std::numeric_limits<std::size_t>::max();
    for (std::size_t i = 0; i < 32; ++i) {
        const std::size_t n = strand_texels(tex[i], 255);
        EXPECT_LE(n, previous) << "layer " << i;
        previous = n;
        const double cov = pelt::fur_coverage(*m, layers[i].threshold);
        EXPECT_NEAR(cov, double(n) / (128.0 * 96.0), 1e-12) << "baked layer equals the shader's threshold test";
        if (i > 0) {
            EXPECT_LE(cov, pelt::fur_coverage(*m, layers[i - 1].threshold));
        }
    }
    EXPECT_GT(strand_texels(tex[0], 255), strand_texels(tex[31], 255) * 4) << "strands thin out toward the tips";
    EXPECT_GT(strand_texels(tex[23], 255), 0u) << "the tallest tips reach the upper layers";
}

TEST(fur_opacity, layer_textures_carry_shadow_copy_and_darkening) {
    pelt::strand_map_options o = small_map();
    auto m = pelt::make_strand_map(o);
    ASSERT_TRUE(m.has_value());
    pelt::shell_options so;
    so.layers = 8;
    pelt::vector<pelt::fur_layer> layers;
    ASSERT_TRUE(pelt::make_fur_layers(layers, so).ok());
    pelt::layer_texture_options lo;
    lo.shadow_offset = {3.0f, -2.0f};
    lo.shadow_opacity = 0.5f;
    pelt::vector<pelt::image_rgba8> tex;
    ASSERT_TRUE(pelt::make_layer_textures(tex, *m, layers, lo).ok());
    std::size_t shadow_texels = 0;
    for (std::size_t i = 0; i < 8; ++i) {
        const unsigned tb = pelt::fur_threshold_byte(layers[i].threshold);
        const unsigned tb_next = i + 1 < 8 ? pelt::fur_threshold_byte(layers[i + 1].threshold) : 256;
        for (std::uint32_t y = 0; y < m->height; ++y)
            for (std::uint32_t x = 0; x < m->width; ++x) {
                const std::uint8_t* s = m->at(x, y);
                const std::uint8_t* s2 = m->at((x + 3) % m->width, (y + m->height - 2) % m->height);
                const std::uint8_t* d = tex[i].at(x, y);
                if (s[3] >= tb) {
                    ASSERT_EQ(d[3], 255);
                    ASSERT_EQ(d[0], std::uint8_t((unsigned(s[0]) * unsigned(std::lround(layers[i].shadow * 256))) >> 8));
                } else if (s2[3] >= tb_next) {
                    ASSERT_EQ(d[3], 128);
                    ASSERT_EQ(d[0], 0);
                    ++shadow_texels;
                } else {
                    ASSERT_EQ(d[3] | d[0] | d[1] | d[2], 0);
                }
            }
    }
    EXPECT_GT(shadow_texels, 0u);
    // Lower layers are darker.
    EXPECT_LT(layers[0].shadow, layers[7].shadow);
}

TEST(fur_opacity, region_mask_keeps_fur_off_bare_regions) {
    pelt::mesh skin = pelt_test::fur_sphere(32, 16);
    // Label a cap around the north pole as "eye.L" (label 1), the rest "skull" (0).
    skin.regions.resize(skin.vertex_count());
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) skin.regions[v] = skin.positions[v].y > 0.7f ? 1 : 0;
    const pelt::name_string names[] = {"skull", "eye.L", "ear_root.L"};
    pelt::vector<pelt::region_id> bare;
    ASSERT_TRUE(pelt::bare_regions_from_names(bare, names, 3).ok());
    ASSERT_EQ(bare.size(), 1u);
    EXPECT_EQ(bare[0], 1);

    pelt::shell_options so;
    so.layers = 16;
    pelt::vector<pelt::fur_layer> layers;
    ASSERT_TRUE(pelt::make_fur_layers(layers, so).ok());
    pelt::fur_texture_options o;
    o.strands = small_map();
    o.strands.width = 256;
    o.strands.height = 128;
    o.bare_regions = bare.data();
    o.bare_region_count = bare.size();
    o.layer_textures = true;
    auto t = pelt::make_fur_textures(skin, layers, o);
    ASSERT_TRUE(t.has_value()) << t.error().message();
    EXPECT_EQ(t->layers.size(), 16u);
    ASSERT_TRUE(t.has_value()) << t.error().message();
    ASSERT_EQ(t->mask.width, 256u);
    std::size_t zero = 0, strands_in_fur = 0;
    for (std::uint32_t y = 0; y < 128; ++y)
        for (std::uint32_t x = 0; x < 256; ++x) {
            const float mk = t->mask.at(x, y);
            ASSERT_GE(mk, 0.0f);
            ASSERT_LE(mk, 1.0f);
            if (mk == 0.0f) {
                ++zero;
                ASSERT_EQ(t->strand_map.at(x, y)[3], 0) << x << "," << y;
                for (const auto& l : t->layers) ASSERT_LT(l.at(x, y)[3], 255) << "strand texel on a bare region";
            } else if (mk == 1.0f) {
                strands_in_fur += t->strand_map.at(x, y)[3] > 0;
            }
        }
    // The cap (v < acos(0.7)/pi ~ 0.25 of the rows) is bare; the middle is furry.
    EXPECT_GT(zero, std::size_t(256 * 128 * 0.15));
    EXPECT_GT(strands_in_fur, std::size_t(256 * 128 * 0.1));
    EXPECT_EQ(t->mask.at(128, 2), 0.0f);
    EXPECT_EQ(t->mask.at(128, 64), 1.0f);

    // A painted mask overrides the regions: left half bare.
    pelt::image_f32 painted;
    ASSERT_TRUE(pelt::resize_image(painted, 8, 8, 1, 1.0f).ok());
    for (std::uint32_t y = 0; y < 8; ++y)
        for (std::uint32_t x = 0; x < 4; ++x) painted.at(x, y) = 0.0f;
    o.painted_mask = &painted;
    auto p = pelt::make_fur_textures(skin, layers, o);
    ASSERT_TRUE(p.has_value());
    EXPECT_TRUE(p->mask.empty());
    std::size_t right = 0;
    for (std::uint32_t y = 0; y < 128; ++y)
        for (std::uint32_t x = 0; x < 256; ++x) {
            if (x < 128) {
                ASSERT_EQ(p->strand_map.at(x, y)[3], 0);
            } else {
                right += p->strand_map.at(x, y)[3] > 0;
            }
        }
    EXPECT_GT(right, 0u);
}

TEST(fur_opacity, bad_input_gets_clear_errors) {
    pelt::strand_map_options o = small_map();
    o.width = 20000;
    auto r = pelt::make_strand_map(o);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::out_of_memory);
    EXPECT_NE(std::string(r.error().message()).find("limit"), std::string::npos);
    o = small_map();
    o.max_size = 64;
    EXPECT_EQ(pelt::make_strand_map(o).error().code(), pelt::errc::out_of_memory);
    o = small_map();
    o.height = 0;
    EXPECT_EQ(pelt::make_strand_map(o).error().code(), pelt::errc::invalid_argument);
    o = small_map();
    o.overcoat.density = -1;
    EXPECT_EQ(pelt::make_strand_map(o).error().code(), pelt::errc::invalid_argument);
    o = small_map();
    o.overcoat.radius = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(pelt::make_strand_map(o).error().code(), pelt::errc::invalid_argument);
    o = small_map();
    o.undercoat.taper = 1.0f;
    EXPECT_EQ(pelt::make_strand_map(o).error().code(), pelt::errc::invalid_argument);
    o = small_map();
    o.overcoat.density = o.undercoat.density = 0;
    EXPECT_EQ(pelt::make_strand_map(o).error().code(), pelt::errc::degenerate_input);
    o = small_map();
    o.overcoat.density = 1e6f;
    EXPECT_EQ(pelt::make_strand_map(o).error().code(), pelt::errc::out_of_memory);

    pelt::mesh skin = pelt_test::fur_grid(4);
    skin.uvs.clear();
    pelt::fur_mask_options mo;
    mo.width = mo.height = 32;
    auto mask = pelt::rasterize_fur_mask(skin, mo);
    ASSERT_FALSE(mask.has_value());
    EXPECT_EQ(mask.error().code(), pelt::errc::invalid_mesh);
    EXPECT_NE(std::string(mask.error().message()).find("UV"), std::string::npos);
    skin = pelt_test::fur_grid(4);
    skin.uvs[3].x = std::numeric_limits<float>::infinity();
    EXPECT_EQ(pelt::rasterize_fur_mask(skin, mo).error().code(), pelt::errc::invalid_mesh);
    skin = pelt_test::fur_grid(4);
    mo.width = 100000;
    EXPECT_EQ(pelt::rasterize_fur_mask(skin, mo).error().code(), pelt::errc::out_of_memory);
    mo.width = 32;
    skin.regions.assign(3, 0);  // wrong count
    EXPECT_EQ(pelt::rasterize_fur_mask(skin, mo).error().code(), pelt::errc::invalid_argument);

    auto m = pelt::make_strand_map(small_map());
    ASSERT_TRUE(m.has_value());
    pelt::vector<pelt::image_rgba8> tex;
    pelt::vector<pelt::fur_layer> none;
    EXPECT_EQ(pelt::make_layer_textures(tex, *m, none).code(), pelt::errc::invalid_argument);
    pelt::shell_options so;
    pelt::vector<pelt::fur_layer> layers;
    ASSERT_TRUE(pelt::make_fur_layers(layers, so).ok());
    pelt::layer_texture_options lo;
    lo.max_total_bytes = 1000;
    EXPECT_EQ(pelt::make_layer_textures(tex, *m, layers, lo).code(), pelt::errc::out_of_memory);
    std::swap(layers[0], layers[1]);
    EXPECT_EQ(pelt::make_layer_textures(tex, *m, layers).code(), pelt::errc::invalid_argument);
    pelt::image_f32 empty_mask;
    EXPECT_EQ(pelt::apply_fur_mask(*m, empty_mask).code(), pelt::errc::invalid_argument);
}

TEST(fur_opacity, threshold_byte_matches_the_float_test) {
    for (int k = 0; k <= 1000; ++k) {
        const float t = float(k) / 1000.0f;
        const unsigned b = pelt::fur_threshold_byte(t);
        for (unsigned a = 0; a < 256; ++a) ASSERT_EQ(a >= b, float(a) / 255.0f >= t) << t << " " << a;
    }
}

namespace {
// A "job system" that runs chunks in reverse order: results must not depend on it.
void reverse_jobs(void*, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
    for (std::size_t c = chunks; c-- > 0;) task(data, c);
}
}  // namespace

TEST(fur_opacity, results_do_not_depend_on_the_job_system) {
    pelt::context jobs;
    jobs.jobs.parallel_for = &reverse_jobs;
    pelt::mesh skin = pelt_test::fur_sphere(32, 16);
    skin.regions.assign(skin.vertex_count(), 0);
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        if (skin.positions[v].y > 0.7f) skin.regions[v] = 1;
    const pelt::region_id bare[] = {1};
    pelt::shell_options so;
    so.layers = 12;
    pelt::vector<pelt::fur_layer> layers;
    ASSERT_TRUE(pelt::make_fur_layers(layers, so).ok());
    pelt::fur_texture_options o;
    o.strands.width = 200;
    o.strands.height = 700;  // five bands: the odd-tail phase runs too
    o.strands.overcoat.radius = 20.0f;  // wide splats cross band boundaries
    o.bare_regions = bare;
    o.bare_region_count = 1;
    o.layer_textures = true;
    auto a = pelt::make_fur_textures(skin, layers, o);
    auto b = pelt::make_fur_textures(skin, layers, o, jobs);
    ASSERT_TRUE(a.has_value() && b.has_value());
    EXPECT_TRUE(a->strand_map.pixels == b->strand_map.pixels);
    EXPECT_TRUE(a->mask.pixels == b->mask.pixels);
    ASSERT_EQ(a->layers.size(), b->layers.size());
    for (std::size_t i = 0; i < a->layers.size(); ++i) EXPECT_TRUE(a->layers[i].pixels == b->layers[i].pixels) << i;
    // Regenerating into the same buffers gives the same bytes.
    ASSERT_TRUE(pelt::update_fur_textures(*b, pelt::view_of(skin), skin.regions.data(), skin.regions.size(), layers, o,
                                          jobs).ok());
    for (std::size_t i = 0; i < a->layers.size(); ++i) EXPECT_TRUE(a->layers[i].pixels == b->layers[i].pixels) << i;
}

// ---------------------------------------------------------------------------
// Strands rooted on the surface

namespace {

// The fur_grid plane (n x n quads over [0,1]^2) laid out on a 256 x 256
// texture as one chart (gap 0) or cut at x = 0.5 into two charts, the right
// one moved `gap_texels` to the right (its seam vertices duplicated). Both
// layouts list the same triangles in the same order.
pelt::mesh seam_plane(int n, int gap_texels) {
    const float s = 0.75f, o = 1.0f / 16.0f, gap = float(gap_texels) / 256.0f;
    pelt::mesh m;
    auto vertex = [&](int x, int y, bool right) {
        m.positions.push_back({float(x) / n, float(y) / n, 0.0f});
        m.normals.push_back({0.0f, 0.0f, 1.0f});
        m.uvs.push_back({o + s * float(x) / n + (right ? gap : 0.0f), o + s * float(y) / n});
        return std::uint32_t(m.positions.size() - 1);
    };
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const bool right = 2 * x >= n;
            const std::uint32_t a = vertex(x, y, right), b = vertex(x + 1, y, right), c = vertex(x + 1, y + 1, right),
                                d = vertex(x, y + 1, right);
            m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
        }
    return m;
}

pelt::strand_map_options surface_map(std::uint64_t seed = 5) {
    pelt::strand_map_options o = small_map(seed);
    o.width = o.height = 256;
    o.overcoat.radius = 3.0f;  // strands several texels wide: many straddle the seam
    o.undercoat.radius = 1.5f;
    return o;
}

}  // namespace

TEST(fur_surface_strands, roots_follow_triangle_area_and_the_seed) {
    pelt::mesh plane = seam_plane(8, 0);
    // Stretch the top row of quads 3x: its triangles hold 3x the strands.
    for (auto& p : plane.positions)
        if (p.y > 0.99f) p.y = 1.0f + 2.0f / 8.0f;
    const pelt::strand_map_options o = surface_map();
    const double scale = pelt::surface_texel_scale(pelt::view_of(plane), 256, 256);
    ASSERT_GT(scale, 0.0);
    pelt::vector<pelt::surface_strand> a, b, c;
    ASSERT_TRUE(pelt::make_surface_strands(a, pelt::view_of(plane), o, scale).ok());
    ASSERT_TRUE(pelt::make_surface_strands(b, pelt::view_of(plane), o, scale).ok());
    ASSERT_TRUE(pelt::make_surface_strands(c, pelt::view_of(plane), surface_map(6), scale).ok());
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].root, b[i].root);
        EXPECT_EQ(a[i].height, b[i].height);
    }
    bool differ = a.size() != c.size();
    for (std::size_t i = 0; !differ && i < a.size(); ++i) differ = a[i].root != c[i].root;
    EXPECT_TRUE(differ);
    // Per triangle and coat: floor or ceil of density x texel area; every root inside its triangle.
    std::vector<std::size_t> count(plane.triangle_count() * 2, 0);
    for (const auto& s : a) {
        ASSERT_LT(s.triangle, plane.triangle_count());
        ++count[2 * s.triangle + s.coat];
        const glm::uvec3 f = plane.triangle(s.triangle);
        const glm::vec3 p0 = plane.positions[f.x], e1 = plane.positions[f.y] - p0, e2 = plane.positions[f.z] - p0;
        const glm::vec3 n = glm::cross(e1, e2);
        const glm::vec3 d = s.root - p0;
        const float w1 = glm::dot(glm::cross(d, e2), n) / glm::dot(n, n), w2 = glm::dot(glm::cross(e1, d), n) / glm::dot(n, n);
        EXPECT_GE(w1, -1e-5f);
        EXPECT_GE(w2, -1e-5f);
        EXPECT_LE(w1 + w2, 1.0f + 1e-5f);
        EXPECT_NEAR(s.normal.z, 1.0f, 1e-5f);
        EXPECT_FLOAT_EQ(s.radius, float((s.coat ? o.overcoat.radius : o.undercoat.radius) / scale));
    }
    for (std::size_t t = 0; t < plane.triangle_count(); ++t) {
        const glm::uvec3 f = plane.triangle(t);
        const double area = 0.5 * double(glm::length(glm::cross(plane.positions[f.y] - plane.positions[f.x],
                                                                 plane.positions[f.z] - plane.positions[f.x])));
        for (int k = 0; k < 2; ++k) {
            const double e = double(k ? o.overcoat.density : o.undercoat.density) * area * scale * scale;
            EXPECT_GE(double(count[2 * t + k]), std::floor(e)) << t;
            EXPECT_LE(double(count[2 * t + k]), std::floor(e) + 1.0) << t;
        }
    }
}

TEST(fur_surface_strands, map_is_the_tallest_strand_at_each_texels_surface_point) {
    pelt::mesh skin = pelt_test::fur_sphere(24, 12);
    pelt::strand_map_options o = surface_map();
    o.width = o.height = 128;
    const pelt::mesh_view v = pelt::view_of(skin);
    pelt::image_rgba8 map;
    ASSERT_TRUE(pelt::make_surface_strand_map(map, v, o, 2).ok());
    const double scale = pelt::surface_texel_scale(v, o.width, o.height);
    pelt::vector<pelt::surface_strand> strands;
    ASSERT_TRUE(pelt::make_surface_strands(strands, v, o, scale).ok());
    pelt::texel_map tm;
    ASSERT_TRUE(pelt::build_texel_map(tm, v, o.width, o.height, 2).ok());
    std::size_t mapped = 0, shown = 0;
    for (std::uint32_t y = 0; y < o.height; ++y)
        for (std::uint32_t x = 0; x < o.width; ++x) {
            const std::size_t k = tm.index(x, y);
            const std::uint8_t* p = map.at(x, y);
            if (tm.triangle[k] == pelt::texel_map::none) {
                EXPECT_EQ(p[3], 0) << x << "," << y;
                continue;
            }
            ++mapped;
            const glm::uvec3 f = skin.triangle(tm.triangle[k]);
            const glm::vec3 nq = glm::normalize(
                glm::cross(skin.positions[f.y] - skin.positions[f.x], skin.positions[f.z] - skin.positions[f.x]));
            const glm::vec3 q = tm.position(v, k);
            // Brute force over every strand, in list order (ties: first), with
            // the cone profile tabulated as documented (1024 steps over (d/R)^2).
            unsigned best = 0;
            std::size_t who = 0;
            for (std::size_t i = 0; i < strands.size(); ++i) {
                const auto& s = strands[i];
                const glm::vec3 d = q - s.root;
                const float d2 = glm::dot(d, d);
                if (d2 > s.radius * s.radius || glm::dot(nq, s.normal) < 0.0f) continue;
                const float taper = s.coat ? o.overcoat.taper : o.undercoat.taper;
                const int li = std::min(1024, int(d2 * (1024.0f / (s.radius * s.radius))));
                const float h = std::min(1.0f, (1.0f - std::sqrt(float(li) / 1024.0f)) / taper);
                const unsigned a = unsigned(std::min(255.0f, s.height * 255.0f * h + 0.5f));
                if (a > best) {
                    best = a;
                    who = i;
                }
            }
            EXPECT_EQ(unsigned(p[3]), best) << x << "," << y;
            if (best > 0) {
                EXPECT_EQ(p[0], strands[who].color[0]) << x << "," << y;
                EXPECT_EQ(p[2], strands[who].color[2]) << x << "," << y;
            }
            shown += p[3] > 0;
        }
    EXPECT_GT(mapped, std::size_t(o.width) * o.height / 2);
    EXPECT_GT(shown, mapped / 2);
}

TEST(fur_surface_strands, strands_cross_a_uv_seam_unchanged) {
    const pelt::strand_map_options o = surface_map();
    const pelt::mesh one = seam_plane(16, 0), two = seam_plane(16, 32);
    pelt::image_rgba8 a, b;
    ASSERT_TRUE(pelt::make_surface_strand_map(a, pelt::view_of(one), o, 0).ok());
    ASSERT_TRUE(pelt::make_surface_strand_map(b, pelt::view_of(two), o, 0).ok());
    // Left chart: texels 16..111; right chart: texels 112..207 in `one`, 144..239 in `two`.
    std::size_t compared = 0, equal = 0, seam_strands = 0;
    for (std::uint32_t y = 16; y < 208; ++y)
        for (std::uint32_t x = 16; x < 208; ++x) {
            const std::uint32_t xb = x < 112 ? x : x + 32;
            ++compared;
            equal += std::memcmp(a.at(x, y), b.at(xb, y), 4) == 0;
            seam_strands += (x == 111 || x == 112) && a.at(x, y)[3] > 0;
        }
    EXPECT_EQ(equal, compared);
    EXPECT_GT(seam_strands, 100u);
    // Between the charts, nothing.
    for (std::uint32_t y = 0; y < 256; ++y)
        for (std::uint32_t x = 113; x < 143; ++x) EXPECT_EQ(b.at(x, y)[3], 0) << x << "," << y;
    // A strand map tiled in texture space is cut at the seam: the two layouts differ there.
    pelt::strand_map_options tiled = o;
    auto t = pelt::make_strand_map(tiled);
    ASSERT_TRUE(t.has_value());
    std::size_t tiled_equal = 0;
    for (std::uint32_t y = 16; y < 208; ++y)
        for (std::uint32_t x = 112; x < 120; ++x) tiled_equal += std::memcmp(t->at(x, y), t->at(x + 32, y), 4) == 0;
    EXPECT_LT(tiled_equal, 192u * 8u / 2u);
}

TEST(fur_surface_strands, bad_input_gets_clear_errors) {
    pelt::image_rgba8 map;
    pelt::mesh plane = seam_plane(4, 0);
    pelt::mesh no_uvs = plane;
    no_uvs.uvs.clear();
    pelt::status s = pelt::make_surface_strand_map(map, pelt::view_of(no_uvs), surface_map());
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("UV"), std::string::npos) << s.message();
    pelt::mesh flat = plane;
    for (auto& p : flat.positions) p = glm::vec3(0.0f);
    s = pelt::make_surface_strand_map(map, pelt::view_of(flat), surface_map());
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.code(), pelt::errc::degenerate_input);
    pelt::strand_map_options dense = surface_map();
    dense.max_strands = 100;
    s = pelt::make_surface_strand_map(map, pelt::view_of(plane), dense);
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.code(), pelt::errc::out_of_memory);
    pelt::strand_map_options bad = surface_map();
    bad.overcoat.radius = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(pelt::make_surface_strand_map(map, pelt::view_of(plane), bad).ok());
    pelt::mesh nan = plane;
    nan.positions[3].x = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(pelt::make_surface_strand_map(map, pelt::view_of(nan), surface_map()).ok());
    pelt::vector<pelt::surface_strand> strands;
    EXPECT_FALSE(pelt::make_surface_strands(strands, pelt::view_of(plane), surface_map(), 0.0).ok());
}

TEST(fur_surface_strands, results_do_not_depend_on_the_job_system) {
    pelt::context jobs;
    jobs.jobs.parallel_for = &reverse_jobs;
    pelt::mesh skin = pelt_test::fur_sphere(32, 16);
    pelt::shell_options so;
    so.layers = 8;
    pelt::vector<pelt::fur_layer> layers;
    ASSERT_TRUE(pelt::make_fur_layers(layers, so).ok());
    pelt::fur_texture_options o;
    o.strands = surface_map();
    o.strands.base_height = 0.1f;
    o.surface_strands = true;
    auto a = pelt::make_fur_textures(skin, layers, o);
    auto b = pelt::make_fur_textures(skin, layers, o, jobs);
    ASSERT_TRUE(a.has_value() && b.has_value());
    EXPECT_TRUE(a->strand_map.pixels == b->strand_map.pixels);
    EXPECT_GT(pelt::fur_coverage(a->strand_map, 0.05f), 0.3);
}
