#include "pelt/skin/initial_skin.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

TEST(initial_skin, icosphere_is_a_closed_outward_sphere) {
    for (int level = 0; level <= 4; ++level) {
        auto s = pelt::make_icosphere(level);
        ASSERT_TRUE(s.has_value());
        EXPECT_EQ(s->triangle_count(), 20u << (2 * level));
        EXPECT_EQ(s->vertex_count(), 10u * (1u << (2 * level)) + 2u);
        auto topo = pelt::analyze_topology(pelt::view_of(*s));
        ASSERT_TRUE(topo.has_value());
        EXPECT_TRUE(topo->closed() && topo->manifold() && topo->oriented());
        EXPECT_EQ(topo->euler_characteristic, 2);
        double vol = 0;
        for (std::size_t t = 0; t < s->triangle_count(); ++t) {
            const glm::dvec3 a(s->positions[s->indices[3 * t]]), b(s->positions[s->indices[3 * t + 1]]),
                c(s->positions[s->indices[3 * t + 2]]);
            vol += glm::dot(a, glm::cross(b, c)) / 6.0;
        }
        EXPECT_GT(vol, 0.0);
        for (const glm::vec3& p : s->positions) EXPECT_NEAR(glm::length(p), 1.0f, 1e-5f);
    }
    EXPECT_FALSE(pelt::make_icosphere(-1).has_value());
    EXPECT_FALSE(pelt::make_icosphere(9).has_value());
}

TEST(initial_skin, bounds_skin_encloses_the_points) {
    std::vector<glm::vec3> pts = {{0, 0, 0}, {1, 0.2f, 0.1f}, {0.3f, -0.4f, 0.2f}, {0.9f, 0.1f, -0.3f}};
    auto pv = pelt::vec3_view::make(pts.data(), pts.size());
    ASSERT_TRUE(pv.has_value());
    auto m = pelt::initial_skin_from_bounds(*pv);
    ASSERT_TRUE(m.has_value()) << m.error().message();
    const pelt::aabb box = pelt::bounds(*pv);
    const glm::vec3 c = box.center();
    // Every point is inside the ellipsoid (the polyhedron is inscribed, so test with a
    // margin the icosphere's flatness cannot eat: its faces are within 1.5% of the sphere at level 4).
    glm::vec3 axes(0);
    for (const glm::vec3& p : m->positions) axes = glm::max(axes, glm::abs(p - c));
    for (const glm::vec3& p : pts) {
        const glm::vec3 q = (p - c) / axes;
        EXPECT_LT(glm::dot(q, q), 0.97f * 0.97f);
    }
    pts.push_back({std::numeric_limits<float>::quiet_NaN(), 0, 0});
    pv = pelt::vec3_view::make(pts.data(), pts.size());
    EXPECT_FALSE(pelt::initial_skin_from_bounds(*pv).has_value());
    std::vector<glm::vec3> same(3, glm::vec3(1.0f));
    pv = pelt::vec3_view::make(same.data(), same.size());
    auto d = pelt::initial_skin_from_bounds(*pv);
    ASSERT_FALSE(d.has_value());
    EXPECT_EQ(d.error().code(), pelt::errc::degenerate_input);
}
