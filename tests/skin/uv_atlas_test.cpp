#include <gtest/gtest.h>

#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/skin/bottom_up.hpp"
#include "pelt/skin/uv_atlas.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr float pi = 3.14159265358979f;

// A flat disc of radius 1 in the z = 0 plane: rings x sectors, centre vertex 0.
pelt::mesh disc(int rings, int sectors) {
    pelt::mesh m;
    m.positions.push_back({0, 0, 0});
    for (int r = 1; r <= rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            const float a = 2.0f * pi * (float(s) + 0.5f * float(r % 2)) / float(sectors), rad = float(r) / float(rings);
            m.positions.push_back({rad * std::cos(a), rad * std::sin(a), 0.0f});
        }
    auto at = [&](int r, int s) { return std::uint32_t(r == 0 ? 0 : 1 + (r - 1) * sectors + ((s % sectors) + sectors) % sectors); };
    for (int s = 0; s < sectors; ++s) m.indices.insert(m.indices.end(), {at(0, 0), at(1, s), at(1, s + 1)});
    for (int r = 1; r < rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            const int o = r % 2;  // odd rings are turned by half a sector
            m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s - 1 + o), at(r + 1, s + o)});
            m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s + o), at(r, s + 1)});
        }
    return m;
}

// An open cylinder (a tube) of radius 1 and height h along z: no chart of it
// is a plane disc until it is cut open; every piece is developable.
pelt::mesh tube(int rings, int sectors, float h) {
    pelt::mesh m;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            const float a = 2.0f * pi * float(s) / float(sectors);
            m.positions.push_back({std::cos(a), std::sin(a), h * float(r) / float(rings)});
        }
    auto at = [&](int r, int s) { return std::uint32_t(r * sectors + (s % sectors)); };
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            m.indices.insert(m.indices.end(), {at(r, s), at(r, s + 1), at(r + 1, s + 1)});
            m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s + 1), at(r + 1, s)});
        }
    return m;
}

// A closed sphere: a mesh with no boundary must be cut to be laid out.
pelt::mesh sphere(int rings, int sectors) {
    pelt::mesh m;
    m.positions.push_back({0, 0, 1});
    for (int r = 1; r < rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            const float t = pi * float(r) / float(rings), a = 2.0f * pi * float(s) / float(sectors);
            m.positions.push_back({std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)});
        }
    m.positions.push_back({0, 0, -1});
    const std::uint32_t south = std::uint32_t(m.positions.size() - 1);
    auto at = [&](int r, int s) { return std::uint32_t(1 + (r - 1) * sectors + (s % sectors)); };
    for (int s = 0; s < sectors; ++s) m.indices.insert(m.indices.end(), {0u, at(1, s), at(1, s + 1)});
    for (int r = 1; r + 1 < rings; ++r)
        for (int s = 0; s < sectors; ++s) {
            m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s), at(r + 1, s + 1)});
            m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s + 1), at(r, s + 1)});
        }
    for (int s = 0; s < sectors; ++s) m.indices.insert(m.indices.end(), {at(rings - 1, s), south, at(rings - 1, s + 1)});
    return m;
}

// Rasterize every triangle's UV image at texel centres: per texel the chart
// that covers it (-1 none, -2 two triangles overlap inside).
struct raster {
    int size = 0;
    std::vector<int> owner;
    std::size_t covered = 0, overlapped = 0;
};

raster rasterize(const pelt::uv_atlas& a, int size) {
    raster r;
    r.size = size;
    r.owner.assign(std::size_t(size) * size, -1);
    const pelt::mesh& m = a.mesh;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        glm::dvec2 p[3];
        for (int k = 0; k < 3; ++k) p[k] = glm::dvec2(m.uvs[m.indices[3 * t + std::size_t(k)]]) * double(size);
        const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
        if (!(std::fabs(area) > 1e-12)) continue;
        const double sg = area > 0 ? 1.0 : -1.0;
        const int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
        const int x1 = std::min(size - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
        const int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
        const int y1 = std::min(size - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const glm::dvec2 c(x + 0.5, y + 0.5);
                double w[3];
                bool in = true;
                for (int k = 0; k < 3; ++k) {
                    const glm::dvec2 u = p[(k + 1) % 3], v = p[(k + 2) % 3];
                    w[k] = sg * ((v.x - u.x) * (c.y - u.y) - (v.y - u.y) * (c.x - u.x));
                    in = in && w[k] >= 0.0;
                }
                if (!in) continue;
                const bool strict = w[0] > 1e-9 && w[1] > 1e-9 && w[2] > 1e-9;
                int& o = r.owner[std::size_t(y) * size + std::size_t(x)];
                if (o == -1) {
                    o = int(a.chart_of_triangle[t]);
                    ++r.covered;
                } else if (strict && o >= 0) {
                    o = -2;
                    ++r.overlapped;
                }
            }
    }
    return r;
}

double area_ratio(const pelt::uv_atlas& a, std::size_t t) {
    const pelt::mesh& m = a.mesh;
    const glm::dvec3 p0(m.positions[m.indices[3 * t]]), p1(m.positions[m.indices[3 * t + 1]]),
        p2(m.positions[m.indices[3 * t + 2]]);
    const glm::dvec2 q0(m.uvs[m.indices[3 * t]]), q1(m.uvs[m.indices[3 * t + 1]]), q2(m.uvs[m.indices[3 * t + 2]]);
    const double a3 = 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
    const double a2 = 0.5 * std::fabs((q1.x - q0.x) * (q2.y - q0.y) - (q1.y - q0.y) * (q2.x - q0.x));
    return a2 / a3;
}

void expect_valid_layout(const pelt::mesh& welded, const pelt::uv_atlas& a, std::uint32_t padding) {
    const pelt::mesh& m = a.mesh;
    ASSERT_EQ(m.triangle_count(), welded.triangle_count());
    ASSERT_EQ(a.welded_vertex.size(), m.vertex_count());
    ASSERT_EQ(m.uvs.size(), m.vertex_count());
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const glm::vec2 uv = m.uvs[v];
        ASSERT_TRUE(std::isfinite(uv.x) && std::isfinite(uv.y));
        ASSERT_TRUE(uv.x >= 0.0f && uv.x <= 1.0f && uv.y >= 0.0f && uv.y <= 1.0f) << v;
        ASSERT_LT(a.welded_vertex[v], welded.vertex_count());
        if (v < welded.vertex_count()) {
            EXPECT_EQ(a.welded_vertex[v], v);
        }
        EXPECT_EQ(m.positions[v], welded.positions[a.welded_vertex[v]]);
    }
    // Same triangles as the welded mesh, through the map.
    for (std::size_t i = 0; i < m.indices.size(); ++i) ASSERT_EQ(a.welded_vertex[m.indices[i]], welded.indices[i]);
    // A vertex belongs to one chart only (seams are split).
    std::vector<std::uint32_t> chart(m.vertex_count(), 0xFFFFFFFFu);
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            std::uint32_t& c = chart[m.indices[3 * t + std::size_t(k)]];
            if (c == 0xFFFFFFFFu) c = a.chart_of_triangle[t];
            EXPECT_EQ(c, a.chart_of_triangle[t]);
        }
    // Charts do not overlap, and texels of different charts are more than
    // `padding` texels apart (Chebyshev).
    const int size = 512;  // the options' texture size
    const raster r = rasterize(a, size);
    EXPECT_EQ(r.overlapped, 0u);
    const int reach = int(padding);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const int o = r.owner[std::size_t(y) * size + std::size_t(x)];
            if (o < 0) continue;
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dx = -reach; dx <= reach; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx < 0 || yy < 0 || xx >= size || yy >= size) continue;
                    const int p = r.owner[std::size_t(yy) * size + std::size_t(xx)];
                    ASSERT_FALSE(p >= 0 && p != o) << "charts " << o << " and " << p << " touch at " << x << "," << y;
                }
        }
}

TEST(UvAtlas, FlatDiscIsOneUndistortedChart) {
    const pelt::mesh m = disc(12, 40);
    pelt::uv_atlas_options o;
    auto a = pelt::build_uv_atlas(m, o);
    ASSERT_TRUE(a.has_value()) << a.error().message();
    EXPECT_EQ(a->report.charts, 1u);
    EXPECT_EQ(a->mesh.vertex_count(), m.vertex_count());  // no seam
    EXPECT_EQ(a->report.folded_triangles, 0u);
    // A plane region maps isometrically: every triangle keeps its shape and the
    // area scale is the same everywhere (bound: 1% on the spread, 2% stretch).
    EXPECT_LT(a->report.area_spread, 1.01);
    EXPECT_LT(a->charts[0].max_stretch, 1.02f);
    // Distances in UV are distances on the disc times one scale.
    const double s = std::sqrt(area_ratio(*a, 0));
    for (std::size_t v = 1; v < m.vertex_count(); v += 37) {
        const double d3 = glm::length(glm::dvec3(m.positions[v] - m.positions[0]));
        const double d2 = glm::length(glm::dvec2(a->mesh.uvs[v] - a->mesh.uvs[0]));
        EXPECT_NEAR(d2, d3 * s, 0.01 * d3 * s);
    }
    // A disc fills at most pi/4 of its square; the layout gets most of that.
    EXPECT_GT(a->report.coverage, 0.55);
    expect_valid_layout(m, *a, o.padding);
}

TEST(UvAtlas, TubeIsCutOpenAndDevelopedWithoutDistortion) {
    const pelt::mesh m = tube(16, 48, 2.0f);
    pelt::uv_atlas_options o;
    auto a = pelt::build_uv_atlas(m, o);
    ASSERT_TRUE(a.has_value()) << a.error().message();
    // An annulus cannot be one chart: the tube is cut, and seams are split.
    EXPECT_GE(a->report.charts, 2u);
    EXPECT_GT(a->mesh.vertex_count(), m.vertex_count());
    // A cylinder is developable: each piece flattens with (almost) no area change.
    EXPECT_LT(a->report.area_spread, 1.1);
    for (const pelt::uv_chart_info& c : a->charts) {
        EXPECT_LT(c.area_spread, 1.1f);
        EXPECT_LT(c.max_stretch, 1.3f);
        EXPECT_EQ(c.folded, 0u);
    }
    expect_valid_layout(m, *a, o.padding);
}

TEST(UvAtlas, ClosedSphereIsCutUntilEachChartIsMild) {
    const pelt::mesh m = sphere(24, 48);
    pelt::uv_atlas_options o;
    auto a = pelt::build_uv_atlas(m, o);
    ASSERT_TRUE(a.has_value()) << a.error().message();
    EXPECT_GE(a->report.charts, 2u);
    for (const pelt::uv_chart_info& c : a->charts) {
        EXPECT_LE(c.area_spread, o.max_area_spread);
        EXPECT_EQ(c.folded, 0u);
    }
    EXPECT_LE(a->report.area_spread, 2.0);
    expect_valid_layout(m, *a, o.padding);
}

TEST(UvAtlas, BuiltInCreatureSkin) {
    pelt::creature_params p;
    auto an = pelt::make_builtin_creature(p);
    ASSERT_TRUE(an.has_value());
    auto skin = pelt::build_skin(*an, pelt::builtin_creature_recipe(p));
    ASSERT_TRUE(skin.has_value()) << skin.error().message();
    std::vector<pelt::region_id> hidden;
    for (const char* n : {"eye.L", "eye.R", "mouth", "neck.lower"}) hidden.push_back(skin->find_region(n));
    pelt::uv_atlas_options o;
    o.hidden_regions = hidden.data();
    o.hidden_region_count = hidden.size();
    auto a = pelt::build_uv_atlas(skin->mesh, o);
    ASSERT_TRUE(a.has_value()) << a.error().message();
    const pelt::uv_atlas_report& r = a->report;
    // The exported skin (fitted by the warm towel) is held to >= 65% by the
    // pelt-creature example test; the unfitted skin is checked here.
    EXPECT_GT(r.coverage, 0.55);
    EXPECT_LE(r.area_spread, 2.0);
    EXPECT_EQ(r.folded_triangles, 0u);
    // The report's numbers are what the mesh says.
    std::vector<double> ratio;
    for (std::size_t t = 0; t < a->mesh.triangle_count(); ++t) ratio.push_back(area_ratio(*a, t));
    std::sort(ratio.begin(), ratio.end());
    const double spread = ratio[std::size_t(0.95 * double(ratio.size() - 1) + 0.5)] / ratio[std::size_t(0.05 * double(ratio.size() - 1) + 0.5)];
    EXPECT_NEAR(spread, r.area_spread, 1e-3 * spread);
    const raster ras = rasterize(*a, 512);
    EXPECT_NEAR(double(ras.covered) / (512.0 * 512.0), r.coverage, 0.01);
    // Regions and normals follow the welded vertex.
    for (std::size_t v = 0; v < a->mesh.vertex_count(); ++v) {
        EXPECT_EQ(a->mesh.regions[v], skin->mesh.regions[a->welded_vertex[v]]);
        EXPECT_EQ(a->mesh.normals[v], skin->mesh.normals[a->welded_vertex[v]]);
    }
    expect_valid_layout(skin->mesh, *a, o.padding);
    // Deterministic.
    auto b = pelt::build_uv_atlas(skin->mesh, o);
    ASSERT_TRUE(b.has_value());
    ASSERT_EQ(b->mesh.uvs.size(), a->mesh.uvs.size());
    for (std::size_t v = 0; v < a->mesh.uvs.size(); ++v) ASSERT_EQ(a->mesh.uvs[v], b->mesh.uvs[v]);
}

TEST(UvAtlas, BadInputIsAnError) {
    pelt::mesh empty;
    EXPECT_FALSE(pelt::build_uv_atlas(empty).has_value());
    pelt::mesh nan = disc(3, 8);
    nan.positions[2].x = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(pelt::build_uv_atlas(nan).error().code(), pelt::errc::invalid_mesh);
    pelt::mesh bad_index = disc(3, 8);
    bad_index.indices[4] = 999;
    EXPECT_EQ(pelt::build_uv_atlas(bad_index).error().code(), pelt::errc::invalid_mesh);
    pelt::mesh flat;  // all triangles of zero area
    flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    flat.indices = {0, 1, 2};
    EXPECT_EQ(pelt::build_uv_atlas(flat).error().code(), pelt::errc::degenerate_input);
    const pelt::mesh d = disc(3, 8);
    pelt::uv_atlas_options o;
    o.texture_size = 8;
    EXPECT_EQ(pelt::build_uv_atlas(d, o).error().code(), pelt::errc::invalid_argument);
    o = {};
    o.padding = 200;
    EXPECT_EQ(pelt::build_uv_atlas(d, o).error().code(), pelt::errc::invalid_argument);
    o = {};
    o.max_area_spread = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(pelt::build_uv_atlas(d, o).error().code(), pelt::errc::invalid_argument);
    o = {};
    o.hidden_region_count = 2;
    EXPECT_EQ(pelt::build_uv_atlas(d, o).error().code(), pelt::errc::invalid_argument);
    o = {};
    o.view_forward.x = std::numeric_limits<float>::infinity();
    EXPECT_EQ(pelt::build_uv_atlas(d, o).error().code(), pelt::errc::invalid_argument);
    // A closed surface that may not be cut cannot be laid out.
    o = {};
    o.max_charts = 1;
    EXPECT_EQ(pelt::build_uv_atlas(sphere(8, 12), o).error().code(), pelt::errc::degenerate_input);
}

}  // namespace
