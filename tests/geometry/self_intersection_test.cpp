#include "pelt/geometry/self_intersection.hpp"

#include "pelt/skin/initial_skin.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

namespace {

// A soup of small random triangles in the unit box; every fifth one reuses a
// vertex of the one before (pairs sharing a vertex never count).
pelt::mesh random_soup(std::uint64_t seed, std::size_t count) {
    std::uint64_t s = seed * 6364136223846793005ull + 1442695040888963407ull;
    auto uniform = [&]() {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return float((s >> 40) & 0xFFFFFF) / float(0x1000000);
    };
    pelt::mesh m;
    for (std::size_t t = 0; t < count; ++t) {
        const glm::vec3 c(uniform(), uniform(), uniform());
        const std::uint32_t base = std::uint32_t(m.positions.size());
        for (int k = 0; k < 3; ++k)
            m.positions.push_back(c + 0.15f * glm::vec3(uniform() - 0.5f, uniform() - 0.5f, uniform() - 0.5f));
        if (t % 5 == 4) {
            m.indices.insert(m.indices.end(), {base - 1, base, base + 1});
        } else {
            m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
        }
    }
    return m;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> brute_pairs(const pelt::mesh& m) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> out;
    const std::size_t n = m.triangle_count();
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const glm::uvec3 a = m.triangle(i), b = m.triangle(j);
            bool shared = false;
            for (int x = 0; x < 3; ++x)
                for (int y = 0; y < 3; ++y) shared = shared || a[x] == b[y];
            if (shared) continue;
            glm::dvec3 ta[3], tb[3];
            for (int k = 0; k < 3; ++k) {
                ta[k] = glm::dvec3(m.positions[a[k]]);
                tb[k] = glm::dvec3(m.positions[b[k]]);
            }
            if (pelt::triangles_intersect(ta, tb)) out.insert({std::uint32_t(i), std::uint32_t(j)});
        }
    return out;
}

}  // namespace

TEST(self_intersection_guard, finds_exactly_the_intersecting_pairs) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        const pelt::mesh m = random_soup(seed, 300);
        const auto ref = brute_pairs(m);
        ASSERT_GT(ref.size(), 20u);
        pelt::self_intersection_guard guard;
        ASSERT_TRUE(guard.reset(pelt::view_of(m)).ok());
        pelt::vector<glm::uvec2> pairs;
        guard.intersecting_pairs(pairs);
        std::set<std::pair<std::uint32_t, std::uint32_t>> got;
        for (const glm::uvec2& p : pairs) got.insert({p.x, p.y});
        EXPECT_EQ(got.size(), pairs.size()) << "a pair listed twice";
        EXPECT_EQ(got, ref);
        EXPECT_EQ(guard.count_pairs(), ref.size());
        EXPECT_EQ(*pelt::count_self_intersections(pelt::view_of(m)), ref.size());
    }
}

TEST(self_intersection_guard, tested_triangles_report_a_true_partner_and_only_new_crossings) {
    pelt::mesh m = random_soup(7, 300);
    const pelt::mesh rest = m;
    pelt::self_intersection_guard guard;
    ASSERT_TRUE(guard.reset(pelt::view_of(m)).ok());
    // move a third of the triangles, refit, and test only those
    for (std::size_t v = 0; v < m.positions.size(); ++v)
        if ((v / 3) % 3 == 0) m.positions[v] += glm::vec3(0.03f, -0.02f, 0.01f);
    ASSERT_TRUE(guard.refit(pelt::view_of(m)).ok());
    const auto ref = brute_pairs(m);
    std::vector<std::set<std::uint32_t>> with(m.triangle_count());
    for (const auto& p : ref) {
        with[p.first].insert(p.second);
        with[p.second].insert(p.first);
    }
    std::vector<unsigned char> tested(m.triangle_count(), 0);
    for (std::size_t t = 0; t < tested.size(); t += 2) tested[t] = 1;
    pelt::vector<unsigned char> hit;
    pelt::vector<std::uint32_t> partner;
    const std::size_t count = guard.find_crossings(hit, partner, tested.data(), nullptr);
    std::size_t expected = 0;
    for (std::size_t t = 0; t < tested.size(); ++t) {
        const bool crosses = tested[t] && !with[t].empty();
        expected += crosses;
        EXPECT_EQ(hit[t] != 0, crosses) << "triangle " << t;
        if (crosses) {
            EXPECT_TRUE(with[t].count(partner[t])) << "triangle " << t << " partner " << partner[t];
        }
    }
    EXPECT_EQ(count, expected);
    EXPECT_GT(count, 5u);
    // against the rest positions only pairs that did not cross there are new
    const auto at_rest = brute_pairs(rest);
    const std::size_t fresh = guard.find_crossings(hit, partner, nullptr, rest.positions.data());
    std::size_t expected_new = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        bool any_new = false;
        for (std::uint32_t j : with[t]) {
            const auto key = t < j ? std::make_pair(std::uint32_t(t), j) : std::make_pair(j, std::uint32_t(t));
            if (!at_rest.count(key)) any_new = true;
        }
        expected_new += any_new;
        EXPECT_EQ(hit[t] != 0, any_new) << "triangle " << t;
    }
    EXPECT_EQ(fresh, expected_new);
    // a mesh with no moves has no new crossings against itself
    EXPECT_EQ(guard.find_crossings(hit, partner, nullptr, m.positions.data()), 0u);
}

TEST(self_intersection_guard, a_closed_sphere_is_clean_and_a_pushed_vertex_is_caught) {
    pelt::mesh s = *pelt::make_icosphere(3);
    pelt::self_intersection_guard guard;
    ASSERT_TRUE(guard.reset(pelt::view_of(s)).ok());
    EXPECT_EQ(guard.count_pairs(), 0u);
    // push vertex 0 through the sphere to the far side
    s.positions[0] = -1.2f * s.positions[0];
    ASSERT_TRUE(guard.refit(pelt::view_of(s)).ok());
    pelt::vector<unsigned char> tested;
    std::vector<unsigned char> moved(s.vertex_count(), 0);
    moved[0] = 1;
    ASSERT_TRUE(pelt::mark_triangles_touching(tested, s.indices, moved.data()));
    pelt::vector<unsigned char> hit;
    pelt::vector<std::uint32_t> partner;
    EXPECT_GT(guard.find_crossings(hit, partner, tested.data(), nullptr), 0u);
    for (std::size_t t = 0; t < hit.size(); ++t)
        if (hit[t]) {
            EXPECT_TRUE(tested[t]);
        }
    EXPECT_EQ(guard.count_pairs(), *pelt::count_self_intersections(pelt::view_of(s)));
}

TEST(self_intersection_guard, the_plane_filter_rejects_only_what_the_exact_test_rejects) {
    // Near-coplanar pairs: the second triangle's corners are blends of the
    // first's (on its plane up to float rounding), some exactly on it (a grid
    // plane), some pushed off by a few ulps to either side.
    std::uint64_t s = 12345;
    auto uniform = [&]() {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return float((s >> 40) & 0xFFFFFF) / float(0x1000000);
    };
    std::size_t rejected = 0, kept = 0, exact_zero = 0;
    for (int it = 0; it < 20000; ++it) {
        glm::dvec3 t1[3], t2[3];
        const bool grid = it % 4 == 0;
        for (int k = 0; k < 3; ++k) {
            if (grid) {  // the plane z = x / 2 + y / 4, exact in float and double
                const float x = std::floor(64.0f * uniform()) / 16.0f, y = std::floor(64.0f * uniform()) / 16.0f;
                t1[k] = glm::dvec3(x, y, x / 2.0f + y / 4.0f);
            } else {
                t1[k] = glm::dvec3(uniform(), uniform(), uniform());
            }
        }
        for (int k = 0; k < 3; ++k) {
            const float u = uniform(), v = uniform() * (1.0f - u);
            glm::vec3 p = glm::vec3(t1[0]) + u * (glm::vec3(t1[1]) - glm::vec3(t1[0])) +
                          v * (glm::vec3(t1[2]) - glm::vec3(t1[0]));
            if (grid) p.z = p.x / 2.0f + p.y / 4.0f;  // on the plane exactly when the blend is a dyadic grid point
            const int ulps = int(uniform() * 7.0f) - 3;
            for (int step = 0; step < std::abs(ulps); ++step)
                p.z = std::nextafter(p.z, ulps > 0 ? 2.0f * std::fabs(p.z) + 1.0f : -2.0f * std::fabs(p.z) - 1.0f);
            t2[k] = glm::dvec3(p);
        }
        if (it % 3 == 0) t2[1].z += 0.25;  // lifted off: often strictly on one side
        const pelt::detail::triangle_plane pl = pelt::detail::make_triangle_plane(t1);
        int signs[3];
        for (int k = 0; k < 3; ++k) {
            const double a[3] = {t1[0].x, t1[0].y, t1[0].z}, b[3] = {t1[1].x, t1[1].y, t1[1].z},
                         c[3] = {t1[2].x, t1[2].y, t1[2].z}, d[3] = {t2[k].x, t2[k].y, t2[k].z};
            const double o = pelt::orient3d(a, b, c, d);
            signs[k] = o > 0 ? 1 : (o < 0 ? -1 : 0);
            exact_zero += signs[k] == 0;
        }
        const bool exact_one_side = signs[0] != 0 && signs[0] == signs[1] && signs[1] == signs[2];
        if (pelt::detail::strictly_one_side(pl, t2)) {
            ++rejected;
            ASSERT_TRUE(exact_one_side) << "pair " << it << ": rejected, but the exact orientations disagree";
        } else {
            ++kept;
        }
        ASSERT_EQ(pelt::detail::filtered_triangles_intersect(t1, pl, t2), pelt::triangles_intersect(t1, t2)) << it;
    }
    EXPECT_GT(rejected, 2000u);
    EXPECT_GT(kept, 2000u);
    EXPECT_GT(exact_zero, 100u);  // corners exactly on the plane were tried
}
