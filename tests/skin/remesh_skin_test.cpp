#include <gtest/gtest.h>

#include "pelt/skin/remesh_skin.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace {

// A ball of bone (radius 0.05) and a skin around it: a lat-long sphere of
// radius r with thin triangles at its poles, open at the top (one boundary
// loop, like a neck opening).
pelt::anatomy ball() {
    pelt::anatomy a;
    pelt::anatomy_part p;
    p.name = "bone.ball";
    p.kind = pelt::part_kind::bone;
    p.region = "skull";
    p.spheres.push_back({{0.0f, 0.0f, 0.0f}, 0.05f});
    a.parts.push_back(p);
    return a;
}

pelt::mesh open_skin(float r, int nu, int nv) {
    pelt::mesh m;
    auto at = [&](int i, int j) {
        const float phi = 6.2831853f * float(i) / float(nu), theta = 3.14159265f * float(j) / float(nv);
        return r * glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
    };
    // rows 1 .. nv-1 and the bottom pole; the top pole is left out (the opening)
    for (int j = 1; j < nv; ++j)
        for (int i = 0; i < nu; ++i) m.positions.push_back(at(i, j));
    const std::uint32_t bottom = std::uint32_t(m.positions.size());
    m.positions.push_back(at(0, nv));
    auto id = [&](int i, int j) { return j == nv ? bottom : std::uint32_t((j - 1) * nu + i % nu); };
    for (int j = 1; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            m.indices.insert(m.indices.end(), {a, b, c});
            if (j + 1 < nv) m.indices.insert(m.indices.end(), {a, c, d});
        }
    return m;
}

TEST(remesh_skin, keeps_the_fit_guarantees_and_mends_slivers) {
    const pelt::anatomy a = ball();
    pelt::mesh skin = open_skin(0.054f, 64, 12);
    pelt::skin_remesh_options o;
    o.remesh.target_edge_length = 0.006f;
    auto r = pelt::remesh_skin(skin, a, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_TRUE(r->ok());
    EXPECT_LT(r->before.min_angle_deg, 8.0f);  // the input's pole row is thin
    EXPECT_GE(r->after.min_angle_deg, 15.0f);
    EXPECT_EQ(r->before.boundary_loops, 1u);
    EXPECT_EQ(r->after.boundary_loops, 1u);
    EXPECT_EQ(r->after.penetrations, 0u);
    EXPECT_EQ(r->after.self_intersections, 0u);
    EXPECT_LE(r->after.uncontained_points, r->before.uncontained_points);
    // Measured again here, independently of the report: every skin vertex
    // keeps the clearance from the ball and no triangle pair intersects.
    for (const glm::vec3& p : skin.positions) EXPECT_GE(glm::length(p), 0.05f + 0.25f * 0.004f * 0.5f);
    auto si = pelt::count_self_intersections(pelt::view_of(skin));
    ASSERT_TRUE(si.has_value());
    EXPECT_EQ(*si, 0u);
    EXPECT_EQ(r->after.triangles, skin.triangle_count());
    // The midline (x = 0) keeps vertices exactly on it.
    std::size_t on_plane = 0;
    for (const glm::vec3& p : skin.positions) on_plane += p.x == 0.0f;
    EXPECT_GT(on_plane, 10u);
}

TEST(remesh_skin, a_guard_that_sees_the_anatomy_refuses_what_would_cut_into_it) {
    // A skin grazing the ball (0.2 mm away): relaxation and splits would put
    // vertices within the clearance, so they are pushed out or refused; none
    // ends inside.
    const pelt::anatomy a = ball();
    pelt::mesh skin = open_skin(0.0502f, 48, 16);
    pelt::skin_remesh_options o;
    o.remesh.target_edge_length = 0.008f;
    auto r = pelt::remesh_skin(skin, a, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_TRUE(r->ok());
    for (const glm::vec3& p : skin.positions) EXPECT_GT(glm::length(p), 0.05f);
}

// Relaxation with hold_distances: a vertex moves only to a place no farther
// from the ball than the threshold or than it was. Every input vertex gets a
// label of its own, so (collapses need equal labels) each output vertex is
// one input vertex, moved or not; its distance is compared with its own.
std::size_t moves_breaking_hold(bool hold, std::size_t* relaxed, std::size_t* held) {
    const pelt::anatomy a = ball();
    pelt::mesh skin = open_skin(0.06f, 48, 12);
    for (glm::vec3& p : skin.positions) {  // bumps: 5 to 15 mm from the ball
        const float phi = std::atan2(p.z, p.x);
        p *= 1.0f + 0.08f * std::sin(3.0f * phi) * std::sqrt(std::max(0.0f, 1.0f - p.y * p.y / 0.0036f));
    }
    const std::size_t n = skin.vertex_count();
    std::vector<float> before(n);
    for (std::size_t v = 0; v < n; ++v) {
        skin.regions.push_back(pelt::region_id(v));
        before[v] = glm::length(skin.positions[v]) - 0.05f;
    }
    pelt::skin_remesh_options o;
    o.threshold = 0.004f;  // below every vertex's distance
    o.hold_distances = hold;
    o.remesh.iterations = 0;  // only the sliver passes: flips and a relaxation of every vertex
    auto r = pelt::remesh_skin(skin, a, o);
    EXPECT_TRUE(r.has_value()) << r.error().message();
    if (!r) return 0;
    EXPECT_TRUE(r->ok());
    *relaxed = r->remesh.relaxed;
    *held = r->held_moves;
    EXPECT_EQ(skin.regions.size(), skin.vertex_count());
    std::size_t broken = 0;
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const float d = glm::length(skin.positions[v]) - 0.05f;
        EXPECT_GT(d, 0.0f);
        broken += d > std::max(o.threshold, before[skin.regions[v]]) + 1e-6f;
    }
    return broken;
}

TEST(remesh_skin, hold_distances_refuses_each_move_that_ends_farther) {
    std::size_t relaxed = 0, held = 0;
    // without the hold, relaxation slides some vertices up the bumps
    EXPECT_GT(moves_breaking_hold(false, &relaxed, &held), 0u);
    EXPECT_EQ(held, 0u);
    EXPECT_GT(relaxed, 0u);
    // with it, none ends farther, and the other moves are still made
    EXPECT_EQ(moves_breaking_hold(true, &relaxed, &held), 0u);
    EXPECT_GT(held, 0u);
    EXPECT_GT(relaxed, 0u);
}

TEST(remesh_skin, bad_input_gives_a_status) {
    const pelt::anatomy a = ball();
    pelt::mesh skin = open_skin(0.054f, 16, 8);
    skin.positions[2].x = std::nanf("");
    EXPECT_FALSE(pelt::remesh_skin(skin, a).has_value());
    pelt::mesh s2 = open_skin(0.054f, 16, 8);
    pelt::skin_remesh_options o;
    o.clearance = 2.0f;
    auto r = pelt::remesh_skin(s2, a, o);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(std::string(r.error().message()).find("clearance"), std::string::npos);
    // A skin that already intersects itself: a second copy, shifted into the first.
    pelt::mesh s3 = open_skin(0.054f, 16, 8);
    const std::size_t n = s3.vertex_count();
    const std::size_t ni = s3.indices.size();
    for (std::size_t i = 0; i < n; ++i) s3.positions.push_back(s3.positions[i] + glm::vec3(0.01f, 0.0f, 0.0f));
    for (std::size_t i = 0; i < ni; ++i) s3.indices.push_back(s3.indices[i] + std::uint32_t(n));
    auto r3 = pelt::remesh_skin(s3, a);
    ASSERT_FALSE(r3.has_value());
    EXPECT_NE(std::string(r3.error().message()).find("intersects itself"), std::string::npos);
}

}  // namespace
