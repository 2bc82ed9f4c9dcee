#include "pelt/geometry/containment.hpp"

#include "pelt/skin/initial_skin.hpp"
#include "pelt/geometry/distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

// A unit icosphere with two holes: the triangles whose centroid has z > 0.75
// (a cap around +z) and y < -0.8 (around -y) are dropped.
pelt::mesh holed_sphere() {
    pelt::mesh s = *pelt::make_icosphere(3);
    pelt::mesh m;
    m.positions = s.positions;
    for (std::size_t t = 0; t < s.triangle_count(); ++t) {
        const glm::vec3 c = (s.positions[s.indices[3 * t]] + s.positions[s.indices[3 * t + 1]] +
                             s.positions[s.indices[3 * t + 2]]) /
                            3.0f;
        if (c.z > 0.75f || c.y < -0.8f) continue;
        for (int k = 0; k < 3; ++k) m.indices.push_back(s.indices[3 * t + k]);
    }
    return m;
}

// Brute force: the skin's loops closed by centroid fans, the winding number
// summed over every triangle, and the exact distance to the closest one.
struct brute_capped {
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    explicit brute_capped(const pelt::mesh& m) {
        p.assign(m.positions.begin(), m.positions.end());
        idx.assign(m.indices.begin(), m.indices.end());
        pelt::boundary_loops loops;
        EXPECT_TRUE(pelt::analyze_topology(pelt::view_of(m), &loops).has_value());
        for (std::size_t l = 0; l < loops.size(); ++l) {
            glm::dvec3 c(0);
            const std::size_t k = loops.loop_size(l);
            for (std::size_t i = 0; i < k; ++i) c += glm::dvec3(m.positions[loops.loop(l)[i]]);
            const std::uint32_t ci = std::uint32_t(p.size());
            p.push_back(glm::vec3(c / double(k)));
            for (std::size_t i = 0; i < k; ++i) idx.insert(idx.end(), {loops.loop(l)[(i + 1) % k], loops.loop(l)[i], ci});
        }
    }
    double winding(const glm::vec3& q) const {
        double s = 0;
        for (std::size_t t = 0; t < idx.size(); t += 3) {
            const glm::dvec3 a = glm::dvec3(p[idx[t]]) - glm::dvec3(q), b = glm::dvec3(p[idx[t + 1]]) - glm::dvec3(q),
                             c = glm::dvec3(p[idx[t + 2]]) - glm::dvec3(q);
            const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
            s += 2.0 * std::atan2(glm::dot(a, glm::cross(b, c)),
                                  la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb);
        }
        return s / (4.0 * 3.14159265358979323846);
    }
    float distance(const glm::vec3& q) const {
        float best = 1e30f;
        for (std::size_t t = 0; t < idx.size(); t += 3)
            best = std::min(best, std::sqrt(pelt::closest_point_on_triangle(q, p[idx[t]], p[idx[t + 1]], p[idx[t + 2]])
                                                .distance_squared));
        return best;
    }
};

std::vector<glm::vec3> grid_points(float half, int per_axis) {
    std::vector<glm::vec3> pts;
    for (int i = 0; i < per_axis; ++i)
        for (int j = 0; j < per_axis; ++j)
            for (int k = 0; k < per_axis; ++k) {
                // a slightly irrational lattice, so no point falls on a symmetry plane
                const glm::vec3 u(float(i) + 0.37f, float(j) + 0.61f, float(k) + 0.23f);
                pts.push_back(-glm::vec3(half) + (2.0f * half / float(per_axis)) * u);
            }
    return pts;
}

}  // namespace

TEST(containment_oracle, classifies_points_like_a_brute_force_winding_number) {
    const pelt::mesh skin = holed_sphere();
    pelt::boundary_loops loops;
    ASSERT_TRUE(pelt::analyze_topology(pelt::view_of(skin), &loops).has_value());
    ASSERT_EQ(loops.size(), 2u);
    const std::vector<glm::vec3> pts = grid_points(1.3f, 14);
    const pelt::vec3_view pv = *pelt::vec3_view::make(pts.data(), pts.size());
    pelt::containment_oracle oracle;
    ASSERT_TRUE(oracle.reset(skin, loops, pv, 0.02f, 0.01f).ok());
    EXPECT_TRUE(oracle.closed());
    EXPECT_GT(oracle.enclosed_volume(), 0.0);
    const brute_capped ref(skin);
    std::size_t tested = 0, inside = 0;
    for (const glm::vec3& q : pts) {
        if (ref.distance(q) < 1e-3f) continue;  // on the surface either answer is right
        ++tested;
        const bool in = ref.winding(q) > 0.5;
        inside += in;
        EXPECT_EQ(oracle.classify(q) == pelt::point_containment::inside, in) << q.x << " " << q.y << " " << q.z;
    }
    EXPECT_GT(tested, 2000u);
    EXPECT_GT(inside, 500u);
    EXPECT_LT(inside, tested - 500u);
}

TEST(containment_oracle, tells_points_seen_through_a_hole_from_points_that_poke_through) {
    const pelt::mesh skin = holed_sphere();
    pelt::boundary_loops loops;
    ASSERT_TRUE(pelt::analyze_topology(pelt::view_of(skin), &loops).has_value());
    const std::vector<glm::vec3> pts = {{0, 0, 0}, {0, 0, 1.05f}, {0, -1.1f, 0}, {1.1f, 0, 0}, {0, 0.5f, -1.2f}};
    const pelt::vec3_view pv = *pelt::vec3_view::make(pts.data(), pts.size());
    pelt::containment_oracle oracle;
    ASSERT_TRUE(oracle.reset(skin, loops, pv, 0.02f, 0.01f).ok());
    EXPECT_EQ(oracle.classify(pts[0]), pelt::point_containment::inside);
    EXPECT_EQ(oracle.classify(pts[1]), pelt::point_containment::exposed);  // above the +z hole
    EXPECT_EQ(oracle.classify(pts[2]), pelt::point_containment::exposed);  // below the -y hole
    EXPECT_EQ(oracle.classify(pts[3]), pelt::point_containment::outside);
    EXPECT_EQ(oracle.classify(pts[4]), pelt::point_containment::outside);
    oracle.collect(true);
    ASSERT_EQ(oracle.outside().size(), 2u);
    EXPECT_EQ(oracle.outside()[0], 3u);
    EXPECT_EQ(oracle.outside()[1], 4u);
    EXPECT_EQ(oracle.exposed(), 2u);
}

TEST(containment_oracle, depth_snapshot_gives_the_same_answers_as_a_fresh_classification) {
    pelt::mesh skin = holed_sphere();
    pelt::boundary_loops loops;
    ASSERT_TRUE(pelt::analyze_topology(pelt::view_of(skin), &loops).has_value());
    const std::vector<glm::vec3> pts = grid_points(1.1f, 12);
    const pelt::vec3_view pv = *pelt::vec3_view::make(pts.data(), pts.size());
    pelt::containment_oracle oracle;
    ASSERT_TRUE(oracle.reset(skin, loops, pv, 0.02f, 0.05f).ok());
    oracle.collect(true);
    // shrink the skin in small steps (below and above the snapshot tolerance):
    // skipped deep points must still be inside, every other answer fresh
    for (int step = 0; step < 6; ++step) {
        const float s = step < 3 ? 0.99f : 0.9f;
        for (glm::vec3& p : skin.positions) p *= s;
        ASSERT_TRUE(oracle.update(skin.positions).ok());
        oracle.collect(true);
        std::size_t outside = 0;
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const pelt::point_containment fresh = oracle.classify(pts[i]);
            EXPECT_EQ(oracle.flag(i), fresh) << "point " << i << " step " << step;
            outside += fresh == pelt::point_containment::outside;
        }
        EXPECT_EQ(oracle.outside().size(), outside);
    }
}
