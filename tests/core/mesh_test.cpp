#include "pelt/core/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

namespace {

pelt::mesh tetrahedron() {
    pelt::mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    return m;
}

// n x n grid of quads in the z = 0 plane, counter-clockwise seen from +z.
pelt::mesh grid(int n) {
    pelt::mesh m;
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) m.positions.push_back({float(x), float(y), 0.0f});
    auto id = [n](int x, int y) { return std::uint32_t(y * (n + 1) + x); };
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            m.indices.insert(m.indices.end(), {id(x, y), id(x + 1, y), id(x + 1, y + 1)});
            m.indices.insert(m.indices.end(), {id(x, y), id(x + 1, y + 1), id(x, y + 1)});
        }
    return m;
}

std::string message_of(const pelt::status& s) { return s.message(); }

}  // namespace

TEST(mesh, validate_reports_each_kind_of_bad_input) {
    pelt::mesh m = tetrahedron();
    EXPECT_TRUE(pelt::validate(pelt::view_of(m)).ok());

    pelt::mesh empty;
    EXPECT_EQ(pelt::validate(pelt::view_of(empty)).code(), pelt::errc::invalid_mesh);
    EXPECT_NE(message_of(pelt::validate(pelt::view_of(empty))).find("no vertices"), std::string::npos);

    pelt::mesh nan = tetrahedron();
    nan.positions[2].y = std::numeric_limits<float>::quiet_NaN();
    EXPECT_NE(message_of(pelt::validate(pelt::view_of(nan))).find("vertex 2"), std::string::npos);

    pelt::mesh inf = tetrahedron();
    inf.positions[3].z = std::numeric_limits<float>::infinity();
    EXPECT_EQ(pelt::validate(pelt::view_of(inf)).code(), pelt::errc::invalid_mesh);

    pelt::mesh range = tetrahedron();
    range.indices[7] = 4;
    EXPECT_NE(message_of(pelt::validate(pelt::view_of(range))).find("triangle 2 refers to vertex 4"), std::string::npos);

    pelt::mesh partial = tetrahedron();
    partial.indices.pop_back();
    EXPECT_NE(message_of(pelt::validate(pelt::view_of(partial))).find("multiple of 3"), std::string::npos);

    pelt::mesh no_tris = tetrahedron();
    no_tris.indices.clear();
    EXPECT_NE(message_of(pelt::validate(pelt::view_of(no_tris))).find("no triangles"), std::string::npos);
}

TEST(mesh, bounds_of_points) {
    pelt::mesh m = tetrahedron();
    m.positions[1] = {-2, 5, 0.5f};
    const pelt::aabb b = pelt::bounds(m);
    EXPECT_EQ(b.min, glm::vec3(-2, 0, 0));
    EXPECT_EQ(b.max, glm::vec3(0, 5, 1));
    EXPECT_TRUE(pelt::aabb().empty());
}

TEST(mesh, area_weighted_normals) {
    // A tent: two triangles of different area sharing vertex 0 and 1.
    pelt::mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, -3}};
    m.indices = {0, 1, 2, 0, 1, 3};
    ASSERT_TRUE(pelt::compute_vertex_normals(m).ok());
    // Triangle A normal +z with area 0.5; triangle B normal +y with area 1.5.
    const glm::vec3 expected = glm::normalize(glm::vec3(0, 1.5f, 0.5f));
    EXPECT_NEAR(glm::length(m.normals[0] - expected), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(m.normals[2] - glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(m.normals[3] - glm::vec3(0, 1, 0)), 0.0f, 1e-6f);
}

TEST(mesh, normals_of_closed_tetrahedron_point_outward) {
    pelt::mesh m = tetrahedron();
    ASSERT_TRUE(pelt::compute_vertex_normals(m).ok());
    const glm::vec3 c(0.25f);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_GT(glm::dot(m.normals[i], m.positions[i] - c), 0.0f) << i;
}

TEST(mesh, closed_tetrahedron_topology) {
    pelt::boundary_loops loops;
    auto r = pelt::analyze_topology(pelt::view_of(tetrahedron()), &loops);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->vertices, 4u);
    EXPECT_EQ(r->edges, 6u);
    EXPECT_EQ(r->faces, 4u);
    EXPECT_EQ(r->euler_characteristic, 2);
    EXPECT_TRUE(r->manifold());
    EXPECT_TRUE(r->oriented());
    EXPECT_TRUE(r->closed());
    EXPECT_EQ(loops.size(), 0u);
}

TEST(mesh, grid_has_one_boundary_loop_in_edge_order) {
    const int n = 4;
    pelt::boundary_loops loops;
    auto r = pelt::analyze_topology(pelt::view_of(grid(n)), &loops);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->euler_characteristic, 1);
    EXPECT_EQ(r->boundary_edges, 4u * n);
    EXPECT_TRUE(r->manifold());
    ASSERT_EQ(loops.size(), 1u);
    ASSERT_EQ(loops.loop_size(0), 4u * n);
    std::set<std::uint32_t> unique(loops.loop(0), loops.loop(0) + loops.loop_size(0));
    EXPECT_EQ(unique.size(), 4u * n);
    // Consecutive loop vertices are grid neighbours (distance 1 apart).
    const pelt::mesh g = grid(n);
    for (std::size_t i = 0; i < loops.loop_size(0); ++i) {
        const glm::vec3 a = g.positions[loops.loop(0)[i]];
        const glm::vec3 b = g.positions[loops.loop(0)[(i + 1) % loops.loop_size(0)]];
        EXPECT_FLOAT_EQ(glm::length(a - b), 1.0f);
    }
}

TEST(mesh, annulus_has_two_loops_and_euler_zero) {
    pelt::mesh g = grid(3);
    // Remove the two triangles of the centre quad (x = 1, y = 1): quad index 4.
    g.indices.erase(g.indices.begin() + 4 * 6, g.indices.begin() + 5 * 6);
    pelt::boundary_loops loops;
    auto r = pelt::analyze_topology(pelt::view_of(g), &loops);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->euler_characteristic, 0);
    EXPECT_EQ(loops.size(), 2u);
    EXPECT_TRUE(r->manifold());
}

TEST(mesh, detects_nonmanifold_edge_vertex_and_misorientation) {
    pelt::mesh fin;  // three triangles on edge 0-1
    fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    fin.indices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    auto a = pelt::analyze_topology(pelt::view_of(fin));
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(a->nonmanifold_edges, 1u);
    EXPECT_FALSE(a->manifold());

    pelt::mesh bowtie;  // two triangles touching at vertex 0 only
    bowtie.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    bowtie.indices = {0, 1, 2, 0, 3, 4};
    auto b = pelt::analyze_topology(pelt::view_of(bowtie));
    ASSERT_TRUE(b.has_value());
    EXPECT_EQ(b->nonmanifold_vertices, 1u);
    EXPECT_FALSE(b->manifold());

    pelt::mesh flipped = grid(1);
    std::swap(flipped.indices[4], flipped.indices[5]);  // second triangle now clockwise
    auto c = pelt::analyze_topology(pelt::view_of(flipped));
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(c->misoriented_edges, 1u);
    EXPECT_FALSE(c->oriented());
}

TEST(mesh, extract_edges_counts_faces) {
    pelt::vector<pelt::edge> edges;
    ASSERT_TRUE(pelt::extract_edges(edges, pelt::view_of(grid(1))).ok());
    ASSERT_EQ(edges.size(), 5u);
    int interior = 0;
    for (const auto& e : edges) {
        EXPECT_LT(e.a, e.b);
        interior += e.face_count == 2;
    }
    EXPECT_EQ(interior, 1);
}

TEST(mesh, topology_of_bad_mesh_is_an_error) {
    pelt::mesh m = tetrahedron();
    m.indices[0] = 99;
    auto r = pelt::analyze_topology(pelt::view_of(m));
    EXPECT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::invalid_mesh);
}
