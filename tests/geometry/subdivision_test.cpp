#include <gtest/gtest.h>

#include "pelt/geometry/subdivision.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>

namespace {

pelt::mesh tetrahedron() {
    pelt::mesh m;
    m.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    m.indices = {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2};
    return m;
}

pelt::mesh icosahedron() {
    pelt::mesh m;
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    const glm::vec3 p[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                             {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (const glm::vec3& q : p) m.positions.push_back(glm::normalize(q));
    m.indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    return m;
}

// A regular hexagonal fan (6 triangles around a centre), boundary in z = 0,
// centre lifted.
pelt::mesh fan(float lift) {
    pelt::mesh m;
    m.positions.push_back({0, 0, lift});
    for (int k = 0; k < 6; ++k) {
        const float a = float(k) * 3.14159265f / 3.0f;
        m.positions.push_back({std::cos(a), std::sin(a), 0.0f});
    }
    for (std::uint32_t k = 0; k < 6; ++k) {
        m.indices.push_back(0);
        m.indices.push_back(1 + k);
        m.indices.push_back(1 + (k + 1) % 6);
    }
    return m;
}

TEST(LoopSubdivision, CountsPerLevel) {
    const pelt::mesh ico = icosahedron();
    std::size_t v = 12, e = 30, f = 20;
    for (int l = 1; l <= 4; ++l) {
        auto s = pelt::loop_subdivider::build(ico, l);
        ASSERT_TRUE(s.has_value()) << s.error().message();
        const std::size_t v2 = v + e, f2 = 4 * f, e2 = 2 * e + 3 * f;
        v = v2, f = f2, e = e2;
        EXPECT_EQ(s->vertex_count(), v);
        EXPECT_EQ(s->triangle_count(), f);
        pelt::mesh out;
        out.positions.resize(s->vertex_count());
        ASSERT_TRUE(s->evaluate(out.positions.data(), ico.positions.data()).ok());
        out.indices = s->indices();
        auto topo = pelt::analyze_topology(pelt::view_of(out));
        ASSERT_TRUE(topo.has_value());
        EXPECT_TRUE(topo->manifold());
        EXPECT_TRUE(topo->oriented());
        EXPECT_TRUE(topo->closed());
        EXPECT_EQ(topo->edges, e);
        EXPECT_EQ(topo->euler_characteristic, 2);
    }
}

TEST(LoopSubdivision, TetrahedronConvergesToKnownLimit) {
    // Regular tetrahedron centred at the origin: valence 3, beta = 3/16,
    // chi = 1/5, and the neighbours sum to -v, so the limit of v is v / 5.
    const pelt::mesh tet = tetrahedron();
    double prev_err = 1e9;
    for (int l = 1; l <= 7; ++l) {
        auto s = pelt::loop_subdivider::build(tet, l);
        ASSERT_TRUE(s.has_value());
        pelt::vector<glm::vec3> out(s->vertex_count());
        ASSERT_TRUE(s->evaluate(out.data(), tet.positions.data()).ok());
        double err = 0.0;
        for (int i = 0; i < 4; ++i) err = std::max(err, double(glm::length(out[i] - tet.positions[i] / 5.0f)));
        EXPECT_LT(err, prev_err);
        prev_err = err;
        // The limit mask at any level gives the same limit point.
        pelt::vector<glm::vec3> lim(s->vertex_count());
        ASSERT_TRUE(s->limit(lim.data(), out.data()).ok());
        for (int i = 0; i < 4; ++i) EXPECT_NEAR(glm::length(lim[i] - tet.positions[i] / 5.0f), 0.0, 2e-6);
    }
    EXPECT_LT(prev_err, 1e-3);
}

TEST(LoopSubdivision, IcosahedronConvergesToKnownLimit) {
    // Valence 5, neighbours at cos(angle) = 1/sqrt(5) from each vertex on the
    // unit sphere: limit radius 1 - 5 chi + 5 chi / sqrt(5).
    const pelt::mesh ico = icosahedron();
    const double pi = 3.14159265358979323846;
    const double t = 0.375 + 0.25 * std::cos(2.0 * pi / 5.0);
    const double beta = (0.625 - t * t) / 5.0;
    const double chi = 1.0 / (5.0 + 3.0 / (8.0 * beta));
    const double r = 1.0 - 5.0 * chi + 5.0 * chi / std::sqrt(5.0);
    auto s = pelt::loop_subdivider::build(ico, 7);
    ASSERT_TRUE(s.has_value());
    pelt::vector<glm::vec3> out(s->vertex_count());
    ASSERT_TRUE(s->evaluate(out.data(), ico.positions.data()).ok());
    for (int i = 0; i < 12; ++i) {
        EXPECT_NEAR(glm::length(out[i]), r, 2e-3);
        EXPECT_NEAR(glm::dot(glm::normalize(out[i]), ico.positions[i]), 1.0, 1e-5);
    }
    pelt::vector<glm::vec3> lim(s->vertex_count());
    ASSERT_TRUE(s->limit(lim.data(), out.data()).ok());
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(glm::length(lim[i]), r, 1e-5);
}

TEST(LoopSubdivision, InteriorAndBoundaryMasks) {
    const pelt::mesh m = fan(0.5f);
    auto s = pelt::loop_subdivider::build(m, 1);
    ASSERT_TRUE(s.has_value());
    ASSERT_EQ(s->vertex_count(), 7u + 12u);
    pelt::vector<glm::vec3> out(s->vertex_count());
    ASSERT_TRUE(s->evaluate(out.data(), m.positions.data()).ok());
    // Centre: valence 6, beta = 1/16; ring sums to 0.
    EXPECT_NEAR(out[0].z, 0.5f * (1.0f - 6.0f / 16.0f), 1e-6f);
    // Boundary vertices: 1/8 3/4 1/8 of their boundary neighbours, never the centre.
    for (int k = 0; k < 6; ++k) {
        const glm::vec3 want = 0.75f * m.positions[1 + k] + 0.125f * (m.positions[1 + (k + 5) % 6] + m.positions[1 + (k + 1) % 6]);
        EXPECT_NEAR(glm::length(out[1 + k] - want), 0.0f, 1e-6f);
        EXPECT_EQ(out[1 + k].z, 0.0f);
    }
    // Edge points: spokes 3/8 3/8 1/8 1/8, rim edges midpoints.
    int rim = 0, spokes = 0;
    for (std::size_t v = 7; v < out.size(); ++v) {
        std::uint32_t a = 0, b = 0;
        s->parents(0, v, a, b);
        if (a == 0 || b == 0) {
            ++spokes;
            const std::uint32_t o = a == 0 ? b : a;
            const glm::vec3 want = 0.375f * (m.positions[0] + m.positions[o]) +
                                   0.125f * (m.positions[1 + (o - 1 + 5) % 6] + m.positions[1 + (o - 1 + 1) % 6]);
            EXPECT_NEAR(glm::length(out[v] - want), 0.0f, 1e-6f);
        } else {
            ++rim;
            EXPECT_NEAR(glm::length(out[v] - 0.5f * (m.positions[a] + m.positions[b])), 0.0f, 1e-6f);
        }
    }
    EXPECT_EQ(rim, 6);
    EXPECT_EQ(spokes, 6);
}

TEST(LoopSubdivision, BoundaryStaysOnItsCurveAndIgnoresTheInterior) {
    // Boundary in z = 0 stays there at every level, and depends only on the
    // boundary: lifting the centre does not move it.
    const pelt::mesh a = fan(0.2f), b = fan(3.0f);
    auto s = pelt::loop_subdivider::build(a, 3);
    ASSERT_TRUE(s.has_value());
    pelt::vector<glm::vec3> pa(s->vertex_count()), pb(s->vertex_count());
    ASSERT_TRUE(s->evaluate(pa.data(), a.positions.data()).ok());
    ASSERT_TRUE(s->evaluate(pb.data(), b.positions.data()).ok());
    pelt::mesh out;
    out.positions = pa;
    out.indices = s->indices();
    pelt::boundary_loops loops;
    auto topo = pelt::analyze_topology(pelt::view_of(out), &loops);
    ASSERT_TRUE(topo.has_value());
    ASSERT_EQ(loops.size(), 1u);
    EXPECT_EQ(loops.loop_size(0), 6u * 8u);
    for (std::size_t i = 0; i < loops.loop_size(0); ++i) {
        const std::uint32_t v = loops.loop(0)[i];
        EXPECT_EQ(pa[v].z, 0.0f);
        EXPECT_EQ(pa[v], pb[v]);
        EXPECT_LE(glm::length(pa[v]), 1.0f + 1e-6f);  // inside the convex rim
    }
}

TEST(LoopSubdivision, CreasesFollowTheCreaseRule) {
    // Icosahedron with a crease loop around vertex 0's ring.
    const pelt::mesh ico = icosahedron();
    const std::uint32_t ring[5] = {11, 5, 1, 7, 10};
    std::uint32_t creases[10];
    for (int k = 0; k < 5; ++k) creases[2 * k] = ring[k], creases[2 * k + 1] = ring[(k + 1) % 5];
    pelt::loop_options o;
    o.crease_edges = creases;
    o.crease_edge_count = 5;
    auto s = pelt::loop_subdivider::build(ico, 2, o);
    ASSERT_TRUE(s.has_value()) << s.error().message();
    auto s1 = pelt::loop_subdivider::build(ico, 1, o);
    ASSERT_TRUE(s1.has_value());
    pelt::vector<glm::vec3> out(s1->vertex_count());
    ASSERT_TRUE(s1->evaluate(out.data(), ico.positions.data()).ok());
    for (int k = 0; k < 5; ++k) {
        const glm::vec3 want = 0.75f * ico.positions[ring[k]] +
                               0.125f * (ico.positions[ring[(k + 4) % 5]] + ico.positions[ring[(k + 1) % 5]]);
        EXPECT_NEAR(glm::length(out[ring[k]] - want), 0.0f, 1e-6f);
    }
    std::uint32_t bad[2] = {0, 3};  // not an edge
    o.crease_edges = bad;
    o.crease_edge_count = 1;
    auto e = pelt::loop_subdivider::build(ico, 1, o);
    ASSERT_FALSE(e.has_value());
    EXPECT_NE(std::strstr(e.error().message(), "not an edge"), nullptr);
}

TEST(LoopSubdivision, EvaluateIsLinearAndRepeatable) {
    const pelt::mesh ico = icosahedron();
    auto s = pelt::loop_subdivider::build(ico, 3);
    ASSERT_TRUE(s.has_value());
    pelt::vector<glm::vec3> a(12), b(12), ab(12);
    for (int i = 0; i < 12; ++i) a[i] = ico.positions[i], b[i] = glm::vec3(float(i), 0.5f, -float(i)), ab[i] = a[i] + b[i];
    pelt::vector<glm::vec3> oa(s->vertex_count()), ob(s->vertex_count()), oab(s->vertex_count()), again(s->vertex_count());
    ASSERT_TRUE(s->evaluate(oa.data(), a.data()).ok());
    ASSERT_TRUE(s->evaluate(ob.data(), b.data()).ok());
    ASSERT_TRUE(s->evaluate(oab.data(), ab.data()).ok());
    ASSERT_TRUE(s->evaluate(again.data(), a.data()).ok());
    for (std::size_t v = 0; v < oa.size(); ++v) {
        EXPECT_NEAR(glm::length(oa[v] + ob[v] - oab[v]), 0.0f, 1e-4f);
        EXPECT_EQ(oa[v], again[v]);
    }
}

TEST(LoopSubdivision, OneShotCarriesUvsAndRegions) {
    pelt::mesh m = fan(0.3f);
    for (const glm::vec3& p : m.positions) m.uvs.push_back(glm::vec2(p.x, p.y) * 0.5f + 0.5f);
    m.regions = {0, 1, 1, 2, 2, 2, 1};
    m.normals.resize(m.positions.size());
    auto out = pelt::loop_subdivide(m, 2);
    ASSERT_TRUE(out.has_value()) << out.error().message();
    ASSERT_EQ(out->uvs.size(), out->positions.size());
    ASSERT_EQ(out->regions.size(), out->positions.size());
    ASSERT_EQ(out->normals.size(), out->positions.size());
    EXPECT_EQ(out->triangle_count(), 6u * 16u);
    // The fan's UVs are an affine image of x, y, and Loop stencils are affine
    // combinations: the relation holds exactly at every vertex.
    for (std::size_t v = 0; v < out->positions.size(); ++v)
        EXPECT_NEAR(glm::length(out->uvs[v] - (glm::vec2(out->positions[v].x, out->positions[v].y) * 0.5f + 0.5f)), 0.0f, 1e-5f);
    for (std::size_t v = 0; v < m.positions.size(); ++v) EXPECT_EQ(out->regions[v], m.regions[v]);
    for (pelt::region_id r : out->regions) EXPECT_LE(r, 2);
}

TEST(LoopSubdivision, BadInput) {
    pelt::mesh m = tetrahedron();
    EXPECT_FALSE(pelt::loop_subdivider::build(m, -1).has_value());
    EXPECT_FALSE(pelt::loop_subdivider::build(m, 9).has_value());
    pelt::loop_options o;
    o.max_triangles = 100;
    auto big = pelt::loop_subdivider::build(m, 3, o);
    ASSERT_FALSE(big.has_value());
    EXPECT_EQ(big.error().code(), pelt::errc::out_of_memory);
    m.indices[0] = 17;
    EXPECT_FALSE(pelt::loop_subdivider::build(m, 1).has_value());
    pelt::mesh empty;
    EXPECT_FALSE(pelt::loop_subdivide(empty, 2).has_value());
    // A non-manifold edge (three triangles on one edge) is a crease: its
    // edge point is the midpoint.
    pelt::mesh nm;
    nm.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    nm.indices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    auto s = pelt::loop_subdivider::build(nm, 1);
    ASSERT_TRUE(s.has_value());
    pelt::vector<glm::vec3> out(s->vertex_count());
    ASSERT_TRUE(s->evaluate(out.data(), nm.positions.data()).ok());
    EXPECT_NEAR(glm::length(out[5] - glm::vec3(0.5f, 0, 0)), 0.0f, 1e-6f);
}

}  // namespace
